# Stability map, hard case 3: a thin sheet two particles thick (0.04 x 0.6 m at dx = 0.02, 30 x 2
# particles)
# shot along +x at 3 m/s, 0.3 m above the floor, into the right wall: few neighbours
# everywhere (a free surface on both sides), then a splash.
name: stab_sheet
dimension: 2
domain: {lo: [0.0, 0.0], hi: [1.2, 1.0]}
resolution: {dx: 0.02}
kernel: {type: cubic, support: 2.6}
fluid:
  - box: {lo: [0.0, 0.3], hi: [0.6, 0.34]}
    velocity: [3.0, 0.0]
walls: {sides: [x-, x+, y-], layers: 3}
material: {rho0: 1000.0, viscosity: 1.0e-6}
method: {type: wcsph}
time: {end: 0.3, cfl: 0.25}
output: {interval: 0.0, fields: [velocity, density, pressure]}
effects:
  gravity: [0.0, -9.81]
  viscosity: {model: artificial, alpha: 0.05}
