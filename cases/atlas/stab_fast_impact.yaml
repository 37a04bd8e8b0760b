# Stability map, hard case 4: a high-speed impact. A 0.2 m square block (10 x 10 particles at
# dx = 0.02) resting on the floor is thrown at 8 m/s into the right wall 0.3 m away (impact at
# t = 0.04 s), four times the free-fall speed sqrt(2 g H) = 2 m/s of the block; the methods'
# default reference speed takes the initial 8 m/s (--validate: v_ref 8 m/s, c0 80 m/s for WCSPH),
# so the step shrinks with it. The domain is 4 m high:
# the splash rises up to v^2 / (2 g) = 3.3 m, and a particle above the domain would be removed
# (README, "Fluid that leaves the domain is removed"; scripts/stability_map.py notes it: a
# verdict on the box, not on the method).
name: stab_fast_impact
dimension: 2
domain: {lo: [0.0, 0.0], hi: [0.8, 4.0]}
resolution: {dx: 0.02}
kernel: {type: cubic, support: 2.6}
fluid:
  - box: {lo: [0.3, 0.0], hi: [0.5, 0.2]}
    velocity: [8.0, 0.0]
walls: {sides: [x-, x+, y-], layers: 3}
material: {rho0: 1000.0, viscosity: 1.0e-6}
method: {type: wcsph}
time: {end: 0.15, cfl: 0.25}
output: {interval: 0.0, fields: [velocity, density, pressure]}
effects:
  gravity: [0.0, -9.81]
  viscosity: {model: artificial, alpha: 0.05}
