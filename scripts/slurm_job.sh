#!/bin/bash
# A Slurm job that runs a case, checkpoints before the wall-time limit and resubmits itself
# until the run completes (docs/scaling.md). Submit from the repository root:
#   sbatch scripts/slurm_job.sh cases/dam_break_3d.yaml out/dam_break_3d
# Interface used (issue 9 item 4): SIGUSR1 or SIGTERM makes hybridsph write
# DIR/checkpoint_NNNNN.h5 and exit with status 4; `hybridsph --restart DIR/checkpoint_NNNNN.h5`
# continues from it. Slurm sends USR1 to every task 10 minutes before the limit (--signal);
# that must exceed the time to write one checkpoint (memory per rank / file-system bandwidth).
#SBATCH --job-name=hybridsph
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=64
#SBATCH --cpus-per-task=1
#SBATCH --time=24:00:00
#SBATCH --signal=USR1@600
#SBATCH --open-mode=append
#SBATCH --output=hybridsph-%x.log
set -u
CASE=${1:?case file}
OUT=${2:?output folder}
MAX_RESUBMITS=${MAX_RESUBMITS:-20}  # a run that never finishes must not resubmit forever
SUBMITS=${SUBMITS:-0}
BIN=${HYBRIDSPH:-$SLURM_SUBMIT_DIR/build/release/hybridsph}

# The newest checkpoint, if an earlier job of this chain left one (names sort by number).
latest=$(ls -1 "$OUT"/checkpoint_*.h5 2>/dev/null | sort | tail -n 1)
if [ -n "$latest" ]; then
  echo "$(date -u) job $SLURM_JOB_ID: restarting from $latest"
  args=(--restart "$latest")
else
  echo "$(date -u) job $SLURM_JOB_ID: starting $CASE into $OUT"
  args=("$CASE" --output "$OUT")
fi
# Also checkpoint every 2 h of wall time (--checkpoint-every-wall), so that a node failure
# loses at most that much.
srun --kill-on-bad-exit=1 "$BIN" "${args[@]}" --quiet --checkpoint-every-wall 7200
status=$?
case $status in
  0) echo "$(date -u) completed" ;;
  4)
    if [ "$SUBMITS" -ge "$MAX_RESUBMITS" ]; then
      echo "checkpointed, but $SUBMITS resubmissions already: stopping" >&2
      exit 4
    fi
    echo "$(date -u) checkpointed before the time limit: resubmitting"
    SUBMITS=$((SUBMITS + 1)) MAX_RESUBMITS=$MAX_RESUBMITS \
      sbatch --export=ALL --job-name="$SLURM_JOB_NAME" \
      "$SLURM_SUBMIT_DIR/scripts/slurm_job.sh" "$CASE" "$OUT"
    ;;
  3) echo "the run diverged (summary.json says why): not resubmitted" >&2; exit 3 ;;
  *) echo "hybridsph failed with status $status: not resubmitted" >&2; exit "$status" ;;
esac
