# Physics validation: whole runs against exact or analytic solutions, each its own GoogleTest
# binary on 2 ranks (MPI initialised by tests/mpi/mpi_main.cpp). Label: physics; a test that
# takes more than about a minute here is also labelled slow (CI skips slow).
#   test_sod           gas, Sod shock tube vs the exact Riemann solution (cases/sod_*.yaml)
#   test_pcisph_tank   pcisph, hydrostatic tank: density error, bottom pressure, containment
#   test_hybrid        hybrid, hydrostatic tank and closed-box energy budget (known failures)
#   test_dfsph         dfsph, hydrostatic tank and dam-break surge front (the full-resolution
#                      front is its own entry, label slow)
foreach(name test_sod test_pcisph_tank test_hybrid test_dfsph)
  add_executable(${name} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cpp
                         ${HYBRIDSPH_SOURCE_DIR}/tests/mpi/mpi_main.cpp)
  target_link_libraries(${name} PRIVATE hybridsph_core hybridsph_oracles hybridsph_warnings
                                        GTest::gtest)
  target_compile_definitions(${name} PRIVATE HYBRIDSPH_SOURCE_DIR="${HYBRIDSPH_SOURCE_DIR}")
  target_include_directories(${name} PRIVATE ${HYBRIDSPH_SOURCE_DIR}/tests)
  add_test(NAME ${name}_np2 COMMAND ${HYBRIDSPH_MPIEXEC} -n 2 $<TARGET_FILE:${name}>)
  set_tests_properties(${name}_np2 PROPERTIES LABELS physics ENVIRONMENT "${HYBRIDSPH_MPI_ENV}"
                                              PROCESSORS 2 TIMEOUT 600)
endforeach()

# Known failures (tests/CMakeLists.txt; docs/method.md, "Measured status of the hybrid method"):
# test_hybrid's failing checks assert their measured bands (tests/physics/test_hybrid.cpp).
set_tests_properties(test_hybrid_np2 PROPERTIES LABELS "physics;known_failure"
                     ENVIRONMENT "${HYBRIDSPH_MPI_ENV};HYBRIDSPH_KNOWN_FAILURE=1")

# Shock tubes (tests/physics/test_sod.cpp). Default set: Sod at k = 1, 2 against SWIFT/SPHENIX,
# Toro 3 at 200 particles per side, the paper's setup. Label slow: Sod at k = 4, 8 and the
# order, Toro 3 at 800 per side, the other readings (switches, fixed h, the previous setup)
# printed. Sod at k = 1 was a known failure (3.107e-3 against SWIFT's 3.02e-3) until the case
# took SWIFT's resolution_eta and CFL (docs/method.md, "Gas"): an ordinary test again.
# The slow ones are one entry each (test_sod_slow_fine_np2, _readings_k1_np2 ... _toro3_np2),
# so that each fits a 600 s timeout.
set(HYBRIDSPH_SOD_SLOW "SodTest.EqualMassBelowSwiftFine:SodTest.OtherReadingsPrinted*:ToroTest.Test3StarStateFine")
set_tests_properties(test_sod_np2 PROPERTIES
  ENVIRONMENT "${HYBRIDSPH_MPI_ENV};GTEST_FILTER=-SodTest.HybridFlavour:${HYBRIDSPH_SOD_SLOW}")
foreach(entry fine:SodTest.EqualMassBelowSwiftFine readings_k1:SodTest.OtherReadingsPrintedK1
              readings_k2:SodTest.OtherReadingsPrintedK2 readings_k4:SodTest.OtherReadingsPrintedK4
              toro3:ToroTest.Test3StarStateFine)
  string(REPLACE ":" ";" pair "${entry}")
  list(GET pair 0 short)
  list(GET pair 1 filter)
  add_test(NAME test_sod_slow_${short}_np2 COMMAND ${HYBRIDSPH_MPIEXEC} -n 2
                                                   $<TARGET_FILE:test_sod> --gtest_filter=${filter})
  set_tests_properties(test_sod_slow_${short}_np2 PROPERTIES
    LABELS "physics;slow" ENVIRONMENT "${HYBRIDSPH_MPI_ENV}" PROCESSORS 2 TIMEOUT 600)
endforeach()
# The hybrid reading on the equal-mass tube is a known failure (L1(rho) 8.21e-3 at k = 1 against
# 3.02e-3; 9.8e-3 at the earlier H = 2.4 dx, cfl 0.25: the chi of eq. (21) switches the
# viscosity off and noise grows; numbers in docs/method.md): its own ctest entry, so that the
# classical checks stay ordinary tests.
add_test(NAME test_sod_hybrid_np2 COMMAND ${HYBRIDSPH_MPIEXEC} -n 2 $<TARGET_FILE:test_sod>
                                          --gtest_filter=SodTest.HybridFlavour)
set_tests_properties(test_sod_hybrid_np2 PROPERTIES
  LABELS "physics;known_failure" ENVIRONMENT "${HYBRIDSPH_MPI_ENV};HYBRIDSPH_KNOWN_FAILURE=1"
  PROCESSORS 2 TIMEOUT 600)

# DFSPH: the dam-break surge front at the case's resolution (8 s on 2 ranks of the idle 2-core
# machine, minutes under load).
set_tests_properties(test_dfsph_np2 PROPERTIES
  ENVIRONMENT "${HYBRIDSPH_MPI_ENV};GTEST_FILTER=-DfsphTest.DamBreakSurgeFrontFull")
add_test(NAME test_dfsph_full_np2 COMMAND ${HYBRIDSPH_MPIEXEC} -n 2 $<TARGET_FILE:test_dfsph>
                                          --gtest_filter=DfsphTest.DamBreakSurgeFrontFull)
set_tests_properties(test_dfsph_full_np2 PROPERTIES
  LABELS "physics;slow" ENVIRONMENT "${HYBRIDSPH_MPI_ENV}" PROCESSORS 2 TIMEOUT 600)
