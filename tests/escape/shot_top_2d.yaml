# Fluid particles shot out of an open tank (docs/running.md, "Fluid that leaves the domain is removed";
# tests/escape): a pool 0.4 m wide, 0.1 m deep at rest in a 0.4 m square domain walled on x-,
# x+ and y- (the top is open), and two particles thrown out of it. The watchdog's margin
# beyond the box is the support + the walls' depth + a quarter of the domain: 0.04 + 0.06 +
# 0.1 = 0.2 m on both axes.
#   * The first block's site (0.05, 0.39) flies at (6, 1.5) m/s over the x+ wall (at least
#     0.06 m above its top particles, beyond the support) and passes x = 0.6 m at t ~ 0.092 s
#     still above the wall's top (y ~ 0.49 m): it went over the wall, not through it; removed.
#   * The second block's site (0.29, 0.31) is thrown up at 8 m/s (it would rise 3.3 m) and
#     passes y = 0.6 m at t ~ 0.037 s; removed. On 2 ranks it lies in the second slab.
# They are the first blocks, ids 0 and 1: the pool's ids are renumbered after each removal.
name: shot_top_2d
dimension: 2
domain: {lo: [0.0, 0.0], hi: [0.4, 0.4]}
resolution: {dx: 0.02}
kernel: {type: cubic, support: 2.0}
fluid:
  - box: {lo: [0.04, 0.38], hi: [0.06, 0.40]}
    velocity: [6.0, 1.5]
  - box: {lo: [0.28, 0.30], hi: [0.30, 0.32]}
    velocity: [0.0, 8.0]
  - box: {lo: [0.0, 0.0], hi: [0.4, 0.1]}
    initial: hydrostatic
walls: {sides: [x-, x+, y-], layers: 3}
material: {rho0: 1000.0}
method: {type: wcsph}
time: {end: 0.1, cfl: 0.25}
output: {interval: 0.025, fields: [velocity, density, pressure, mass]}
effects:
  gravity: [0.0, -9.81]
  viscosity: {model: artificial, alpha: 0.05}
