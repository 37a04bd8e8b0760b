"""Checks that the PNG files render_views.py wrote show a picture: each file exists, is at
least the panels' size, and has many distinct colours (a blank or one-colour image fails).
Run with pvpython (VTK reads the PNG; no display needed):

    pvpython check_png.py DIR NAME.png [NAME.png ...]
"""
import os
import sys

from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOImage import vtkPNGReader

import numpy as np


def check(path):
    if not os.path.isfile(path):
        return f"{path}: missing"
    reader = vtkPNGReader()
    reader.SetFileName(path)
    reader.Update()
    image = reader.GetOutput()
    width, height, _ = image.GetDimensions()
    pixels = vtk_to_numpy(image.GetPointData().GetScalars())
    colours = len(np.unique(pixels.reshape(len(pixels), -1), axis=0))
    print(f"{os.path.basename(path)}: {width} x {height}, {colours} colours")
    if width < 400 or height < 100:
        return f"{path}: {width} x {height} is smaller than the panels"
    if colours < 16:
        return f"{path}: only {colours} colours (an empty picture)"
    return None


errors = [e for e in (check(os.path.join(sys.argv[1], name)) for name in sys.argv[2:]) if e]
for e in errors:
    print("FAILED", e)
sys.exit(1 if errors else 0)
