# SPHERIC benchmark test 2: a 3D dam break hitting a box (MARIN's experiment), Kleefsman et al.
# (2005), "A Volume-of-Fluid based simulation method for wave impact problems", J. Comput.
# Phys. 206, 363-393.
#
# Geometry (x along the tank, y up, z across): a tank 3.22 x 1.0 x 1.0 m; a water column
# 1.228 m long, 0.55 m high and the tank's width at the x+ end (x in [1.992, 3.22]); a box
# obstacle 0.161 m along x, 0.161 m high and 0.403 m across, on the floor, centred across the
# tank (z in [0.2985, 0.7015]), at x in [0.6635, 0.8245]. The tank, column and box sizes were
# checked against PySPH's DamBreak3DGeometry (pysph/examples/_db_geometry.py, after the SPHERIC
# test's description), which places the box's centre 2.5 m from the column's end wall (x =
# 0.72 m here); the x range above is Kleefsman's as commonly quoted (centre 0.744 m) and was not
# checked against the paper itself. The measured data (water heights at four gauges, pressures
# on the box) are the SPHERIC test 2 files; this case is the geometry, not that comparison.
#
# Resolution: dx = 0.03 m (coarse, so that it runs on a small machine): 24,354 fluid particles
# (41 x 18 x 33 sites of the cubic lattice anchored at the tank's corner; the column starts
# hydrostatic) and 27,538 boundary particles (walls on five sides, the box's 0.09 m deep shell).
name: dam_break_obstacle_3d
dimension: 3
domain: {lo: [0.0, 0.0, 0.0], hi: [3.22, 1.0, 1.0]}
resolution: {dx: 0.03}
kernel: {type: cubic, support: 2.0}
fluid:
  - box: {lo: [1.992, 0.0, 0.0], hi: [3.22, 0.55, 1.0]}
    initial: hydrostatic
obstacles:
  - box: {lo: [0.6635, 0.0, 0.2985], hi: [0.8245, 0.161, 0.7015]}
walls: {sides: [x-, x+, y-, z-, z+]}
material: {rho0: 1000.0, viscosity: 1.0e-6}
method: {type: wcsph}
time: {end: 2.0, cfl: 0.25}
output: {interval: 0.05, fields: [velocity, density, pressure]}
effects:
  gravity: [0.0, -9.81, 0.0]
  viscosity: {model: artificial, alpha: 0.05}
