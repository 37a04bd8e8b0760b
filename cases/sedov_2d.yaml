# Sedov-Taylor point blast in 2D (cylindrical symmetry), against its self-similar solution
# (Sedov 1959, "Similarity and Dimensional Methods in Mechanics"; Taylor 1950):
#   R(t) = xi0 (E t^2 / rho0)^(1/4),  xi0 = 1.1538 for gamma = 5/3 in 2D
# (scripts/sedov_constant.py integrates the similarity equations: 1.1538 for n = 2,
# gamma = 5/3; its checks: 1.0040 for n = 2, gamma = 1.4 and Taylor's 1.033 for n = 3,
# gamma = 1.4). E = 1 is put into the 4 central particles as internal energy (pressure
# p_c = (gamma - 1) E / (4 m) at density 1), the ambient gas at rest, rho0 = 1, p = 1e-5
# (strong shock: the ambient pressure is 1e-5 of the post-shock pressure at t = 0.1).
# At t = 0.1 the shock is at R = 1.1538 * 0.1^(1/2) = 0.3649.
#
# Domain: the unit square, periodic (the shock stays 0.13 away from the boundary), a square
# lattice of 50 x 50 particles of mass dx^2 (summation density 0.99976 on this lattice), tiled
# by five boxes that meet on lattice lines (blocks must not overlap).
# Kernel: cubic spline, adaptive H = 2.4 (m / rho)^(1/2), capped at 1.5 times the initial one
# in the evacuated centre (method.h_max_factor).
# Test: tests/physics/test_sod.cpp, SedovTest.ShockRadius2D (the radius of the peak of the
# azimuthally averaged density within 5 % of R(t)).
name: sedov_2d
dimension: 2
domain: {lo: [-0.5, -0.5], hi: [0.5, 0.5]}
periodic: [x, y]
resolution: {dx: 0.02}
kernel: {type: cubic, support: 2.4}
fluid:
  - box: {lo: [-0.02, -0.02], hi: [0.02, 0.02]}   # the blast: 4 particles
    density: 1.0
    pressure: 416.66666666666667
    mass: 0.0004
  - box: {lo: [-0.5, -0.5], hi: [-0.02, 0.5]}
    density: 1.0
    pressure: 1.0e-5
    mass: 0.0004
  - box: {lo: [0.02, -0.5], hi: [0.5, 0.5]}
    density: 1.0
    pressure: 1.0e-5
    mass: 0.0004
  - box: {lo: [-0.02, -0.5], hi: [0.02, -0.02]}
    density: 1.0
    pressure: 1.0e-5
    mass: 0.0004
  - box: {lo: [-0.02, 0.02], hi: [0.02, 0.5]}
    density: 1.0
    pressure: 1.0e-5
    mass: 0.0004
material: {rho0: 1.0}
method: {type: gas, gamma: 1.6666666666666667, smoothing: adaptive, h_max_factor: 1.5,
         av_switch: none, conductivity: 1.0}
time: {end: 0.1, cfl: 0.25}
output: {interval: 0.0, fields: [velocity, density, pressure, internal_energy, mass,
                                 support_radius]}
