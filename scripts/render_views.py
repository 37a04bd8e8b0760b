#!/usr/bin/env pvpython
"""Renders the standard views of a hybridsph run to PNG with ParaView.

Usage (headless, through scripts/render_views.sh, which starts pvpython under xvfb-run when
there is no display; with one, pvpython runs it directly):

    bash scripts/render_views.sh OUTPUT_DIR [--out PNG_DIR] [--times T ...]
                                 [--count N] [--fields velocity,pressure] [--panel-width PX]

OUTPUT_DIR is a run's output folder (it holds series.xmf, walls.xmf and snapshot_NNNNN.h5).
For each field (default: velocity magnitude and pressure, those the run wrote) one PNG holds a
row of panels, the fluid at N times side by side (default 4, evenly spread over the run and
snapped to the nearest snapshot), the wall particles in grey, a time label in each panel and
one colour bar (in the first panel). One colour range per image, so panels compare directly:
from the 0.5th to the 99.5th percentile of the field over the panels' snapshots (one particle's
pressure spike does not wash out the rest), or --range FIELD=LO:HI.

2D runs: the x-y plane, parallel projection. 3D runs: a perspective view from the front and
above, without the front (z+) wall, the other walls shaded by the side they line. 1D runs are
refused (plot them).

Writes PNG_DIR/velocity.png, PNG_DIR/pressure.png, ... (PNG_DIR defaults to OUTPUT_DIR/views;
a run's folder may hold it: --overwrite removes only the run's own files).

Without an X server pvpython 5.11 segfaults at the first render (vtkXRenderWindowInteractor,
XSync); render_views.sh says why it runs Xvfb with -noreset.
"""

import argparse
import math
import os
import sys
import tempfile
import xml.etree.ElementTree as ET

import numpy as np

FIELDS = {
    # name in the output: (colour bar title, vector component shown, colour map, scale)
    "velocity": ("velocity magnitude [m/s]", "Magnitude", "Viridis (matplotlib)", 1.0),
    "pressure": ("pressure [Pa]", None, "Cool to Warm", 1.0),  # in kPa from 10 kPa up
    "density": ("density [kg/m^3]", None, "Cool to Warm", 1.0),
}


def wall_shades(P, dx):
    """Per 3D wall particle, the RGB grey of the side of the walls' box it is nearest to, among
    the sides that carry a wall (an open top carries none): floor darker, back lighter."""
    n = P.shape[0]
    lo, hi = P.min(axis=0), P.max(axis=0)
    grey = {0: 0.70, 1: 0.70, 2: 0.55, 3: 0.70, 4: 0.82, 5: 0.82}  # x-, x+, y-, y+, z-, z+
    best, shade = np.full(n, np.inf), np.full(n, 0.70)
    for a in range(3):
        area = float(np.prod([max(hi[b] - lo[b], dx) for b in range(3) if b != a]))
        for side, ref in ((0, lo[a]), (1, hi[a])):
            d = np.abs(P[:, a] - ref)
            if np.count_nonzero(d < 0.5 * dx) < 0.5 * area / dx ** 2:
                continue  # no wall on this side
            closer = d < best
            best[closer] = d[closer]
            shade[closer] = grey[2 * a + side]
    return np.repeat(np.round(255 * shade).astype(np.uint8)[:, None], 3, axis=1)


def nice_ticks(lo, hi):
    """Round tick values inside (lo, hi), none too close to the range labels at the ends."""
    span = hi - lo
    raw = span / 4.0
    mag = 10.0 ** math.floor(math.log10(raw))
    step = min((m * mag for m in (1.0, 2.0, 2.5, 5.0, 10.0)), key=lambda x: abs(x - raw))
    first = math.ceil(lo / step) * step
    ticks = []
    k = 0
    while first + k * step < hi:
        t = first + k * step
        if t - lo > 0.12 * span and hi - t > 0.12 * span:
            ticks.append(round(t, 12))
        k += 1
    return ticks


def parse_args():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("output_dir", help="a run's output folder (series.xmf, walls.xmf, snapshots)")
    ap.add_argument("--out", help="folder for the PNGs (default OUTPUT_DIR/views)")
    ap.add_argument("--times", type=float, nargs="+",
                    help="simulated times of the panels [s] (each snapped to the nearest snapshot)")
    ap.add_argument("--count", type=int, default=4,
                    help="number of panels when --times is not given (default 4)")
    ap.add_argument("--fields", default="velocity,pressure",
                    help="comma-separated fields, from velocity, pressure, density "
                         "(default velocity,pressure)")
    ap.add_argument("--panel-width", type=int, default=0,
                    help="width of one panel in pixels (default 360 in 2D, 420 in 3D)")
    ap.add_argument("--range", action="append", default=[], metavar="FIELD=LO:HI",
                    help="fixed colour range of a field in SI units, e.g. --range velocity=0:6 "
                         "--range pressure=0:3e4")
    ap.add_argument("--radius", type=float, default=0.0,
                    help="drawn particle radius [m] (default 0.6 times the snapshot's dx: neighbours overlap)")
    return ap.parse_args()


def die(msg):
    print(f"render_views.py: {msg}", file=sys.stderr)
    sys.exit(2)


def read_series(path):
    """(time, h5 file) of each fluid snapshot listed in series.xmf, in time order."""
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as e:
        die(f"cannot read {path}: {e}")
    entries = []
    for grid in root.iter("Grid"):
        if grid.get("GridType") != "Uniform":
            continue
        time = grid.find("Time")
        item = grid.find("Geometry/DataItem")
        if time is None or item is None:
            continue
        h5 = item.text.strip().split(":")[0]
        entries.append((float(time.get("Value")), os.path.join(os.path.dirname(path), h5)))
    if not entries:
        die(f"{path} lists no snapshots")
    return sorted(entries)


def snapshot_attrs(h5path):
    """The snapshot's attributes (dx, dimension, case, method, ...), or {} without h5py."""
    try:
        import h5py
    except ImportError:
        return {}
    with h5py.File(h5path, "r") as f:
        return {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}


def field_values(h5path, name):
    """The fluid's values of a field (magnitude for vectors), or None without h5py."""
    try:
        import h5py
    except ImportError:
        return None
    with h5py.File(h5path, "r") as f:
        if f"fluid/{name}" not in f:
            return None
        a = np.asarray(f[f"fluid/{name}"])
    return np.linalg.norm(a, axis=1) if a.ndim == 2 else a


def pick_times(entries, wanted, count):
    times = [t for t, _ in entries]
    if wanted is None:
        count = max(1, count)
        t0, t1 = times[0], times[-1]
        wanted = [t0 + (t1 - t0) * k / max(1, count - 1) for k in range(count)]
    picked = []
    for w in wanted:
        k = min(range(len(times)), key=lambda i: abs(times[i] - w))
        if k not in picked:
            picked.append(k)
    return [entries[k] for k in picked]


def main():
    args = parse_args()
    run = args.output_dir.rstrip("/")
    series = os.path.join(run, "series.xmf")
    walls_xmf = os.path.join(run, "walls.xmf")
    if not os.path.isfile(series):
        die(f"no {series}: give a run's output folder (e.g. out/dam_break_2d)")
    entries = read_series(series)
    panels = pick_times(entries, args.times, args.count)
    attrs = snapshot_attrs(panels[0][1])

    # Imported only now: paraview.simple takes a few seconds, and --help should not.
    from paraview import servermanager
    from paraview.simple import (Calculator, ColorBy, CreateRenderView, Clip, PVTrivialProducer, ForceTime, GetColorTransferFunction,
                                 Delete, GetScalarBar, Hide, Render, SaveScreenshot, Show, Text,
                                 XDMFReader)
    from vtkmodules.vtkIOImage import vtkPNGReader, vtkPNGWriter
    from vtkmodules.util.numpy_support import vtk_to_numpy, numpy_to_vtk
    from vtkmodules.vtkCommonDataModel import vtkImageData

    fluid = XDMFReader(FileNames=[os.path.abspath(series)])
    arrays = list(fluid.PointData.keys())
    fields = [f.strip() for f in args.fields.split(",") if f.strip()]
    for f in fields:
        if f not in FIELDS:
            die(f"unknown field '{f}'; expected one of {', '.join(FIELDS)}")
    missing = [f for f in fields if f not in arrays]
    for f in missing:
        print(f"render_views.py: the run wrote no '{f}' (output.fields); skipped", file=sys.stderr)
    fields = [f for f in fields if f in arrays]
    if not fields:
        die("none of the requested fields is in the output")
    ranges = {}
    for spec in args.range:
        try:
            name, lohi = spec.split("=")
            lo, hi = (float(x) for x in lohi.split(":"))
        except ValueError:
            die(f"--range {spec}: expected FIELD=LO:HI, e.g. velocity=0:6")
        ranges[name] = (lo, hi)

    # Bounds of the scene: the walls and the fluid at every panel's time.
    walls = XDMFReader(FileNames=[os.path.abspath(walls_xmf)]) if os.path.isfile(walls_xmf) else None
    box = [math.inf, -math.inf] * 3
    sources = [(walls, None)] if walls else []
    sources += [(fluid, t) for t, _ in panels]
    fluid_box = [math.inf, -math.inf] * 3
    for src, t in sources:
        src.UpdatePipeline(t if t is not None else 0.0)
        b = src.GetDataInformation().GetBounds()
        for a in range(3):
            box[2 * a] = min(box[2 * a], b[2 * a])
            box[2 * a + 1] = max(box[2 * a + 1], b[2 * a + 1])
            if src is fluid:
                fluid_box[2 * a] = min(fluid_box[2 * a], b[2 * a])
                fluid_box[2 * a + 1] = max(fluid_box[2 * a + 1], b[2 * a + 1])
    dim = int(attrs.get("dimension", 3 if box[5] - box[4] > 0 else 2))
    if dim == 1:
        die("a 1D run: nothing to see in a picture of a line of particles; plot its fields "
            "against x instead (the snapshots' fluid/position and fluid/<field> datasets)")
    dx = float(attrs.get("dx", 0.0))
    if dx <= 0:  # without h5py: the fluid's spacing from its first bounding box and count
        fluid.UpdatePipeline(panels[0][0])
        n = max(1, fluid.GetDataInformation().GetNumberOfPoints())
        ext = [max(fluid_box[2 * a + 1] - fluid_box[2 * a], 1e-12) for a in range(dim)]
        dx = (np.prod(ext) / n) ** (1.0 / dim)
    radius = args.radius if args.radius > 0 else 0.6 * dx
    width = args.panel_width or (360 if dim < 3 else 420)

    import paraview.simple as pvs
    pvs._DisableFirstRenderCameraReset()  # the camera is set explicitly for every panel
    view = CreateRenderView()
    view.OrientationAxesVisibility = 0
    try:
        view.UseColorPaletteForBackground = 0
    except AttributeError:
        pass
    view.Background = [1.0, 1.0, 1.0]

    def particles(display, r, shaded=True):
        display.SetRepresentationType("Point Gaussian")
        display.GaussianRadius = r
        display.ShaderPreset = "Plain circle" if dim < 3 or not shaded else "Sphere"

    cx, cy, cz = [(box[2 * a] + box[2 * a + 1]) / 2 for a in range(3)]
    sx, sy, sz = [box[2 * a + 1] - box[2 * a] for a in range(3)]
    if dim < 3:
        pad = 0.03 * max(sx, sy)
        top = 0.12 * sy  # room above the scene for the time label and the colour bar
        height = int(round(width * (sy + 2 * pad + top) / (sx + 2 * pad)))
    else:
        height = int(round(width * 0.75))
    ss = 2  # supersampling: each panel is rendered at twice the size and averaged down

    def set_camera():
        if dim < 3:
            view.CameraParallelProjection = 1
            y = cy + 0.5 * top
            view.CameraPosition = [cx, y, 10.0 * max(sx, sy)]
            view.CameraFocalPoint = [cx, y, 0.0]
            view.CameraViewUp = [0.0, 1.0, 0.0]
            view.CameraParallelScale = 0.5 * max(sy + 2 * pad + top,
                                                 (sx + 2 * pad) * height / width)
        else:
            # From the front (z+), centred in x (both side walls show their inner faces),
            # looking down at 30 degrees; fitted to the scene's bounds, then closer by 1.2.
            view.CameraParallelProjection = 0
            view.CameraViewAngle = 30.0
            view.CameraFocalPoint = [cx, cy, cz]
            view.CameraPosition = [cx, cy + math.sin(math.pi / 6), cz + math.cos(math.pi / 6)]
            view.CameraViewUp = [0.0, 1.0, 0.0]
            view.ResetCamera(box[0], box[1], box[2], box[3], box[4], box[5])
            view.GetActiveCamera().Dolly(1.2)

    view.ViewSize = [ss * width, ss * height]

    if walls:
        shown = walls
        if dim == 3:
            # Shade each wall by the side it lines, so that the planes read as a tank (flat
            # discs: sphere shading looks the same from every side).
            grid = servermanager.Fetch(walls)
            grid = grid.GetBlock(0) if grid.IsA("vtkMultiBlockDataSet") else grid
            shade = numpy_to_vtk(wall_shades(vtk_to_numpy(grid.GetPoints().GetData()), dx),
                                 deep=True)
            shade.SetName("wall_shade")
            grid.GetPointData().AddArray(shade)
            shown = PVTrivialProducer()
            shown.GetClientSideObject().SetOutput(grid)
            # The front wall (z+) would hide the fluid.
            shown = Clip(Input=shown)
            shown.ClipType = "Plane"
            shown.ClipType.Origin = [0.0, 0.0, fluid_box[5] + 0.5 * dx]
            shown.ClipType.Normal = [0.0, 0.0, 1.0]
            shown.Invert = 1
            try:
                shown.Crinkleclip = 1
            except AttributeError:
                pass
        wd = Show(shown, view)
        particles(wd, radius, shaded=False)
        if dim == 3:
            ColorBy(wd, ("POINTS", "wall_shade"))
            wd.MapScalars = 0
        else:
            ColorBy(wd, None)
            wd.AmbientColor = wd.DiffuseColor = [0.6, 0.6, 0.6]

    out_dir = args.out or os.path.join(run, "views")
    os.makedirs(out_dir, exist_ok=True)
    label = Text()
    ld = Show(label, view)
    ld.WindowLocation = "Upper Left Corner"
    ld.FontSize = 2 * 17
    ld.Color = [0.0, 0.0, 0.0]

    case = attrs.get("case", os.path.basename(run))
    method = attrs.get("method", "")
    tmp = tempfile.mkdtemp(prefix="render_views_")
    for field in fields:
        title, component, preset, scale = FIELDS[field]
        if field in ranges:
            lo, hi = ranges[field]
        else:
            vals = [field_values(h5, field) for _, h5 in panels]
            if all(v is not None and v.size for v in vals):
                allv = np.concatenate(vals)
                lo, hi = (float(x) for x in np.percentile(allv, [0.5, 99.5]))
                if field == "velocity":
                    lo = 0.0
            else:  # without h5py: the full range over the panels
                lo, hi = math.inf, -math.inf
                for t, _ in panels:
                    fluid.UpdatePipeline(t)
                    r = fluid.PointData[field].GetRange(-1 if component else 0)
                    lo, hi = min(lo, r[0]), max(hi, r[1])
        if field == "pressure" and max(abs(lo), abs(hi)) >= 1e4:
            title, scale = "pressure [kPa]", 1e-3
        lo, hi = lo * scale, hi * scale
        if hi <= lo:
            hi = lo + 1.0
        shown_name = field if scale == 1.0 else f"{field}_scaled"
        lut = GetColorTransferFunction(shown_name)
        lut.ApplyPreset(preset, True)
        if component:
            lut.VectorMode = "Magnitude"
        lut.RescaleTransferFunction(lo, hi)
        lut.AutomaticRescaleRangeMode = "Never"

        files = []
        for k, (t, _) in enumerate(panels):
            at = ForceTime(Input=fluid)
            at.IgnorePipelineTime = 1
            at.ForcedTime = t
            src = at
            if scale != 1.0:
                src = Calculator(Input=at)
                src.ResultArrayName = shown_name
                src.Function = f"{field}*{scale!r}"
            fd = Show(src, view)
            particles(fd, radius)
            ColorBy(fd, ("POINTS", shown_name, component) if component else ("POINTS", shown_name))
            fd.LookupTable = lut
            lut.RescaleTransferFunction(lo, hi)  # ColorBy may have rescaled it to the data
            fd.SetScalarBarVisibility(view, k == 0)
            if k == 0:
                bar = GetScalarBar(lut, view)
                bar.Title = title
                bar.ComponentTitle = ""
                bar.Orientation = "Horizontal"
                bar.WindowLocation = "Any Location"
                bar.Position = [0.38, 0.62] if dim < 3 else [0.52, 0.04]
                bar.ScalarBarLength = 0.5 if dim < 3 else 0.45
                bar.TitleColor = bar.LabelColor = [0.0, 0.0, 0.0]
                bar.TitleFontSize = bar.LabelFontSize = 2 * 15
                bar.AddRangeLabels = 1
                bar.RangeLabelFormat = "%-#.3g"
                bar.UseCustomLabels = 1
                bar.CustomLabels = nice_ticks(lo, hi)
                bar.LabelFormat = "%-.6g"
            label.Text = (f"t = {t:.2f} s" + (f"   {case}, {method}" if k == 0 and method else ""))
            set_camera()
            Render(view)
            png = os.path.join(tmp, f"{field}_{k}.png")
            SaveScreenshot(png, view, ImageResolution=[ss * width, ss * height])
            files.append(png)
            fd.SetScalarBarVisibility(view, False)
            Hide(src, view)
            if src is not at:
                Delete(src)
            Delete(at)
        # The panels side by side, a thin grey line between them.
        images = []
        for png in files:
            rd = vtkPNGReader()
            rd.SetFileName(png)
            rd.Update()
            img = rd.GetOutput()
            w, h, _ = img.GetDimensions()
            nc = img.GetPointData().GetScalars().GetNumberOfComponents()
            a = vtk_to_numpy(img.GetPointData().GetScalars()).reshape(h, w, nc)[:, :, :3]
            a = a[: h // ss * ss, : w // ss * ss].astype(np.float64)
            a = a.reshape(h // ss, ss, w // ss, ss, 3).mean(axis=(1, 3))
            images.append(np.round(a).astype(np.uint8))
        sep = np.full((images[0].shape[0], 2, 3), 160, dtype=np.uint8)
        row = images[0]
        for a in images[1:]:
            row = np.concatenate([row, sep, a], axis=1)
        h, w, _ = row.shape
        out = vtkImageData()
        out.SetDimensions(w, h, 1)
        arr = numpy_to_vtk(np.ascontiguousarray(row).reshape(-1, 3), deep=True)
        arr.SetNumberOfComponents(3)
        out.GetPointData().SetScalars(arr)
        path = os.path.join(out_dir, f"{field}.png")
        wr = vtkPNGWriter()
        wr.SetFileName(path)
        wr.SetInputData(out)
        wr.SetCompressionLevel(9)
        wr.Write()
        for png in files:
            os.remove(png)
        times = ", ".join(f"{t:.2f}" for t, _ in panels)
        unit = title.split("[")[-1].rstrip("]")
        print(f"render_views.py: {path} ({field}, t = {times} s, colour range {lo:.4g} .. {hi:.4g} {unit})")
    os.rmdir(tmp)


if __name__ == "__main__":
    main()
