# The binary as a user runs it, one python check per subject (label cli). cli_check(NAME SCRIPT
# TIMEOUT ARGS...): ctest entry NAME runs tests/cli/SCRIPT on the built hybridsph with ARGS,
# under the MPI tests' environment, on 2 processors.
function(cli_check name script timeout)
  add_test(NAME ${name}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/${script}
                   --binary $<TARGET_FILE:hybridsph> ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS cli ENVIRONMENT "${HYBRIDSPH_MPI_ENV}"
                                          PROCESSORS 2 TIMEOUT ${timeout})
endfunction()
set(CLI_GOOD_CASE ${CMAKE_CURRENT_SOURCE_DIR}/good.yaml)

# Bad input: exit status 2, one message naming the key and the line (printed once, not once per
# rank), and nothing written.
cli_check(cli_bad_input check_bad_input.py 600
          --cases ${CMAKE_CURRENT_SOURCE_DIR} --ranks 2 -- ${HYBRIDSPH_MPIEXEC})

# Runs that must fail cleanly: a diverged run (watchdog: exit 3, summary status), a used or
# foreign output folder (refused; --overwrite), a full disk.
cli_check(cli_run_failures check_run_failures.py 600
          --cases ${HYBRIDSPH_SOURCE_DIR}/cases --ranks 2 -- ${HYBRIDSPH_MPIEXEC})

# The command line itself: messages, exit statuses, the --help text (every option main.cpp
# registers, no other) and --version (HEAD's commit, the flavour).
cli_check(cli_command_line check_command_line.py 300
          --case ${CLI_GOOD_CASE} --source-dir ${HYBRIDSPH_SOURCE_DIR} --native ${HYBRIDSPH_NATIVE})

# Checkpoint and restart as a cluster job meets them: SIGTERM -> checkpoint, exit 4; --restart
# on 2 ranks, stopped by SIGUSR1 through mpiexec, its rate and ETA its own; SIGTERM to mpiexec
# (exit 1 under Open MPI) -> summary.json "interrupted"; scripts/slurm_job.sh resubmitting on
# that status; a snapshot refused.
cli_check(cli_restart check_restart.py 300
          --case ${CLI_GOOD_CASE} --ranks 2 --slurm-script ${HYBRIDSPH_SOURCE_DIR}/scripts/slurm_job.sh
          -- ${HYBRIDSPH_MPIEXEC})

# Every case under cases/: --validate accepts it and a run of 3 steps on 2 ranks succeeds.
cli_check(cli_cases check_cases.py 600
          --cases ${HYBRIDSPH_SOURCE_DIR}/cases --ranks 2 -- ${HYBRIDSPH_MPIEXEC})

# What a run says about a case that does not do what it seems to: a material viscosity without
# effects.viscosity (one warning, in --validate and at start-up), the fluid an obstacle takes
# from a fluid block (--validate, the header, summary.json).
cli_check(cli_reports check_reports.py 300
          --case ${CLI_GOOD_CASE} --ranks 2 -- ${HYBRIDSPH_MPIEXEC})

# What a run must survive or refuse cleanly: output and checkpoint schedules that cannot stall,
# damaged or foreign checkpoints, two runs in one folder, a read-only folder, a case file that is
# not a regular file. Each run has its own short timeout.
cli_check(cli_survival check_survival.py 300
          --case ${CLI_GOOD_CASE} --ranks 2 -- ${HYBRIDSPH_MPIEXEC})
