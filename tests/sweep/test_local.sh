#!/usr/bin/env bash
# make sweep without Slurm: six rows, a rerun that recomputes nothing, a failing row among them.
#   tests/sweep/test_local.sh SRC BUILD
source "$(dirname "$0")/lib.sh"
command -v snakemake >/dev/null || { echo "SKIP: snakemake not installed (scripts/install-deps.sh)"; exit 77; }
W=$BUILD/sweep-test/local
rm -rf "$W" && mkdir -p "$W"
check_bad_tables "$W"
OUT=$W/out
MK=(make -s -C "$SRC" sweep SKIP_BUILD=1 BUILD="$BUILD" SCENE="$HERE/scene.toml" MEASURES="$HERE/study.toml" OUT="$OUT")

say "six rows"
t0=$SECONDS
"${MK[@]}" PARAMS="$HERE/params.csv" > "$W/run1.log" 2>&1 || { tail -30 "$W/run1.log"; die "first sweep"; }
echo "first sweep: $((SECONDS - t0)) s"
$PY "$HERE/check_summary.py" "$OUT/summary.csv" --finished 6
[[ -s $OUT/summary.png ]] || die "no summary.png"

say "rerun: nothing recomputed"
before=$(stamps "$OUT")
"${MK[@]}" PARAMS="$HERE/params.csv" > "$W/run2.log" 2>&1 || { tail -30 "$W/run2.log"; die "rerun"; }
grep -q "Nothing to be done" "$W/run2.log" || { tail -20 "$W/run2.log"; die "the rerun ran jobs"; }
[[ $before == "$(stamps "$OUT")" ]] || die "the rerun rewrote row outputs"
$PY "$HERE/check_summary.py" "$OUT/summary.csv" --finished 6

say "a failing row among the six"
with_failing_row "$W/params7.csv"
if "${MK[@]}" PARAMS="$W/params7.csv" > "$W/run3.log" 2>&1; then die "a sweep with a failed row exited 0"; fi
grep -q "sweep: row row007 failed: mesh: hfdem-mesh: error:" "$W/run3.log" || { tail -20 "$W/run3.log"; die "no failed-row line"; }
[[ $before == "$(stamps "$OUT")" ]] || die "adding a row recomputed the others"
$PY "$HERE/check_summary.py" "$OUT/summary.csv" --finished 6 --failed "row007:rock.permeability"
echo "PASS local sweep"
