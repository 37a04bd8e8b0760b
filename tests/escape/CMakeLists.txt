# Fluid that leaves the domain (docs/running.md, "Fluid that leaves the domain is removed"): particles
# thrown out through an open top and over a wall are removed and reported, the run completes
# (1 and 2 ranks bitwise equal, restarts from checkpoints before and between the removals);
# through a wall the run still stops (exit 3).
# See check_escape.py. Labels: cli, mpi (a rank-independence check).
find_program(DEBIAN_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME escape_open_side
         COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_escape.py
                 --binary $<TARGET_FILE:hybridsph> --cases ${CMAKE_CURRENT_SOURCE_DIR} --ranks 2
                 -- ${HYBRIDSPH_MPIEXEC})
set_tests_properties(escape_open_side PROPERTIES LABELS "cli;mpi" ENVIRONMENT
                                                 "${HYBRIDSPH_MPI_ENV}" PROCESSORS 2 TIMEOUT 300)
