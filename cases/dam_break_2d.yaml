# 2D dam break: a water column 1 m wide and 2 m high collapses in a 4 m tank
# (Martin & Moyce 1952; surge-front data in data/reference/dam_break_surge_front.csv).
# 50 x 100 = 5,000 fluid particles. Run with -np 1 or 2; other methods through
#   --set method.type=pcisph  or  --set method.type=hybrid
name: dam_break_2d
dimension: 2
domain: {lo: [0.0, 0.0], hi: [4.0, 3.0]}
resolution: {dx: 0.02}
kernel: {type: cubic, support: 2.6}
fluid:
  - box: {lo: [0.0, 0.0], hi: [1.0, 2.0]}
walls: {sides: [x-, x+, y-], layers: 3}
material: {rho0: 1000.0, viscosity: 1.0e-6}
method: {type: wcsph}
time: {end: 1.0, cfl: 0.25}
output: {interval: 0.05, fields: [velocity, density, pressure]}
effects:
  gravity: [0.0, -9.81]
  viscosity: {model: artificial, alpha: 0.05}
