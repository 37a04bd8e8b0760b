cmake_minimum_required(VERSION 3.22)
project(hybridsph VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HYBRIDSPH_WERROR "Treat warnings as errors" OFF)
option(HYBRIDSPH_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(HYBRIDSPH_TESTS "Build the tests" ON)
# The real type of the neighbour list's per-pair kernel cache (W, dW/dr / r): float (OFF, the
# default, half the memory of the pairs) or double; positions and sums are double either way.
# docs/benchmarks.md, "Float or double", has the measurement behind the default.
option(HYBRIDSPH_PAIR_DOUBLE "Cache per-pair kernel values in double instead of float" OFF)
# Code for the building machine's CPU (-march=native: AVX2 where it has it), ~15 % less CPU time
# on the 3D DFSPH dam break here (docs/benchmarks.md, "Built for the machine"). OFF for a binary
# that must run on other CPUs too (a cluster whose login node builds for different compute
# nodes). No contraction of a * b + c into a fused multiply-add in either build
# (-ffp-contract=off; GCC contracts by default where the CPU has FMA): each operation rounds as
# written, so the native build's results are bitwise those of the portable one (checked on the
# 3D dam break with every method), and a test's numbers do not move with the machine's ISA.
option(HYBRIDSPH_NATIVE "Optimise for the building machine's CPU (-march=native)" ON)
add_compile_options(-ffp-contract=off)
if(HYBRIDSPH_NATIVE)
  add_compile_options(-march=native)
endif()

# --- dependencies: all from Debian's packages, none vendored ---------------------------
find_package(MPI REQUIRED COMPONENTS C CXX)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)  # nlohmann-json3-dev: summary.json
find_package(CLI11 2 REQUIRED)          # libcli11-dev: the command line
find_package(fmt REQUIRED)              # libfmt-dev: formatted messages
find_package(PkgConfig REQUIRED)
# Debian's libhdf5-openmpi-dev ships a pkg-config file for the parallel build.
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5-openmpi)
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)
find_library(METIS_LIBRARY metis REQUIRED)
add_library(hybridsph_metis INTERFACE)
target_include_directories(hybridsph_metis INTERFACE ${METIS_INCLUDE_DIR})
target_link_libraries(hybridsph_metis INTERFACE ${METIS_LIBRARY})

add_library(hybridsph_warnings INTERFACE)
target_compile_options(hybridsph_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                                    $<$<BOOL:${HYBRIDSPH_WERROR}>:-Werror>)
if(HYBRIDSPH_SANITIZE)
  target_compile_options(hybridsph_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(hybridsph_warnings INTERFACE -fsanitize=address,undefined)
endif()

# --- the solver library ------------------------------------------------------------------
file(GLOB_RECURSE HYBRIDSPH_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cpp)
list(REMOVE_ITEM HYBRIDSPH_SOURCES ${PROJECT_SOURCE_DIR}/src/main.cpp)
add_library(hybridsph_core STATIC ${HYBRIDSPH_SOURCES})
# The neighbour list's per-pair kernel loop vectorises only if sqrt need not set errno and
# floating-point traps need not be preserved (neither changes a value; nothing reads errno).
set_source_files_properties(${PROJECT_SOURCE_DIR}/src/neighbours.cpp PROPERTIES
                            COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
target_include_directories(hybridsph_core PUBLIC ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(hybridsph_core PUBLIC HYBRIDSPH_VERSION="${PROJECT_VERSION}"
                           $<$<BOOL:${HYBRIDSPH_PAIR_DOUBLE}>:HYBRIDSPH_PAIR_DOUBLE>)
target_link_libraries(hybridsph_core
  PUBLIC MPI::MPI_CXX Eigen3::Eigen yaml-cpp PkgConfig::HDF5 hybridsph_metis fmt::fmt
  PRIVATE nlohmann_json::nlohmann_json hybridsph_warnings)

add_executable(hybridsph src/main.cpp)
target_link_libraries(hybridsph PRIVATE hybridsph_core CLI11::CLI11 hybridsph_warnings)

# --- what --version prints: the commit and the build's flavour ----------------------------
# The commit (git describe --always, "-dirty" when tracked files differ from it; "unknown"
# outside a git checkout) is read at every build, not only at configure time, into a header
# rewritten only when it changes: a rebuild after a new commit recompiles main.cpp alone. The
# status is read without taking the index lock (--no-optional-locks), which `git describe
# --dirty` takes, so a build never gets in the way of a git command in the same tree.
find_package(Git QUIET)
set(HYBRIDSPH_GENERATED ${PROJECT_BINARY_DIR}/generated)
file(WRITE ${HYBRIDSPH_GENERATED}/write_commit.cmake [=[
set(commit unknown)
if(GIT_EXECUTABLE)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always
                  WORKING_DIRECTORY ${SOURCE_DIR} RESULT_VARIABLE status OUTPUT_VARIABLE out
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(status EQUAL 0 AND out)
    set(commit ${out})
    execute_process(COMMAND ${GIT_EXECUTABLE} --no-optional-locks status --porcelain
                            --untracked-files=no
                    WORKING_DIRECTORY ${SOURCE_DIR} OUTPUT_VARIABLE changes ERROR_QUIET)
    if(changes)
      string(APPEND commit -dirty)
    endif()
  endif()
endif()
set(text "#define HYBRIDSPH_COMMIT \"${commit}\"\n")
set(old "")
if(EXISTS ${HEADER})
  file(READ ${HEADER} old)
endif()
if(NOT old STREQUAL text)
  file(WRITE ${HEADER} "${text}")
endif()
]=])
add_custom_target(hybridsph_commit
  COMMAND ${CMAKE_COMMAND} -DGIT_EXECUTABLE=${GIT_EXECUTABLE} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DHEADER=${HYBRIDSPH_GENERATED}/hybridsph_commit.hpp -P ${HYBRIDSPH_GENERATED}/write_commit.cmake
  BYPRODUCTS ${HYBRIDSPH_GENERATED}/hybridsph_commit.hpp
  COMMENT "Reading the commit for --version" VERBATIM)
add_dependencies(hybridsph hybridsph_commit)
target_include_directories(hybridsph PRIVATE ${HYBRIDSPH_GENERATED})
# The flavour, from the options above: native or portable code, the build type, the pair cache.
set(HYBRIDSPH_FLAVOUR "$<IF:$<BOOL:${HYBRIDSPH_NATIVE}>,native (-march=native),portable>")
string(APPEND HYBRIDSPH_FLAVOUR ", $<IF:$<BOOL:$<CONFIG>>,$<CONFIG>,no build type>")
string(APPEND HYBRIDSPH_FLAVOUR ", pair cache $<IF:$<BOOL:${HYBRIDSPH_PAIR_DOUBLE}>,double,float>")
string(APPEND HYBRIDSPH_FLAVOUR "$<$<BOOL:${HYBRIDSPH_SANITIZE}>:, sanitizers>")
target_compile_definitions(hybridsph PRIVATE "HYBRIDSPH_FLAVOUR=\"${HYBRIDSPH_FLAVOUR}\"")

if(HYBRIDSPH_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
