#!/usr/bin/env bash
# make sweep-slurm (snakemake --slurm) and make sweep-array (sbatch --array) on a one-node Slurm started
# here in a scratch folder: six rows, a rerun that recomputes nothing, a failing row among them.
#   tests/sweep/test_slurm.sh SRC BUILD [slurm|array|both]
source "$(dirname "$0")/lib.sh"
what=${3:-both}
[[ $(id -u) -eq 0 ]] || { echo "SKIP: needs root (munged, slurmctld, slurmd)"; exit 77; }
for b in munged slurmctld slurmd sbatch snakemake; do
  command -v $b >/dev/null || { echo "SKIP: $b not installed (scripts/install-deps.sh installs snakemake, slurm-wlm, munge)"; exit 77; }
done
W=$BUILD/sweep-test/slurm-$what
rm -rf "$W" && mkdir -p "$W"
CL=$(mktemp -d /tmp/hfdem-slurm.XXXXXX)
cleanup() {
  local rc=$?
  if [[ -n ${SLURM_CONF:-} ]]; then scancel --user="$USER" 2>/dev/null || true; fi
  "$HERE/slurm-cluster.sh" stop "$CL" || true
  if ((rc != 0)); then echo "(slurm logs kept in $CL/log)"; else rm -rf "$CL"; fi
  exit $rc
}
trap cleanup EXIT
trap 'exit 1' INT TERM
"$HERE/slurm-cluster.sh" start "$CL" 1 || { rc=$?; ((rc == 77)) && exit 77; die "one-node Slurm did not start"; }
eval "$("$HERE/slurm-cluster.sh" env "$CL")"
cd "$W"  # Slurm's own output files land here

common=(SKIP_BUILD=1 BUILD="$BUILD" SCENE="$HERE/scene.toml" MEASURES="$HERE/study.toml" RUNTIME=5)

if [[ $what == slurm || $what == both ]]; then
  OUT=$W/snakemake
  MK=(make -s -C "$SRC" sweep-slurm "${common[@]}" OUT="$OUT" RETRIES=1)
  say "snakemake --slurm: six rows"
  t0=$SECONDS
  "${MK[@]}" PARAMS="$HERE/params.csv" > "$W/slurm1.log" 2>&1 || { tail -40 "$W/slurm1.log"; die "sweep-slurm"; }
  echo "sweep-slurm: $((SECONDS - t0)) s"
  n=$(grep -c "has been submitted with SLURM jobid" "$W/slurm1.log" || true)
  ((n == 6)) || die "$n Slurm jobs for six rows (one group job per row expected)"
  $PY "$HERE/check_summary.py" "$OUT/summary.csv" --finished 6 --slurm
  grep -q '^\$ srun .*--signal=TERM@' "$OUT"/rows/row001/solve.log || die "the solver did not run under srun --signal"

  say "snakemake --slurm: rerun recomputes nothing"
  before=$(stamps "$OUT")
  "${MK[@]}" PARAMS="$HERE/params.csv" > "$W/slurm2.log" 2>&1 || { tail -30 "$W/slurm2.log"; die "sweep-slurm rerun"; }
  grep -q "Nothing to be done" "$W/slurm2.log" || { tail -20 "$W/slurm2.log"; die "the rerun submitted jobs"; }
  grep -q "submitted with SLURM jobid" "$W/slurm2.log" && die "the rerun submitted jobs"
  [[ $before == "$(stamps "$OUT")" ]] || die "the rerun rewrote row outputs"

  say "snakemake --slurm: a failing row among the six"
  with_failing_row "$W/params7.csv"
  if "${MK[@]}" PARAMS="$W/params7.csv" > "$W/slurm3.log" 2>&1; then die "a sweep with a failed row exited 0"; fi
  [[ $before == "$(stamps "$OUT")" ]] || die "adding a row recomputed the others"
  $PY "$HERE/check_summary.py" "$OUT/summary.csv" --finished 6 --failed "row007:rock.permeability" --slurm
fi

if [[ $what == array || $what == both ]]; then
  OUT=$W/array
  MK=(make -s -C "$SRC" sweep-array "${common[@]}" OUT="$OUT" WAIT=1)
  say "sbatch --array: six rows and a failing one"
  with_failing_row "$W/params7.csv"
  t0=$SECONDS
  if "${MK[@]}" PARAMS="$W/params7.csv" > "$W/array1.log" 2>&1; then die "an array sweep with a failed row exited 0"; fi
  echo "sweep-array: $((SECONDS - t0)) s"
  grep -q "sweep: 6 of 7 rows finished" "$W/array1.log" || { tail -30 "$W/array1.log"; die "array sweep"; }
  $PY "$HERE/check_summary.py" "$OUT/summary.csv" --finished 6 --failed "row007:rock.permeability" --slurm

  say "sbatch --array: a resubmission recomputes nothing that finished"
  before=$(stamps "$OUT")
  "${MK[@]}" PARAMS="$W/params7.csv" > "$W/array2.log" 2>&1 || true
  [[ $before == "$(stamps "$OUT")" ]] || die "the resubmission rewrote finished rows"
  $PY "$HERE/check_summary.py" "$OUT/summary.csv" --finished 6 --failed "row007:rock.permeability" --slurm
fi
echo "PASS slurm sweep ($what)"
