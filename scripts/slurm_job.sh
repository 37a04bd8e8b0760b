#!/bin/bash
# A Slurm job that runs a case, checkpoints before the wall-time limit and resubmits itself
# until the run completes (docs/scaling.md). Submit from the repository root:
#   sbatch scripts/slurm_job.sh cases/dam_break_3d.yaml out/dam_break_3d
# SIGUSR1 or SIGTERM makes hybridsph write DIR/checkpoint_NNNNN.h5, set "status": "interrupted"
# in DIR/summary.json and exit with status 4; `hybridsph --restart DIR/checkpoint_NNNNN.h5`
# continues from it. The job resubmits on that status in summary.json, not on the exit status:
# a launcher need not pass 4 on (Open MPI's mpirun exits 1 on SIGTERM whatever the ranks return;
# srun and mpirun on SIGUSR1 give 4). Slurm sends USR1 to every task 10 minutes before the limit
# (--signal); that must exceed the time to write one checkpoint (memory per rank / file-system
# bandwidth). Under mpirun instead of srun, SIGTERM reaches the ranks odls_base_sigkill_timeout
# seconds (default 1) after mpirun gets it, and SIGKILL as long again later: a step and its
# checkpoint longer than that are lost (mpirun --mca odls_base_sigkill_timeout 60 gives them
# a minute); SIGUSR1 is forwarded at once and never followed by SIGKILL.
# For a test without Slurm: SRUN and SBATCH name the commands that launch and resubmit.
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
started=$(mktemp)  # a summary.json older than this is an earlier job's
${SRUN:-srun --kill-on-bad-exit=1} "$BIN" "${args[@]}" --quiet --checkpoint-every-wall 7200
status=$?
summary=""
if [ "$OUT/summary.json" -nt "$started" ]; then
  summary=$(grep -o '"status": *"[a-z]*"' "$OUT/summary.json" | head -n 1 | sed 's/.*: *"\(.*\)"/\1/')
fi
rm -f "$started"
case $summary in
  completed) echo "$(date -u) completed" ;;
  interrupted)
    if [ "$SUBMITS" -ge "$MAX_RESUBMITS" ]; then
      echo "checkpointed, but $SUBMITS resubmissions already: stopping" >&2
      exit 4
    fi
    echo "$(date -u) checkpointed before the time limit (exit status $status): resubmitting"
    SUBMITS=$((SUBMITS + 1)) MAX_RESUBMITS=$MAX_RESUBMITS \
      ${SBATCH:-sbatch} --export=ALL --job-name="$SLURM_JOB_NAME" \
      "$SLURM_SUBMIT_DIR/scripts/slurm_job.sh" "$CASE" "$OUT"
    ;;
  diverged | escaped)
    echo "the run $summary (summary.json says why): not resubmitted" >&2
    exit 3
    ;;
  *)
    echo "hybridsph failed with status $status, no summary.json of this job: not resubmitted" >&2
    exit $((status == 0 ? 1 : status))
    ;;
esac
