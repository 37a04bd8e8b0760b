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

# stability_case(NAME FILE FAST_SETS SLOW_SETS) (the names of two lists of --set overrides):
# stability_NAME_METHOD_np2 (fast) and stability_NAME_METHOD_slow_np2 (label slow) for every
# method. A known failure TEST is STABILITY_KNOWN_<TEST> = "CHECK LO HI", set above the cases:
# check_stability.py --known-failure CHECK LO HI asserts that check's measured band, the others
# their bounds (tests/CMakeLists.txt, "Known failures").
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
      set(known)
      if(DEFINED STABILITY_KNOWN_${test})
        set(known --known-failure ${STABILITY_KNOWN_${test}})
        list(APPEND labels known_failure)
      endif()
      add_test(NAME ${test}
               COMMAND ${Python3_EXECUTABLE} ${STABILITY_DIR}/check_stability.py
                       --binary $<TARGET_FILE:hybridsph> --case ${file} --ranks 2
                       --min-gap 0.25 --energy-fraction 0.01 --label ${method} ${args} ${known}
                       -- ${HYBRIDSPH_MPIEXEC})
      set_tests_properties(${test} PROPERTIES LABELS "${labels}" PROCESSORS 2 TIMEOUT 600
                                              ENVIRONMENT "${HYBRIDSPH_MPI_ENV}")
    endforeach()
  endforeach()
endfunction()

# Known failures (fast variants; docs/method.md, "Walls"). Each band: measured at commit 0e083b0
# (src as in 83c45d1, Release build) with `check_stability.py --measure` and the entry's --set
# overrides on 2 ranks; the spread with `hybridsph CASE --set ...` on 1, 2 and 3 ranks and with
# --skin (the lists' skin: a change of summation order only).
# eos thin sheet: contained (0.372 dx) but the booked energy rises by 18.17 J = 13.87 % of |E(0)|
# (bound 1 %); 0 without the wall force, which then lets the film reach 0.11 dx from the face;
# the rise stays for D = 1, 2.5, 5 v_ref^2 (11.5 %, 11.7 %, 10.7 % on an earlier commit), so it
# is not the force's own integration error (probably the core's booked pair energy in the film
# the force holds up). Not resolved. Spread: 0.1386899 on 1, 2, 3 ranks and --skin 0.15, 0.2,
# 0.25, 0.3 (bitwise the same but for the last digits); band 13.87 % +- 6 % of it.
set(STABILITY_KNOWN_stability_thin_sheet_hybrid_eos_np2 energy 0.130 0.147)
# WCSPH dam break: the closest approach to a face is a draw from a rounding spread that straddles
# the 0.25 dx bound. WCSPH has no wall-force step limit (DFSPH's, docs/method.md "A step late"),
# and the head-on argument for 0.25 dx does not cover this impact. Measured: 0.2473 dx (t = 0.745
# s, 3,340 steps), bitwise the same on 1, 2 and 3 ranks; over --skin 0.12 / 0.15 / 0.25 / 0.3:
# 0.302 / 0.263 / 0.310 / 0.277 dx (earlier, over 15 skins in 0.1-0.3: 0.241-0.310 dx, 4 of 15
# below 0.25; with --list-reuse verlet 0.241-0.300). The figure asserted is the run's min face
# distance in a band that holds the whole measured spread, 0.241-0.310 dx widened by 0.02 dx, so
# the entry does not flip with summation order: it fails when a step limit or a fix lifts the
# approach above the band (then assert the 0.25 dx bound again), or the fluid comes closer.
set(STABILITY_KNOWN_stability_dam_break_wcsph_np2 contained 0.22 0.33)
# Not a known failure, but near its bound: the eos dam break, slow variant, 0.2773 dx with the
# relative list criterion (the default), 0.267 / 0.277 / 0.262 dx over --skin 0.18 / 0.2 / 0.22
# (summation order only; with --list-reuse verlet 0.249 / 0.226 / 0.254 dx).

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
