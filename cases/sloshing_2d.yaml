# Linear sloshing in a 2D tank from a tilted free surface (issue 10).
#
# Tank L = 1 m wide, mean depth h = 0.5 m; the surface starts tilted, y = 0.5 + 0.05 (x - 0.5)
# (a box cut by a half-space), at the hydrostatic pressure of each column (initial:
# hydrostatic). The tilt is mostly the first mode cos(pi x / L) (its projection holds
# 8 / pi^2 = 81 % of the tilt's amplitude at the walls), whose linear period is
#   T = 2 pi / sqrt(g k tanh(k h)),  k = pi / L:  T = 1.182 s for g = 9.81 m/s^2
# (Lamb, Hydrodynamics, 6th ed., 1932, art. 257; Faltinsen & Timokha, Sloshing, 2009, ch. 4).
# The amplitude (0.025 m at the walls, 5 % of the depth) keeps the motion near linear.
name: sloshing_2d
dimension: 2
domain: {lo: [0.0, 0.0], hi: [1.0, 0.8]}
resolution: {dx: 0.01}
kernel: {type: cubic, support: 2.0}
fluid:
  - box: {lo: [0.0, 0.0], hi: [1.0, 0.6]}
    intersect:
      - half_space: {point: [0.5, 0.5], normal: [-0.05, 1.0]}
    initial: hydrostatic
walls: {sides: [x-, x+, y-]}
material: {rho0: 1000.0, viscosity: 1.0e-6}
method: {type: wcsph}
time: {end: 2.5, cfl: 0.25}
output: {interval: 0.02, fields: [velocity, density, pressure]}
effects:
  gravity: [0.0, -9.81]
  viscosity: {model: artificial, alpha: 0.05}
