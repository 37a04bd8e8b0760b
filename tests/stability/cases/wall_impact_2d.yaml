# High-speed impact on a wall: a 0.2 m square block at 6 m/s hits the right wall of a closed-
# bottom tank (about 2.5 times the dam break's largest surge-front speed, 2 sqrt(g a)).
# A 2.5 m tall domain: the splash rises v^2/(2g) = 1.8 m (the watchdog stops a particle far
# above an open tank). dx 0.02 m: 100 particles.
name: wall_impact_2d
dimension: 2
domain: {lo: [0.0, 0.0], hi: [1.0, 2.5]}
resolution: {dx: 0.02}
kernel: {type: cubic, support: 2.6}
fluid:
  - box: {lo: [0.4, 0.0], hi: [0.6, 0.2]}
    velocity: [6.0, 0.0]
walls: {sides: [x-, x+, y-], layers: 3}
material: {rho0: 1000.0, viscosity: 1.0e-6}
method: {type: wcsph}
time: {end: 0.3, cfl: 0.25}
output: {interval: 0.05, fields: [velocity, density, pressure]}
effects:
  gravity: [0.0, -9.81]
  viscosity: {model: artificial, alpha: 0.05}
