# Sod shock tube in 2D (Sod 1978; the 2D equal-mass setup of e.g. Price 2012, JCP 231, 759,
# section 5, and SWIFT's examples/HydroTests/SodShock_2D): the states of cases/sod_equal_mass.yaml
#   left  (rho, p, v) = (1, 1, 0)      on x in [-0.5, 0)
#   right (rho, p, v) = (0.125, 0.1, 0) on x in (0, 0.5],  gamma = 1.4, compared at t = 0.15
# across a strip periodic in y (width 0.1), with reflecting walls at x = -0.5 and 0.5.
# Equal masses: the 8:1 density jump is a sqrt(8):1 spacing jump on square lattices, here
# 17 rows left and 6 right (dx_L = 0.1/17, dx_R = 0.1/6, ratio 2.83, masses 3.46e-5 and
# 3.47e-5: equal to 0.3 %, both rho dx^2), 1445 + 180 particles.
# Reference: the exact Riemann solution (Toro 2009, ch. 4; tests/support/riemann.hpp), with
# p* = 0.30313 and the shock at x = 0.2628 at t = 0.15.
# Test: tests/physics/test_sod.cpp, Sod2DTest.StarPressureAndShock (the plateau pressure within
# 3 % of p*, the shock within 3 smoothing lengths of the shocked gas).
name: sod_2d
dimension: 2
domain: {lo: [-0.5, 0.0], hi: [0.5, 0.1]}
periodic: [y]
walls: {sides: [x-, x+]}
resolution: {dx: 0.016666666666666666}
kernel: {type: cubic, support: 2.4}
fluid:
  - box: {lo: [-0.5, 0.0], hi: [0.0, 0.1]}
    dx: 0.0058823529411764705
    density: 1.0
    pressure: 1.0
    mass: 3.4602076124567475e-05
  - box: {lo: [0.0, 0.0], hi: [0.5, 0.1]}
    density: 0.125
    pressure: 0.1
    mass: 3.4722222222222222e-05
material: {rho0: 1.0}
method: {type: gas, gamma: 1.4, smoothing: adaptive, av_switch: none, conductivity: 1.0}
time: {end: 0.15, cfl: 0.25}
output: {interval: 0.0, fields: [velocity, density, pressure, internal_energy, mass,
                                 support_radius]}
