# A circular water drop falling into a pool at rest (issue 10).
#
# The pool (1 m wide, 0.4 m deep) starts at its hydrostatic pressure (initial: hydrostatic:
# p = rho0 g (0.4 m - y), and for WCSPH the density Tait's equation gives for it); the drop
# (radius 0.1 m, centre 0.25 m above the surface) starts at rest and at zero pressure.
#
# Reference: before the impact the drop falls freely, touching the surface at
#   t = sqrt(2 * 0.15 m / g) = 0.175 s with a speed of sqrt(2 g 0.15 m) = 1.72 m/s;
# the impact (crater, crown, central jet) is the regime of a drop splashing into a deep pool,
# Rein (1993), "Phenomena of liquid drop impact on solid and liquid surfaces", Fluid Dyn. Res.
# 12, 61-93 (here far from the drop's own scales: no surface tension, 10 particles a radius).
name: drop_into_pool_2d
dimension: 2
domain: {lo: [0.0, 0.0], hi: [1.0, 1.0]}
resolution: {dx: 0.01}
kernel: {type: cubic, support: 2.0}
fluid:
  - box: {lo: [0.0, 0.0], hi: [1.0, 0.4]}
    initial: hydrostatic
  - circle: {centre: [0.5, 0.65], radius: 0.1}
walls: {sides: [x-, x+, y-]}
material: {rho0: 1000.0, viscosity: 1.0e-6}
method: {type: wcsph}
time: {end: 0.6, cfl: 0.25}
output: {interval: 0.02, fields: [velocity, density, pressure]}
effects:
  gravity: [0.0, -9.81]
  viscosity: {model: artificial, alpha: 0.05}
