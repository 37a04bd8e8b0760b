# The liquid battery (issue 7; tests/liquid/test_liquid.cpp): one binary, run per method or
# reading on 2 ranks, one ctest entry per check. Label: liquid; the long variants
# (LiquidSlow.*) also slow.
# A new method is one liquid_method() line: a name and its --set overrides (';'-separated).
add_executable(test_liquid ${CMAKE_CURRENT_SOURCE_DIR}/test_liquid.cpp
                           ${HYBRIDSPH_SOURCE_DIR}/tests/mpi/mpi_main.cpp)
target_link_libraries(test_liquid PRIVATE hybridsph_core hybridsph_warnings GTest::gtest)
target_compile_definitions(test_liquid PRIVATE HYBRIDSPH_SOURCE_DIR="${HYBRIDSPH_SOURCE_DIR}")
target_include_directories(test_liquid PRIVATE ${HYBRIDSPH_SOURCE_DIR}/tests)

# The checks, SHORT:GTEST_NAME; liquid_method() makes the entry liquid_NAME_SHORT_np2 of each.
set(LIQUID_CHECKS slosh:Liquid.SloshPeriod viscous:Liquid.ViscousSloshLevels
                  dam:Liquid.DamBreak tank:Liquid.HydrostaticTank)
set(LIQUID_SLOW_CHECKS slosh_fine:LiquidSlow.SloshPeriodFine dam_fine:LiquidSlow.DamBreakFine)

# liquid_method(NAME SET [KNOWN_FAILURE SHORT...]): the entries of every check for the method
# with the --set overrides SET. The checks named after KNOWN_FAILURE are registered known
# failures (label known_failure, HYBRIDSPH_KNOWN_FAILURE=1: the failing figures assert the
# bands of test_liquid.cpp's kKnownFailures; tests/CMakeLists.txt, "Known failures").
function(liquid_method name set)
  cmake_parse_arguments(L "" "" "KNOWN_FAILURE" ${ARGN})
  # the ';' of the overrides must survive as one environment value
  string(REPLACE ";" "\\;" set_escaped "${set}")
  foreach(entry ${LIQUID_CHECKS} ${LIQUID_SLOW_CHECKS})
    string(REPLACE ":" ";" pair "${entry}")
    list(GET pair 0 short)
    list(GET pair 1 filter)
    set(test liquid_${name}_${short}_np2)
    set(labels "liquid;physics")
    if(filter MATCHES "^LiquidSlow")
      list(APPEND labels slow)
    endif()
    set(env "${HYBRIDSPH_MPI_ENV};HYBRIDSPH_LIQUID_SET=${set_escaped}")
    if(short IN_LIST L_KNOWN_FAILURE)
      list(APPEND labels known_failure)
      list(APPEND env HYBRIDSPH_KNOWN_FAILURE=1)
    endif()
    add_test(NAME ${test} COMMAND ${HYBRIDSPH_MPIEXEC} -n 2 $<TARGET_FILE:test_liquid>
                                  --gtest_filter=${filter})
    set_tests_properties(${test} PROPERTIES LABELS "${labels}" PROCESSORS 2 TIMEOUT 600
                                            ENVIRONMENT "${env}")
  endforeach()
endfunction()

# Known failure since the merges of 2026-12-15: WCSPH's tank at rest misses the interior density
# bound (1 %) with the Monaghan wall force; the largest errors are deficits in the side columns
# the force pushed off the walls during the start-up ringing (docs/method.md, "Walls"). Its
# bottom pressure passes (-2.5 %, bound 5 %). Band in test_liquid.cpp.
liquid_method(wcsph "method.type=wcsph" KNOWN_FAILURE tank)
liquid_method(pcisph "method.type=pcisph")
liquid_method(dfsph "method.type=dfsph")
# The paper's reading is an elastic solid: the battery's negative control (docs/method.md, "Why
# the paper cannot be followed for a liquid"); every check fails, each in its measured band.
liquid_method(hybrid_paper "method.type=hybrid;method.reading=paper"
              KNOWN_FAILURE slosh viscous dam tank slosh_fine dam_fine)
# The default reading (eos today; add liquid_method(hybrid_eos ...) if the default changes).
liquid_method(hybrid_default "method.type=hybrid")
liquid_method(hybrid_projection "method.type=hybrid;method.reading=projection")
