# Sod shock tube (Sod 1978), equal particle masses, at the resolutions of the SWIFT/SPHENIX
# convergence anchor (issue 11): 400 k particles on [-0.5, 0) and 50 k on (0, 0.5], k = 1, 2,
# 4, 8; the anchor's L1(rho), mean |rho - rho_exact| over the particles within 0.5 of the
# interface at t = 0.15, is 3.02e-3 / 1.70e-3 / 1.09e-3 / 7.15e-4. This file is k = 1
# (dx 1/800 left, 1/100 right, mass 1/800); scripts/atlas.py sets k through
#   --set resolution.dx=1/(100 k) --set fluid[0].dx=1/(800 k)
#   --set fluid[0].mass=1/(800 k) --set fluid[1].mass=1/(800 k)
#   left  (rho, p, v) = (1, 1, 0), right (0.125, 0.1, 0), gamma = 1.4.
# Padding: no walls, not periodic: each end is a free surface whose rarefaction moves in at
# the sound speed (1.18 left, 1.06 right: 0.18 and 0.16 by t = 0.15). The gas continues both
# states to [-0.9, 0.9], so those disturbances stay outside [-0.72, 0.74] (plus a support
# radius) and never reach the compared range [-0.5, 0.5]. The domain [-2, 2] only sizes the
# cell grid (room for end particles flying off into the vacuum).
# Kernel: one support radius H = 2.4 dx_right for every particle, as cases/sod_equal_mass.yaml
# (h = 1.2 dx on the low-density side; the dense side is over-smoothed relative to an
# adaptive-h code such as SWIFT at the same particle number).
name: sod_anchor
dimension: 1
domain: {lo: [-2.0], hi: [2.0]}
resolution: {dx: 0.01}
kernel: {type: cubic, support: 2.4}
fluid:
  - box: {lo: [-0.9], hi: [0.0]}
    dx: 0.00125
    density: 1.0
    pressure: 1.0
    mass: 0.00125
  - box: {lo: [0.0], hi: [0.9]}
    density: 0.125
    pressure: 0.1
    mass: 0.00125
material: {rho0: 1.0}
method: {type: gas, flavour: classical, gamma: 1.4, av_alpha: 1.0, av_beta: 2.0,
         av_switch: false, conductivity: 1.0}
time: {end: 0.15, cfl: 0.25}
output: {interval: 0.0, fields: [velocity, density, pressure, internal_energy, mass]}
