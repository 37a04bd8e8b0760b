# Sod shock tube as printed in the paper (docs/paper.md, "The paper's experiments"):
#   domain [-0.5, 0.5]; left (rho, p, v) = (1, 1, 0) on [-0.5, 0) with n_h = 1200 particles,
#   right (0.125, 0.1, 0) on (0, 0.5] with n_l = 300, mu = 0, dt = 4e-4, compared at t = 0.15.
# Masses (docs/paper.md point 10): the printed single mass m = 4.39e-3 does not reproduce the
# densities (1200 * 4.39e-3 / 0.5 = 10.5, not 1), so each block takes its mass from
# rho * dx (no mass override): dx_left = 0.5/1200, dx_right = 0.5/300, i.e. 4:1 spacing and
# masses m_left = 4.17e-4, m_right = 2.08e-4 (up to the lattice normalisation of
# src/scene.cpp, which makes the summation density of each block at rest exactly its rho).
#
# Padding: no walls, not periodic, so the ends are free surfaces whose rarefactions travel
# inwards at the sound speed (0.18 on the left, 0.16 on the right by t = 0.15). The gas
# continues both lattices out to [-0.7, 0.7] (1680 + 420 particles) so that these
# disturbances stay outside [-0.52, 0.53] and never reach the compared range [-0.4, 0.4]. The
# domain box [-1.5, 1.5] only sizes the cell grid (room for end particles flying off).
#
# Kernel: one fixed support radius H = kernel.support * resolution.dx for every particle
# (method.smoothing: fixed, the paper's setting; cases/sod_equal_mass.yaml uses adaptive h). resolution.dx is the low-density spacing; H = 3 dx_right = 0.005 gives the
# right state 4 neighbours at rest and the left 24, and keeps the printed dt = 4e-4 within
# the CFL limit: dt (c + |v|) / h ~ 4e-4 * 2.2 / 0.0025 = 0.35 in the shocked gas.
name: sod_paper
dimension: 1
domain: {lo: [-1.5], hi: [1.5]}
resolution: {dx: 0.0016666666666666668}
kernel: {type: cubic, support: 3.0}
fluid:
  - box: {lo: [-0.7], hi: [0.0]}
    dx: 0.00041666666666666664
    density: 1.0
    pressure: 1.0
  - box: {lo: [0.0], hi: [0.7]}
    density: 0.125
    pressure: 0.1
material: {rho0: 1.0}
method: {type: gas, flavour: classical, gamma: 1.4, smoothing: fixed, av_alpha: 1.0,
         av_beta: 2.0, av_switch: none, conductivity: 1.0}
time: {end: 0.15, dt: 4.0e-4}
output: {interval: 0.0, fields: [velocity, density, pressure, internal_energy, mass, support_radius]}
