# A fluid particle that leaves through a wall (tests/escape): one particle thrown up at 8 m/s
# toward the walled top of a 0.4 m square box (walls on all four sides) with a fixed step of
# 0.05 s, so that it jumps the top wall in one step (y: 0.31 -> 0.685 m, past the watchdog's
# margin of 0.2 m above the top) without meeting a wall particle. That is not physics: the
# watchdog stops the run (exit status 3, "it left the domain through a wall").
name: shot_wall_2d
dimension: 2
domain: {lo: [0.0, 0.0], hi: [0.4, 0.4]}
resolution: {dx: 0.02}
kernel: {type: cubic, support: 2.0}
fluid:
  - box: {lo: [0.18, 0.30], hi: [0.20, 0.32]}
    velocity: [0.0, 8.0]
walls: {sides: [x-, x+, y-, y+], layers: 3}
material: {rho0: 1000.0}
method: {type: wcsph}
time: {end: 0.5, dt: 0.05}
output: {interval: 0.0, fields: [velocity, density]}
effects:
  gravity: [0.0, -9.81]
