# A fluid particle shot out of an open tank (README, "Runs that fail"; tests/escape): a pool
# 0.4 m wide, 0.1 m deep at rest in a 0.4 m square domain walled on x-, x+ and y- (the top is
# open), and one particle (the first block [0.28, 0.30] x [0.30, 0.32] holds the lattice site
# (0.29, 0.31); on 2 ranks it lies in the second slab) thrown up at 8 m/s. It would rise
# v^2 / (2 g) = 3.3 m: it passes the watchdog's margin above the top (support + walls' depth
# + a quarter of the domain: 0.04 + 0.06 + 0.1 m, y > 0.6 m) at t ~ 0.04 s, and is removed;
# the run continues.
name: shot_top_2d
dimension: 2
domain: {lo: [0.0, 0.0], hi: [0.4, 0.4]}
resolution: {dx: 0.02}
kernel: {type: cubic, support: 2.0}
fluid:
  - box: {lo: [0.28, 0.30], hi: [0.30, 0.32]}  # first: id 0, the others renumbered after it
    velocity: [0.0, 8.0]
  - box: {lo: [0.0, 0.0], hi: [0.4, 0.1]}
    initial: hydrostatic
walls: {sides: [x-, x+, y-], layers: 3}
material: {rho0: 1000.0}
method: {type: wcsph}
time: {end: 0.08, cfl: 0.25}
output: {interval: 0.02, fields: [velocity, density, pressure, mass]}
effects:
  gravity: [0.0, -9.81]
  viscosity: {model: artificial, alpha: 0.05}
