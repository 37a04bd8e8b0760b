# 3D dam break, the reference scene for speed comparisons: a water column 0.6 x 1.2 x 0.6 m
# (x, y, z; gravity along -y) in the corner of a 2.4 x 2.0 x 0.6 m tank, walls on every side but
# the top. dx = 0.6/27: 27 x 54 x 27 = 39,366 fluid particles; cubic kernel with support 2 dx.
# Run with -np 2; other methods through
#   --set method.type=dfsph  or  --set method.type=pcisph
name: dam_break_3d
dimension: 3
domain: {lo: [0.0, 0.0, 0.0], hi: [2.4, 2.0, 0.6]}
resolution: {dx: 0.022222222222222223}
kernel: {type: cubic, support: 2.0}
fluid:
  - box: {lo: [0.0, 0.0, 0.0], hi: [0.6, 1.2, 0.6]}
walls: {sides: [x-, x+, y-, z-, z+]}
material: {rho0: 1000.0, viscosity: 1.0e-6}
method: {type: wcsph}
time: {end: 1.0, cfl: 0.25}
output: {interval: 0.05, fields: [velocity, density, pressure]}
effects:
  gravity: [0.0, -9.81, 0.0]
  viscosity: {model: artificial, alpha: 0.05}
