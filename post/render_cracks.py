"""Renders the cracks of a growth run to PNG (pvbatch; under `xvfb-run -a` without a display): three panels
side by side, (1) the broken rock joints coloured by break time over the grey rock, (2) the fractures'
aperture (log scale), (3) the fracture pressure, natural fractures drawn in dark grey on each.

usage: xvfb-run -a pvbatch post/render_cracks.py DIR/results.pvd OUT.png [--time T|last] [--box X0,Y0,X1,Y1]
                                               [--size W,H] [--frames DIR] [--pmax PA]
DIR/results.pvd is `hfdem-post vtk RESULTS.h5 -o DIR` of a run with mechanics and fracture flow
(docs/formats.md, "VTK series"). --time picks the output nearest T; --frames writes DIR/frame-NNNN.png, one
per output (OUT.png is then the last), for an animation; --box zooms on a part of the domain.
"""
import argparse
import os
import sys

import numpy

from paraview.simple import (AssignViewToLayout, ColorBy, CreateLayout, CreateView, GetColorTransferFunction,
                             GetScalarBar, PVDReader, Render, SaveScreenshot, Show, UpdatePipeline)

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pv_common import plain_view, threshold  # noqa: E402


def solid(d, colour, width=None):
    d.ColorArrayName = ["POINTS", ""]
    d.AmbientColor = d.DiffuseColor = colour
    if width:
        d.LineWidth = width


def make_view(size):
    v = plain_view(CreateView("RenderView"), size)
    v.InteractionMode = "2D"
    return v


def coloured(src, view, assoc, field, title, log=False, preset="Turbo"):
    d = Show(src, view)
    ColorBy(d, (assoc, field))
    d.LineWidth = 3
    lut = GetColorTransferFunction(field)
    lut.ApplyPreset(preset, True)
    d.RescaleTransferFunctionToDataRange(False, True)
    if log:  # on a positive range: rescaled per frame to [1e-3, 1] of the largest
        lut.RescaleTransferFunction(1e-9, 1e-3)
        lut.UseLogScale = 1
    d.SetScalarBarVisibility(view, True)
    bar = GetScalarBar(lut, view)
    bar.Title, bar.ComponentTitle = title, ""
    bar.Orientation, bar.WindowLocation = "Horizontal", "Lower Center"
    bar.TitleColor = bar.LabelColor = [0, 0, 0]
    return d


def pressures(src):
    """The fracture pressure of the points of `src` (the wet segments), NaN dropped."""
    from paraview import servermanager
    from vtk.util.numpy_support import vtk_to_numpy
    data = servermanager.Fetch(src)
    arr = data.GetPointData().GetArray("fracture_pressure") if data is not None else None
    if arr is None:
        return numpy.zeros(0)
    p = vtk_to_numpy(arr)
    return p[numpy.isfinite(p)]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("pvd")
    ap.add_argument("png")
    ap.add_argument("--time", default="last")
    ap.add_argument("--box", default="")
    ap.add_argument("--size", default="1800,560")
    ap.add_argument("--frames", default="")
    ap.add_argument("--pmax", type=float, default=0.0, help="top of the pressure scale [Pa] (default: 98th percentile)")
    a = ap.parse_args()
    if not os.path.isfile(a.pvd):
        sys.exit(f"render_cracks: {a.pvd}: no such file (run hfdem-post vtk first)")
    w, h = (int(v) for v in a.size.split(","))
    reader = PVDReader(FileName=os.path.abspath(a.pvd))
    times = list(reader.TimestepValues) if reader.TimestepValues else [0.0]
    names = reader.CellData.keys()
    for need in ("cell_kind", "aperture", "break_time"):
        if need not in names:
            sys.exit(f"render_cracks: {a.pvd}: no cell field {need} (a run with mechanics and fracture flow?)")

    rock = threshold(reader, "cell_kind", 0, 0)
    # the pre-existing fractures (and a notch): segments broken at t = 0; growth segments break later or not
    natural = threshold(threshold(reader, "cell_kind", 1, 2), "break_time", 0, 0)
    cracks = threshold(reader, "cell_kind", 3, 3)            # broken joints
    wet = threshold(threshold(reader, "cell_kind", 1, 2), "aperture", 1e-30, 1e30)  # open segments

    layout = CreateLayout("cracks")
    views = []
    for k in range(3):
        v = make_view([w // 3, h])
        views.append(v)
    layout.SplitHorizontal(0, 1.0 / 3)
    layout.SplitHorizontal(2, 0.5)
    for k, v in enumerate(views):
        AssignViewToLayout(view=v, layout=layout, hint=[1, 5, 6][k])

    for v in views:
        solid(Show(rock, v), [0.93, 0.93, 0.93])
        solid(Show(natural, v), [0.35, 0.35, 0.35], 1.5)
    shown = [coloured(cracks, views[0], "CELLS", "break_time", "break time [s]", preset="Viridis (matplotlib)"),
             coloured(wet, views[1], "CELLS", "aperture", "aperture [m]", log=True),
             coloured(wet, views[2], "POINTS", "fracture_pressure", "fracture pressure [Pa]")]

    for v in views:  # a view resets its camera on its first render: render once before placing it
        Render(v)

    def frame(t, path):
        for src in (cracks, wet):
            UpdatePipeline(time=t, proxy=src)
        for d in shown:
            d.RescaleTransferFunctionToDataRange(False, True)
        # pressure: 0 to the largest, or --pmax, or the 98th percentile of the wet nodes where the largest is
        # more than twice that (spikes at closed walls, docs/robustness.md); the bar says when it clips
        p = pressures(wet)
        top = float(p.max()) if p.size else 1.0
        if a.pmax > 0:
            top = a.pmax
        elif p.size and top > 2 * numpy.percentile(p, 98):
            top = float(numpy.percentile(p, 98))
        plut = GetColorTransferFunction("fracture_pressure")
        plut.RescaleTransferFunction(0.0, max(top, 1.0))
        clipped = p.size > 0 and p.max() > top
        GetScalarBar(plut, views[2]).Title = "fracture pressure [Pa]" + (f" (max {p.max():.3g}: clipped)" if clipped else "")
        lut = GetColorTransferFunction("aperture")  # log scale: the largest aperture and 1e-3 of it
        hi = lut.RGBPoints[-4]
        lut.RescaleTransferFunction(max(hi * 1e-3, 1e-12), max(hi, 1e-12))
        bar = GetScalarBar(lut, views[1])  # labels at the decades
        lo_e, hi_e = numpy.log10(max(hi * 1e-3, 1e-12)), numpy.log10(max(hi, 1e-12))
        bar.UseCustomLabels, bar.CustomLabels = 1, [10.0 ** e for e in range(int(numpy.ceil(lo_e)), int(numpy.floor(hi_e)) + 1)]
        for v in views:
            v.ViewTime = t
            v.ResetCamera()
            cam = v.GetActiveCamera()
            cam.SetParallelProjection(True)
            if a.box:
                x0, y0, x1, y1 = (float(s) for s in a.box.split(","))
                cam.SetFocalPoint(0.5 * (x0 + x1), 0.5 * (y0 + y1), 0)
                cam.SetPosition(0.5 * (x0 + x1), 0.5 * (y0 + y1), 10)
                v.CameraParallelScale = 0.55 * max(y1 - y0, (x1 - x0) * h / (w / 3))
            Render(v)
        SaveScreenshot(path, layout, SaveAllViews=1, ImageResolution=[w, h])

    if a.frames:
        os.makedirs(a.frames, exist_ok=True)
        for i, t in enumerate(times):
            frame(t, os.path.join(a.frames, f"frame-{i:04d}.png"))
        print(f"render_cracks: wrote {len(times)} frames to {a.frames}")
        t = times[-1]
    else:
        t = times[-1] if a.time == "last" else min(times, key=lambda v: abs(v - float(a.time)))
    frame(t, a.png + ".tmp.png")
    os.replace(a.png + ".tmp.png", a.png)
    print(f"render_cracks: wrote {a.png} (t = {t:g} s)")
    sys.stdout.flush()
    os._exit(0)  # skip the interpreter's teardown: under Xvfb it can abort in GLX after the picture is saved


if __name__ == "__main__":
    main()
