# Stability map, hard case 1: dam-break wall impact. A 0.4 x 0.8 m column collapses in a 1 m
# wide tank and hits the right wall at about t = 0.3 s; 10 x 20 particles at dx = 0.04.
name: stab_wall_impact
dimension: 2
domain: {lo: [0.0, 0.0], hi: [1.0, 1.2]}
resolution: {dx: 0.04}
kernel: {type: cubic, support: 2.6}
fluid:
  - box: {lo: [0.0, 0.0], hi: [0.4, 0.8]}
walls: {sides: [x-, x+, y-], layers: 3}
material: {rho0: 1000.0, viscosity: 1.0e-6}
method: {type: wcsph}
time: {end: 0.5, cfl: 0.25}
output: {interval: 0.0, fields: [velocity, density, pressure]}
effects:
  gravity: [0.0, -9.81]
  viscosity: {model: artificial, alpha: 0.05}
