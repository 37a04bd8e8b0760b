# The binary as a user runs it, on bad input: exit status 2, one message naming the key and the
# line (printed once, not once per rank), and nothing written. See check_bad_input.py.
add_test(NAME cli_bad_input
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_bad_input.py
                 --binary $<TARGET_FILE:hybridsph> --cases ${CMAKE_CURRENT_SOURCE_DIR} --ranks 2
                 -- ${HYBRIDSPH_MPIEXEC})
set_tests_properties(cli_bad_input PROPERTIES LABELS cli ENVIRONMENT "${HYBRIDSPH_MPI_ENV}"
                                              PROCESSORS 2 TIMEOUT 600)

# Runs that must fail cleanly: a diverged run (watchdog: exit 3, summary status), a used or
# foreign output folder (refused; --overwrite), a full disk. See check_run_failures.py.
add_test(NAME cli_run_failures
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_run_failures.py
                 --binary $<TARGET_FILE:hybridsph> --cases ${HYBRIDSPH_SOURCE_DIR}/cases --ranks 2
                 -- ${HYBRIDSPH_MPIEXEC})
set_tests_properties(cli_run_failures PROPERTIES LABELS cli ENVIRONMENT "${HYBRIDSPH_MPI_ENV}"
                                                 PROCESSORS 2 TIMEOUT 600)

# The command line itself: messages, exit statuses, the --help text (every option main.cpp
# registers, no other) and --version (HEAD's commit, the flavour). See check_command_line.py.
add_test(NAME cli_command_line
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_command_line.py
                 --binary $<TARGET_FILE:hybridsph> --case ${CMAKE_CURRENT_SOURCE_DIR}/good.yaml
                 --source-dir ${HYBRIDSPH_SOURCE_DIR} --native ${HYBRIDSPH_NATIVE})
set_tests_properties(cli_command_line PROPERTIES LABELS cli ENVIRONMENT "${HYBRIDSPH_MPI_ENV}"
                                                 TIMEOUT 300)

# Checkpoint and restart as a cluster job meets them: SIGTERM -> checkpoint, exit 4; --restart
# on 2 ranks, stopped by SIGUSR1 through mpiexec, its rate and ETA its own; SIGTERM to mpiexec
# (exit 1 under Open MPI) -> summary.json "interrupted"; scripts/slurm_job.sh resubmitting on
# that status; a snapshot refused. See check_restart.py.
add_test(NAME cli_restart
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_restart.py
                 --binary $<TARGET_FILE:hybridsph> --case ${CMAKE_CURRENT_SOURCE_DIR}/good.yaml
                 --ranks 2 --slurm-script ${HYBRIDSPH_SOURCE_DIR}/scripts/slurm_job.sh
                 -- ${HYBRIDSPH_MPIEXEC})
set_tests_properties(cli_restart PROPERTIES LABELS cli ENVIRONMENT "${HYBRIDSPH_MPI_ENV}"
                                            PROCESSORS 2 TIMEOUT 300)

# Every case under cases/: --validate accepts it and a run of 3 steps on 2 ranks succeeds
# (check_cases.py).
add_test(NAME cli_cases
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_cases.py
                 --binary $<TARGET_FILE:hybridsph> --cases ${HYBRIDSPH_SOURCE_DIR}/cases --ranks 2
                 -- ${HYBRIDSPH_MPIEXEC})
set_tests_properties(cli_cases PROPERTIES LABELS cli ENVIRONMENT "${HYBRIDSPH_MPI_ENV}"
                                          PROCESSORS 2 TIMEOUT 600)

# What a run says about a case that does not do what it seems to: a material viscosity without
# effects.viscosity (one warning, in --validate and at start-up), the fluid an obstacle takes
# from a fluid block (--validate, the header, summary.json). See check_reports.py.
add_test(NAME cli_reports
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_reports.py
                 --binary $<TARGET_FILE:hybridsph> --case ${CMAKE_CURRENT_SOURCE_DIR}/good.yaml
                 --ranks 2 -- ${HYBRIDSPH_MPIEXEC})
set_tests_properties(cli_reports PROPERTIES LABELS cli ENVIRONMENT "${HYBRIDSPH_MPI_ENV}"
                                            PROCESSORS 2 TIMEOUT 300)

# What a run must survive or refuse cleanly: output and checkpoint schedules that cannot stall,
# damaged or foreign checkpoints, two runs in one folder, a read-only folder, a case file that is
# not a regular file. Each run has its own short timeout. See check_survival.py.
add_test(NAME cli_survival
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_survival.py
                 --binary $<TARGET_FILE:hybridsph> --case ${CMAKE_CURRENT_SOURCE_DIR}/good.yaml
                 --ranks 2 -- ${HYBRIDSPH_MPIEXEC})
set_tests_properties(cli_survival PROPERTIES LABELS cli ENVIRONMENT "${HYBRIDSPH_MPI_ENV}"
                                             PROCESSORS 2 TIMEOUT 300)
