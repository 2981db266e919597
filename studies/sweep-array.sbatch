#!/bin/bash
# One sweep row per array task, without Snakemake (docs/studies.md, "sbatch --array").
#   studies/sweep.py prepare --params P.csv --scene S.toml --out OUT     (or make sweep-array)
#   sbatch --array=0-$((N-1)) -t 60 [--gres=gpu:1] studies/sweep-array.sbatch OUT
#   studies/sweep.py gather --out OUT                                   (after the tasks)
# Each task runs its row's steps that are not up to date (mesh, solve, post). The solver runs as a job
# step with SIGTERM before the time limit (rows.json's signal_s, sweep.py --signal-s): it finalizes its
# outputs and exits 130, and the task requeues itself, so that the next start continues with --restart.
#SBATCH --job-name=hfdem-sweep
#SBATCH --requeue
#SBATCH --open-mode=append
set -uo pipefail
OUT=${1:?usage: sbatch --array=0-N studies/sweep-array.sbatch OUT}
[[ -f $OUT/sweep.conf ]] || { echo "sweep-array: $OUT/sweep.conf missing (run sweep.py prepare first)" >&2; exit 2; }
source "$OUT/sweep.conf"   # SWEEP=path of sweep.py
echo "sweep-array: task ${SLURM_ARRAY_TASK_ID:-?} of job ${SLURM_ARRAY_JOB_ID:-?} on $(hostname -s), restart count ${SLURM_RESTART_COUNT:-0}"
/usr/bin/python3 "$SWEEP" task --out "$OUT"
rc=$?
if ((rc == 130)); then
  echo "sweep-array: solver interrupted before the time limit: requeueing ${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}"
  scontrol requeue "${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}"
  exit 0
fi
exit $rc
