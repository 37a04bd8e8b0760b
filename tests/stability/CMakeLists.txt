# Stability checks (issue 11, label `stability`; issue 10 item 4, "walls that hold"): each hard
# case at each liquid method's default dt (time.cfl 0.25, the cases' own) stays finite, contained
# and within its energy bound; tests/stability/check_stability.py runs the binary on 2 ranks and
# asserts from summary.json. Bounds and their sources (docs/method.md, "Walls"):
#   contained: walls.min_wall_distance >= 0.25 dx over every step. Argument: the first fluid
#     layer rests dx/2 in front of the face; Monaghan's (1994) wall force with D = 2.5 v_ref^2
#     (methods/shared/boundary.hpp) turns a particle approaching a wall particle head-on at up to
#     3.2 v_ref before r = 0.75 dx, a quarter spacing in front of the face;
#   energy: energy.max_rise <= 1 % of |E(0)| (gravity from the floor face y = 0): a passive
#     liquid in fixed walls only loses mechanical energy (docs/method.md, "Energy bound of the
#     liquid battery"); 1 % is the allowance scripts/liquid_claims.py's "survives" uses.
# Fast variants (dx 0.04 m; the dam break dx 0.05 m) are in the default set; the cases' own dx
# (0.02 m) under `slow`. The drop is a square block (boxes only) until the scene helper's
# cases/drop_into_pool_2d.yaml and cases/sloshing_2d.yaml exist: switch by changing the
# file names in stability_case() below.
set(STABILITY_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(STABILITY_METHODS wcsph pcisph dfsph hybrid_eos hybrid_projection)
set(STABILITY_SET_wcsph "method.type=wcsph")
set(STABILITY_SET_pcisph "method.type=pcisph")
set(STABILITY_SET_dfsph "method.type=dfsph")
set(STABILITY_SET_hybrid_eos "method.type=hybrid;method.reading=eos")
set(STABILITY_SET_hybrid_projection "method.type=hybrid;method.reading=projection")

# stability_case(NAME FILE FAST_SETS SLOW_SETS) (the names of two lists of --set overrides): stability_NAME_METHOD_np2 (fast) and
# stability_NAME_METHOD_slow_np2 (label slow) for every method. Known failures are marked
# below, each with its measured number.
function(stability_case name file fast_sets slow_sets)
  foreach(method ${STABILITY_METHODS})
    foreach(variant fast slow)
      set(args)
      foreach(s ${STABILITY_SET_${method}} ${${${variant}_sets}})
        list(APPEND args --set ${s})
      endforeach()
      if(variant STREQUAL "fast")
        set(test stability_${name}_${method}_np2)
        set(labels "stability;physics")
      else()
        set(test stability_${name}_${method}_slow_np2)
        set(labels "stability;physics;slow")
      endif()
      add_test(NAME ${test}
               COMMAND ${Python3_EXECUTABLE} ${STABILITY_DIR}/check_stability.py
                       --binary $<TARGET_FILE:hybridsph> --case ${file} --ranks 2
                       --min-gap 0.25 --energy-fraction 0.01 --label ${method} ${args}
                       -- ${HYBRIDSPH_MPIEXEC})
      set_tests_properties(${test} PROPERTIES LABELS "${labels}" PROCESSORS 2 TIMEOUT 1800
                                              ENVIRONMENT "${HYBRIDSPH_MPI_ENV}")
    endforeach()
  endforeach()
endfunction()

set(dam_fast "resolution.dx=0.05" "time.end=0.8" "output.interval=0.8" "domain.hi=[4.0,5.0]")
set(dam_slow "resolution.dx=0.02" "time.end=1.2" "output.interval=1.2" "domain.hi=[4.0,5.0]")
set(small_fast "resolution.dx=0.04")
set(small_slow "resolution.dx=0.02")
# The dam break's right-wall impact (T ~ 3.3) and run-up; a 5 m tall domain: the splash rises
# above the case's 3 m (a particle a quarter domain above an open tank would be removed, and
# check_stability.py fails a run that removed fluid: the verdict is on the method, not the box).
stability_case(dam_break ${HYBRIDSPH_SOURCE_DIR}/cases/dam_break_2d.yaml dam_fast dam_slow)
stability_case(drop_into_pool ${STABILITY_DIR}/cases/drop_into_pool_box_2d.yaml small_fast
               small_slow)
stability_case(slosh_impact ${STABILITY_DIR}/cases/slosh_impact_2d.yaml small_fast small_slow)
stability_case(wall_impact ${STABILITY_DIR}/cases/wall_impact_2d.yaml small_fast small_slow)
stability_case(thin_sheet ${STABILITY_DIR}/cases/thin_sheet_2d.yaml small_fast small_slow)
# The issue's own scenes (issue 10, item 6), at their hydrostatic start: the circular drop into a
# pool (impact at t = 0.175 s, 1.72 m/s; the crown and jet until 0.5 s) and the linear slosh of a
# tilted surface (period 1.182 s; one period fast, the case's 2.5 s slow).
set(circle_fast "resolution.dx=0.02" "time.end=0.5" "output.interval=0.5")
set(circle_slow "time.end=0.6" "output.interval=0.6")
set(slosh_fast "resolution.dx=0.025" "time.end=1.2" "output.interval=1.2")
set(slosh_slow "output.interval=2.5")
stability_case(drop_circle ${HYBRIDSPH_SOURCE_DIR}/cases/drop_into_pool_2d.yaml circle_fast
               circle_slow)
stability_case(sloshing ${HYBRIDSPH_SOURCE_DIR}/cases/sloshing_2d.yaml slosh_fast slosh_slow)

# Known failures (measured 2026-12-15, 2 ranks, fast variants; docs/method.md, "Walls"):
# eos thin sheet: contained (0.37 dx) but the booked energy rises by 13.9 J = 11.7 % of |E(0)|
# (0 without the wall force, which then let the film reach 0.11 dx from the face).
# DFSPH: no known failure since 2026-12-17 (the wall force with its step limit, method.wall_force
# and method.wall_step; the restart's list rebuild fixed), measured 2026-12-17 on 1 rank (bitwise
# the 2-rank result): dam break +0.337 dx, drop +0.363, slosh impact +0.356 (energy rise
# 0.45 %), wall impact +0.352, thin sheet +0.368 dx. Without the force: +0.0003, +0.270,
# -0.082, +0.232, -0.034 dx. With method.wall_approach 0.2 (the default since 2026-12-17
# evening, docs/method.md "Walls"): thin sheet +0.387 dx (energy 0.20 %), wall impact +0.365,
# slosh impact +0.359 (0.50 %), drop +0.363 dx; the dam break passes (2 ranks). With the step
# limit taken where the step ends (2026-12-22, docs/method.md "A step late"), 2 ranks: thin sheet
# +0.372 dx (energy 0.40 %), wall impact +0.387, slosh impact +0.362 (0.55 %), drop +0.363, dam
# break +0.322 dx; slow variants all pass, the thin sheet's at +0.269 dx (energy 0.50 %).
# eos dam break, slow variant (dx 0.02 m, to t = 1.2 s; label slow, not in CI): with the Verlet
# criterion alone the fluid came to 0.226 dx from a face at t = 0.7063 s (12,908 steps, max
# density error 7.92 %; 2026-12-17 at c5b32cf, and again 2026-12-22 with --list-reuse verlet),
# under the 0.25 dx bound, and was a known failure. With the relative criterion (the default since
# 2026-12-22): 0.2773 dx (12,865 steps), so it passes. Over --skin 0.18 / 0.2 / 0.22 (summation
# order only): verlet 0.249 / 0.226 / 0.254 dx, relative 0.267 / 0.277 / 0.262 dx. As for the
# WCSPH fast variant below, the rounding spread straddles the bound.
# WCSPH dam break, fast variant: contained to 0.2473 dx (t = 0.745 s, 3,340 steps) with the
# relative list criterion (the default since 2026-12-22, docs/benchmarks.md "The relative
# criterion across ranks"), 0.2564 dx with --list-reuse verlet. Both are draws from a rounding
# spread that straddles the bound: over --skin 0.1-0.3 (15 values, each a change of summation
# order only) verlet gave 0.241-0.300 dx (2 of 15 below 0.25), relative 0.241-0.310 (4 of 15).
# WCSPH has no wall-force step limit (DFSPH's, docs/method.md "A step late"), and the head-on
# argument for 0.25 dx does not cover this impact.
foreach(test stability_thin_sheet_hybrid_eos_np2 stability_dam_break_wcsph_np2)
  set_tests_properties(${test} PROPERTIES WILL_FAIL TRUE LABELS "stability;physics;known_failure")
endforeach()
