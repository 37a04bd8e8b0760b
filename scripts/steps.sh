# Sourced by the README's two commands: runs each step with its output in a log, and when a
# step fails says which one and shows the tool's last lines instead of failing silently.
#   step "what it does" LOG command args...
# HYBRIDSPH_VERBOSE=1 shows every step's output as it runs.
mkdir -p build/logs
step() {
  local what=$1 log=build/logs/$2
  shift 2
  echo "-- $what (log: $log)"
  local status=0
  if [ "${HYBRIDSPH_VERBOSE:-0}" = 1 ]; then
    "$@" 2>&1 | tee "$log"
    status=${PIPESTATUS[0]}
  else
    "$@" >"$log" 2>&1 || status=$?
  fi
  if [ "$status" -ne 0 ]; then
    echo "error: step '$what' failed (exit status $status): $*" >&2
    echo "---- last 40 lines of $log ----" >&2
    tail -n 40 "$log" >&2
    echo "---- (whole log: $log) ----" >&2
    exit "$status"
  fi
}
