find_package(GTest REQUIRED)
include(GoogleTest)
find_package(Python3 REQUIRED COMPONENTS Interpreter)

# Every MPI test sets what Open MPI needs on this kind of machine itself (root, few cores).
set(HYBRIDSPH_MPI_ENV
    OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
    OMPI_MCA_btl_vader_single_copy_mechanism=none)
set(HYBRIDSPH_MPIEXEC ${MPIEXEC_EXECUTABLE} --oversubscribe)
set(HYBRIDSPH_SOURCE_DIR ${PROJECT_SOURCE_DIR})

# Test oracles: exact reference solutions the tests compare against (the exact Riemann solver,
# Toro 2009 ch. 4). Not part of the solver library: the hybridsph binary never contains them.
add_library(hybridsph_oracles STATIC ${CMAKE_CURRENT_SOURCE_DIR}/support/riemann.cpp)
target_include_directories(hybridsph_oracles PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hybridsph_oracles PRIVATE hybridsph_warnings)
# ... checked on the solver library and the binary: no symbol of the oracles' namespace.
add_test(NAME solver_without_oracles
         COMMAND sh -c "! nm -C \"$1\" \"$2\" | grep 'hybridsph::riemann'" sh
                 $<TARGET_FILE:hybridsph_core> $<TARGET_FILE:hybridsph>)
set_tests_properties(solver_without_oracles PROPERTIES LABELS unit TIMEOUT 60)

# The repository is self-contained: nothing it builds, tests or runs reads the project brief's
# folder beside it (reference data lives in data/reference). The pattern's [e] keeps this file
# from matching itself.
add_test(NAME repository_self_contained
         COMMAND sh -c "! grep -rnE '[.][.]/shar[e]d|/work/shar[e]d' src include tests scripts cases CMakeLists.txt CMakePresets.json"
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(repository_self_contained PROPERTIES LABELS unit TIMEOUT 60)

# Serial unit tests: one binary, every test discovered by ctest. Label: unit.
file(GLOB UNIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
add_executable(unit_tests ${UNIT_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/unit_main.cpp)
target_link_libraries(unit_tests PRIVATE hybridsph_core hybridsph_oracles hybridsph_warnings
                                         GTest::gtest)
target_compile_definitions(unit_tests PRIVATE HYBRIDSPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The unit tests are serial: MPI_Init makes a singleton, which needs none of mpiexec's settings
# (HYBRIDSPH_MPI_ENV is for the MPI tests; as a gtest_discover_tests property its list would be
# split, and only its first entry would reach the discovered tests).
gtest_discover_tests(unit_tests PROPERTIES LABELS unit TIMEOUT 600 DISCOVERY_TIMEOUT 30)

# MPI tests: tests/mpi/test_NAME.cpp becomes one binary run on 1, 2 and 3 ranks (the rank
# independence test also on 4 and 8). Label: mpi.
file(GLOB MPI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mpi/test_*.cpp)
foreach(src ${MPI_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi_main.cpp)
  target_link_libraries(${name} PRIVATE hybridsph_core hybridsph_warnings GTest::gtest
                                        nlohmann_json::nlohmann_json)
  target_compile_definitions(${name} PRIVATE HYBRIDSPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  set(rank_counts 1 2 3)
  # Rank independence (every method, slabs and METIS) also on 4 and 8 ranks, oversubscribed on
  # a small machine (np8: 18 s on the 2-core machine, so it stays in the default set).
  if(name STREQUAL "test_rank_independence")
    list(APPEND rank_counts 4 8)
  endif()
  foreach(np ${rank_counts})
    add_test(NAME ${name}_np${np}
             COMMAND ${HYBRIDSPH_MPIEXEC} -n ${np} $<TARGET_FILE:${name}>)
    set_tests_properties(${name}_np${np} PROPERTIES LABELS mpi ENVIRONMENT
                                                   "${HYBRIDSPH_MPI_ENV}" PROCESSORS ${np}
                                                   TIMEOUT 600)
  endforeach()
endforeach()

# Known failures (label known_failure). A check that fails for a stated reason stays registered,
# and its entry asserts the bad figure it measures: in a band centred on the measured value,
# with the band's source (value, commit, command, spread) written beside it. The entry turns on
# that mode: HYBRIDSPH_KNOWN_FAILURE=1 in its environment for the GoogleTest binaries
# (tests/support/known_failure.hpp), --known-failure for the Python checks; only the failing
# check is replaced, the test's other checks run as usual. So the entry fails when the figure
# leaves its band either way (fixed: make it an ordinary test again; or worse), and when the run
# crashes, aborts or cannot find its files, which an expected-failure mark would count as the
# failure (known_failures_fail_on_crash below checks it). Each test's timeout is at most 600 s.
# Script-driven tests (the binary as a user runs it). Each folder registers its own.
foreach(dir cli paraview physics slow liquid convergence stability escape)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# Every known failure fails when its program crashes (SIGSEGV, abort()): its own command and
# environment, run with the built programs replaced by stand-ins that crash.
add_test(NAME known_failures_fail_on_crash
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/support/crash_known_failures.py
                 ${CMAKE_CTEST_COMMAND} ${PROJECT_BINARY_DIR})
set_tests_properties(known_failures_fail_on_crash PROPERTIES LABELS unit TIMEOUT 300)
