# A square drop (0.2 m, boxes only) falls 0.3 m into a pool 0.3 m deep in a 1 m tank: the
# splash runs up both side walls (issue 10's "drop into a pool", until the scene helper's
# circle and cases/drop_into_pool_2d.yaml exist; tests/stability/CMakeLists.txt switches).
# Impact speed sqrt(2 g 0.3) = 2.4 m/s. dx 0.02 m: 750 pool + 100 drop particles.
name: drop_into_pool_box_2d
dimension: 2
domain: {lo: [0.0, 0.0], hi: [1.0, 1.2]}
resolution: {dx: 0.02}
kernel: {type: cubic, support: 2.6}
fluid:
  - box: {lo: [0.0, 0.0], hi: [1.0, 0.3]}
  - box: {lo: [0.4, 0.6], hi: [0.6, 0.8]}
walls: {sides: [x-, x+, y-], layers: 3}
material: {rho0: 1000.0, viscosity: 1.0e-6}
method: {type: wcsph}
time: {end: 0.8, cfl: 0.25}
output: {interval: 0.1, fields: [velocity, density, pressure]}
effects:
  gravity: [0.0, -9.81]
  viscosity: {model: artificial, alpha: 0.05}
