# Sod shock tube (Sod 1978), the standard SPH convergence setup: equal particle masses, so the
# 8:1 density jump is an 8:1 spacing jump (e.g. Price 2012, JCP 231, 759, section 5), in the
# setup of SWIFT's examples/HydroTests/SodShock_1D (Schaller et al. 2024, MNRAS 530, 2378;
# SPHENIX: Borrow et al. 2022, MNRAS 511, 2367):
#   left  (rho, p, v) = (1, 1, 0)      on [-0.5, 0)
#   right (rho, p, v) = (0.125, 0.1, 0) on (0, 0.5],  gamma = 1.4, compared at t = 0.15
# with 400 k particles on the left and 50 k on the right (dx_L = 1/(800 k), dx_R = 8 dx_L),
# all of one mass; this file is k = 1. SWIFT's periodic box holds two such tubes, so its
# "900 particles" is k = 1. Measure: L1(rho) = mean |rho - rho_exact| over the particles within
# 0.5 of the interface (all of them here), against the exact Riemann solution (Toro 2009,
# ch. 4; tests/support/riemann.hpp). SWIFT/SPHENIX: 3.02e-3, 1.70e-3, 1.09e-3, 7.15e-4 for
# k = 1, 2, 4, 8 (issue 10; tests/physics/test_sod.cpp asserts them as bounds).
#
# Closed ends: both ends are reflecting walls (method gas: mirror images, docs/method.md). By
# t = 0.15 the rarefaction head is at -0.18 and the shock at 0.26, so the walls see gas at rest.
# Other resolutions: --set resolution.dx=0.01/k --set fluid[0].dx=0.00125/k
#   --set fluid[0].mass=M/k --set fluid[1].mass=M/k (written out as numbers).
#
# Kernel and time step: SWIFT's SodShock_1D parameters (its sodShock.yml), converted to this
# code's conventions. Cubic spline (SWIFT's default kernel), adaptive smoothing lengths with
# the grad-h terms at SWIFT's resolution_eta = 1.2348: SWIFT's h is H / gamma_K with
# gamma_K = 1.732051 for the 1D cubic spline (SWIFT's kernel_hydro.h), so H_i = 1.732051 *
# 1.2348 (m_i / rho_i) = 2.1387 (m_i / rho_i) (kernel.support; before: 2.4, Price's eta = 1.2
# with h = H / 2). SWIFT's CFL_condition = 0.1 in dt = 2 CFL H / v_sig is cfl = 0.2 in this
# code's dt = cfl H / v_sig (time.cfl; before: 0.25). Measured over k = 1, 2, 4, 8 in
# docs/method.md ("Gas", Sod table). Constant alpha = 1, beta = 2 (no switch: on this tube the
# Cullen & Dehnen and Morris & Monaghan switches measured 15-30 % higher L1, docs/method.md)
# and Price's (2008) conductivity.
#
# Support cap: h_max_factor 1.1 (default 2). The largest support on this tube is the
# undisturbed right state's initial one (the shock compresses the right gas, the fan's H grows
# 2.35-fold from the left's, 1/8 of the right's), so no particle reaches 1.1 times it
# (summary.json h_capped = 0 measured at k = 1, 2, 4); the lists and cells sized for 1.1
# instead of 2 times it cut the CPU time by 37 % (k = 4, 1 rank: 9.6 s against 15.1 s) for the
# same L1 (7.5174e-4 both). docs/method.md, "Gas": why the grid does not follow H.
#
# Mass: M = rho dx / s = 0.00125 / 1.00015236 with s = dx sum_j W(j dx) = 1.00015236, the
# summation density of a uniform chain at H = 2.1387 dx (cubic spline), so that both uniform
# states start at exactly their densities (SWIFT's makeIC.py uses rho dx; at H = 2.4 dx that
# put the states 0.18 % high, a constant error of ~1e-3 in L1 at every k: docs/method.md).
name: sod_equal_mass
dimension: 1
domain: {lo: [-0.5], hi: [0.5]}
walls: {sides: [x-, x+]}
resolution: {dx: 0.01}
kernel: {type: cubic, support: 2.1387}
fluid:
  - box: {lo: [-0.5], hi: [0.0]}
    dx: 0.00125
    density: 1.0
    pressure: 1.0
    mass: 0.001249809581831388
  - box: {lo: [0.0], hi: [0.5]}
    density: 0.125
    pressure: 0.1
    mass: 0.001249809581831388
material: {rho0: 1.0}
method: {type: gas, flavour: classical, gamma: 1.4, smoothing: adaptive, h_max_factor: 1.1,
         av_switch: none, av_alpha: 1.0, av_beta: 2.0, conductivity: 1.0}
time: {end: 0.15, cfl: 0.2}
output: {interval: 0.0, fields: [velocity, density, pressure, internal_energy, mass,
                                 support_radius, av_alpha]}
