# Long runs, label slow (not in CI's default set; run with scripts/test.sh --slow).
#   dam_break_ranks: the full 2D dam break to t = 1 s on 1 and 2 ranks, final positions bitwise
#   equal (issue: "agree to 1e-9 relative, or bitwise"); 87 s on the 2-core machine at load 2-4.
find_program(DEBIAN_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME dam_break_ranks
         COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/compare_runs.py ${MPIEXEC_EXECUTABLE}
                 $<TARGET_FILE:hybridsph> ${HYBRIDSPH_SOURCE_DIR}/cases/dam_break_2d.yaml
                 ${CMAKE_CURRENT_BINARY_DIR}/dam_break_ranks 2 --set output.interval=0.25)
set_tests_properties(dam_break_ranks PROPERTIES LABELS slow PROCESSORS 2 TIMEOUT 600
                                                ENVIRONMENT "${HYBRIDSPH_MPI_ENV}")
