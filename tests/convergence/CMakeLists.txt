# Convergence checks (issue 11, item 3) and "effects cost only when named" (item 4): the binary
# run as a user runs it, on 2 ranks, against exact answers (check_convergence.py) and against
# the phases' own declarations (check_effects.py). Label: convergence (effects: effects). The
# fast variants (default preset) take well under a minute each on an idle 2-core machine; the
# full ones are also labelled slow.
find_program(DEBIAN_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)  # numpy + h5py

# convergence_test(NAME CHECK [SLOW] [PARTS N [INDEPENDENT]] [ARGS ...]): the ctest entry NAME
# runs check_convergence.py CHECK ARGS. PARTS N (the full variants, which take up to 15 minutes
# in one piece on the loaded 2-core machine): each of the check's N runs is its own entry,
# NAME_run0 ... NAME_run<N-1>, which stores its error in the build tree, and NAME compares them
# (ctest fixture NAME: ctest runs the parts first, and a failed part fails NAME), so that every
# entry fits a 600 s timeout. INDEPENDENT: the runs are checks of their own (no comparison);
# only the parts are entries.
function(convergence_test name check)
  cmake_parse_arguments(T "SLOW;INDEPENDENT" "PARTS" "ARGS" ${ARGN})
  set(labels convergence)
  set(timeout 300)
  if(T_SLOW)
    list(APPEND labels slow)
    set(timeout 600)
  endif()
  set(command ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_convergence.py ${check}
              ${T_ARGS} --binary $<TARGET_FILE:hybridsph>)
  set(entries)
  set(compare)
  if(T_PARTS)
    set(results ${CMAKE_CURRENT_BINARY_DIR}/${name}_results)
    math(EXPR last "${T_PARTS} - 1")
    foreach(i RANGE ${last})
      add_test(NAME ${name}_run${i}
               COMMAND ${command} --run ${i} --results ${results} -- ${HYBRIDSPH_MPIEXEC})
      list(APPEND entries ${name}_run${i})
      if(NOT T_INDEPENDENT)
        set_tests_properties(${name}_run${i} PROPERTIES FIXTURES_SETUP ${name})
      endif()
    endforeach()
    set(compare --results ${results})
  endif()
  if(NOT T_INDEPENDENT)
    add_test(NAME ${name} COMMAND ${command} ${compare} -- ${HYBRIDSPH_MPIEXEC})
    list(APPEND entries ${name})
    if(T_PARTS)
      set_tests_properties(${name} PROPERTIES FIXTURES_REQUIRED ${name})
    endif()
  endif()
  set_tests_properties(${entries} PROPERTIES LABELS "${labels}" ENVIRONMENT "${HYBRIDSPH_MPI_ENV}"
                                             PROCESSORS 2 TIMEOUT ${timeout})
endfunction()

# Sod, classical flavour: L1(rho) at k = 1, 2, 4 (full: 1, 2, 4, 8) of cases/sod_equal_mass.yaml,
# observed order >= 0.8 (issue 11).
convergence_test(convergence_sod sod)
convergence_test(convergence_sod_full sod SLOW PARTS 4 ARGS --full)
# Hydrostatic tank (WCSPH, PCISPH, DFSPH): the rms pressure error against rho0 g (H - y) falls
# at every refinement (dx 0.5/10, 0.5/15, 0.5/20 after 1 s; full: 0.5/20, 0.5/30, 0.5/40 after 2 s).
# Known failure (tests/CMakeLists.txt): DFSPH's fast variant, whose error does not fall with
# resolution; it asserts the largest ratio of an error to the coarser one's (below 1 when the
# error falls) in its measured band. Measured at commit 0e083b0 (src as in 83c45d1, Release
# build, 2 ranks, `check_convergence.py hydrostatic --methods dfsph`): 0.0378 -> 0.0890 ->
# 0.0629, ratio 2.36; the same with hybridsph --skin 0.15 / 0.25 / 0.3 (summation order only):
# 0.0378 -> 0.0857 -> 0.0629 (2.27), 0.0457 -> 0.0976 -> 0.0617 (2.14), 0.0587 -> 0.0919 ->
# 0.0643 (1.57). Band: that spread, 1.57-2.36, widened by about 0.25. The wall force (issue 10)
# is the suspect; WCSPH and PCISPH pass.
# Not a known failure but failing (slow label, not in CI), measured 2026-12-17 on main, 2 ranks,
# load 6-10: PCISPH's full mode 0.0694 at dx 0.025 -> 0.1082 at dx 0.01667 (rises), and the dx
# 0.0125 run did not finish inside the test's timeout (exit -9 after 2125 s). Left failing:
# the wall force (issue 10) is the suspect, as for DFSPH; not investigated.
convergence_test(convergence_hydrostatic_wcsph hydrostatic ARGS --methods wcsph)
convergence_test(convergence_hydrostatic_pcisph hydrostatic ARGS --methods pcisph)
convergence_test(convergence_hydrostatic_dfsph hydrostatic
                 ARGS --methods dfsph --known-failure 1.3 2.6)
set_tests_properties(convergence_hydrostatic_dfsph PROPERTIES LABELS "convergence;known_failure")
foreach(method wcsph pcisph dfsph)
  convergence_test(convergence_hydrostatic_${method}_full hydrostatic SLOW PARTS 3
                   ARGS --full --methods ${method})
endforeach()
# Taylor-Green vortex (WCSPH): the amplitude error against U exp(-8 pi^2 nu t / L^2) falls at every
# refinement (16, 24, 32 per side; full: 32, 48, 64).
convergence_test(convergence_taylor_green taylor_green)
convergence_test(convergence_taylor_green_full taylor_green SLOW PARTS 3 ARGS --full)
# PCISPH and DFSPH meet their density targets at every step (dam break and tank).
convergence_test(convergence_density_targets density_targets)
convergence_test(convergence_density_targets_full density_targets SLOW PARTS 4 INDEPENDENT
                 ARGS --full)

add_test(NAME effects_only_when_named
         COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_effects.py
                 --binary $<TARGET_FILE:hybridsph> -- ${HYBRIDSPH_MPIEXEC})
set_tests_properties(effects_only_when_named PROPERTIES LABELS "effects;convergence"
                     ENVIRONMENT "${HYBRIDSPH_MPI_ENV}" PROCESSORS 2 TIMEOUT 300)
