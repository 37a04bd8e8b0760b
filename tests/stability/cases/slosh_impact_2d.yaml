# Sloshing-like: a tank 1 m wide filled to 0.4 m whose water starts with u = 1 m/s in x
# (an impulsively stopped tank): the water slams into the right wall, runs up it, falls
# back and sloshes. dx 0.02 m: 1000 particles.
name: slosh_impact_2d
dimension: 2
domain: {lo: [0.0, 0.0], hi: [1.0, 1.2]}
resolution: {dx: 0.02}
kernel: {type: cubic, support: 2.6}
fluid:
  - box: {lo: [0.0, 0.0], hi: [1.0, 0.4]}
    velocity: [1.0, 0.0]
walls: {sides: [x-, x+, y-], layers: 3}
material: {rho0: 1000.0, viscosity: 1.0e-6}
method: {type: wcsph}
time: {end: 1.0, cfl: 0.25}
output: {interval: 0.1, fields: [velocity, density, pressure]}
effects:
  gravity: [0.0, -9.81]
  viscosity: {model: artificial, alpha: 0.05}
