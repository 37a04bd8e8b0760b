# A thin sheet with few neighbours: a vertical sheet two particles thick (0.04 m x 0.4 m)
# falling at 3 m/s onto the floor of a 1 m tank; it spreads into a film along the floor into
# both side walls. dx 0.02 m: 40 particles.
name: thin_sheet_2d
dimension: 2
domain: {lo: [0.0, 0.0], hi: [1.0, 1.0]}
resolution: {dx: 0.02}
kernel: {type: cubic, support: 2.6}
fluid:
  - box: {lo: [0.48, 0.1], hi: [0.52, 0.5]}
    velocity: [0.0, -3.0]
walls: {sides: [x-, x+, y-], layers: 3}
material: {rho0: 1000.0, viscosity: 1.0e-6}
method: {type: wcsph}
time: {end: 0.5, cfl: 0.25}
output: {interval: 0.1, fields: [velocity, density, pressure]}
effects:
  gravity: [0.0, -9.81]
  viscosity: {model: artificial, alpha: 0.05}
