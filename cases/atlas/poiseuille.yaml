# Poiseuille flow start-up (Morris, Fox & Zhu 1997, J. Comput. Phys. 136, 214): fluid at rest
# between two plates y = 0 and y = d = 1 m, periodic along x, driven from t = 0 by a body force
# F = 0.008 m/s^2 along +x (effects.gravity is the body force). nu = 0.01 m^2/s: the steady
# profile F y (d - y) / (2 nu) peaks at u_max = F d^2 / (8 nu) = 0.1 m/s (Re = u_max d / nu = 10);
# the start-up follows the series of data/reference/README.md (sign for a force along +x
# in scripts/sphrun.py, poiseuille()); the viscous time d^2 / nu = 100 s, compared at t = 10 s
# (the lowest mode at exp(-pi^2 / 10) = 0.37 of its start). Reference speed u_max (the default
# sqrt(2 g H) would take the body force for gravity): c0 = 10 u_max for WCSPH and PCISPH.
# 12 x 20 particles at dx = 0.05 (the periodic width 0.6 m holds a whole number of spacings
# for dx = 1/10, 1/15, 1/20, 1/30, 1/40); scripts/atlas.py refines with --set resolution.dx=...
name: poiseuille
dimension: 2
domain: {lo: [0.0, 0.0], hi: [0.6, 1.0]}
periodic: [x]
resolution: {dx: 0.05}
kernel: {type: cubic, support: 2.6}
fluid:
  - box: {lo: [0.0, 0.0], hi: [0.6, 1.0]}
walls: {sides: [y-, y+], layers: 3}
material: {rho0: 1000.0, viscosity: 0.01}
method: {type: wcsph, v_ref: 0.1}
time: {end: 10.0, cfl: 0.25}
output: {interval: 0.0, fields: [velocity, density, pressure]}
effects:
  gravity: [0.008, 0.0]
  viscosity: {model: laminar}
