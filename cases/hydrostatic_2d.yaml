# A 2D tank of water at rest (hybrid method): after settling, the compression stays below
# eta, the bottom pressure is rho0 g H, and no particle leaves the tank.
name: hydrostatic_2d
dimension: 2
domain: {lo: [0.0, 0.0], hi: [0.5, 0.8]}
resolution: {dx: 0.0125}
kernel: {type: cubic, support: 2.6}
fluid:
  - box: {lo: [0.0, 0.0], hi: [0.5, 0.5]}
walls: {sides: [x-, x+, y-], layers: 3}
material: {rho0: 1000.0, viscosity: 1.0e-6}
# The paper's parameters (Fig. 1) are the defaults: eps 0.6, zeta 1.25, alpha 1, eta 0.01, beta1 1.5;
# the default reading is eos (docs/method.md, "Liquid readings"); the paper's: --set method.reading=paper.
# Other methods on the same tank: --set method.type=wcsph | pcisph.
method: {type: hybrid}
time: {end: 1.0, cfl: 0.25}
output: {interval: 0.1, fields: [velocity, density, pressure, internal_energy, clamped, neighbours]}
effects:
  gravity: [0.0, -9.81]
  viscosity: {model: damped}
