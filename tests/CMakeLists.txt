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
set_tests_properties(solver_without_oracles PROPERTIES LABELS unit)

# Serial unit tests: one binary, every test discovered by ctest. Label: unit.
file(GLOB UNIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
add_executable(unit_tests ${UNIT_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/unit_main.cpp)
target_link_libraries(unit_tests PRIVATE hybridsph_core hybridsph_oracles hybridsph_warnings
                                         GTest::gtest)
target_compile_definitions(unit_tests PRIVATE HYBRIDSPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(unit_tests PROPERTIES LABELS unit ENVIRONMENT "${HYBRIDSPH_MPI_ENV}"
                     DISCOVERY_TIMEOUT 30)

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

# Script-driven tests (the binary as a user runs it). Each folder registers its own.
foreach(dir cli paraview physics slow liquid convergence stability escape)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
