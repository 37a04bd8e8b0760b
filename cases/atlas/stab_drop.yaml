# Stability map, hard case 2: a drop (a 0.16 m square) falls 0.3 m into a 0.2 m deep pool in a
# 0.8 m wide tank (hits at about t = 0.25 s, 2.4 m/s); dx = 0.04: 20 x 5 + 4 x 4 particles.
name: stab_drop
dimension: 2
domain: {lo: [0.0, 0.0], hi: [0.8, 1.0]}
resolution: {dx: 0.04}
kernel: {type: cubic, support: 2.6}
fluid:
  - box: {lo: [0.0, 0.0], hi: [0.8, 0.2]}
  - box: {lo: [0.32, 0.5], hi: [0.48, 0.66]}
walls: {sides: [x-, x+, y-], layers: 3}
material: {rho0: 1000.0, viscosity: 1.0e-6}
method: {type: wcsph}
time: {end: 0.4, cfl: 0.25}
output: {interval: 0.0, fields: [velocity, density, pressure]}
effects:
  gravity: [0.0, -9.81]
  viscosity: {model: artificial, alpha: 0.05}
