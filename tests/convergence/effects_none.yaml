# Effects cost only when named (issue 11, item 4; tests/convergence/check_effects.py): a small
# periodic box of liquid at rest, no gravity and no viscosity named. check_effects.py adds
# effects.viscosity / effects.gravity through --set and compares the runs.
name: effects_none
dimension: 2
domain: {lo: [0.0, 0.0], hi: [0.4, 0.4]}
periodic: [x, y]
resolution: {dx: 0.02}
kernel: {type: cubic, support: 2.6}
fluid:
  - box: {lo: [0.0, 0.0], hi: [0.4, 0.4]}
material: {rho0: 1000.0, viscosity: 1.0e-3}
method: {type: wcsph, v_ref: 1.0}
time: {end: 0.01, cfl: 0.25}
output: {interval: 0.0, fields: [velocity, density, pressure]}
