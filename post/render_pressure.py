"""Renders a pressure map with the fractures to PNG (pvbatch; under `xvfb-run -a` without a display).

usage: xvfb-run -a pvbatch post/render_pressure.py DIR/results.pvd OUT.png [--field F] [--time T|last]
                                                [--line X0,Y0,X1,Y1] [--size W,H]
The field is drawn on the split pore nodes, so jumps across fractures stay sharp; fracture segments
(cell_kind 1 impervious, 2 conductive) are drawn as black / white lines, the monitoring line magenta.
"""
import argparse
import os
import sys

from paraview.simple import (ColorBy, GetActiveViewOrCreate, GetColorTransferFunction, GetScalarBar,
                             Line, PVDReader, Render, SaveScreenshot, Show, UpdatePipeline)

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pv_common import plain_view, threshold  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("pvd")
    ap.add_argument("png")
    ap.add_argument("--field", default="pore_pressure")
    ap.add_argument("--time", default="last")
    ap.add_argument("--line", default="")
    ap.add_argument("--size", default="1000,800")
    a = ap.parse_args()

    reader = PVDReader(FileName=a.pvd)
    times = list(reader.TimestepValues) if reader.TimestepValues else [0.0]
    t = times[-1] if a.time == "last" else min(times, key=lambda v: abs(v - float(a.time)))
    UpdatePipeline(time=t, proxy=reader)
    view = GetActiveViewOrCreate("RenderView")
    view.ViewTime = t
    plain_view(view, [int(v) for v in a.size.split(",")])

    def kind_range(lo, hi):
        return threshold(reader, "cell_kind", lo, hi)

    tri = kind_range(0, 0)
    d = Show(tri, view)
    ColorBy(d, ("POINTS", a.field))
    lut = GetColorTransferFunction(a.field)
    lut.ApplyPreset("Turbo", True)
    d.RescaleTransferFunctionToDataRange(False, True)
    d.SetScalarBarVisibility(view, True)
    bar = GetScalarBar(lut, view)
    bar.Title = a.field + " [Pa]"
    bar.ComponentTitle = ""
    bar.TitleColor = bar.LabelColor = [0, 0, 0]
    for lo, colour in ((1, [0, 0, 0]), (2, [1, 1, 1])):
        fr = kind_range(lo, lo)
        fd = Show(fr, view)
        fd.ColorArrayName = ['POINTS', '']
        fd.AmbientColor = fd.DiffuseColor = colour
        fd.LineWidth = 4
        fd.RenderLinesAsTubes = 0
    if a.line:
        x0, y0, x1, y1 = (float(v) for v in a.line.split(","))
        ln = Line(Point1=[x0, y0, 0.001], Point2=[x1, y1, 0.001])
        ld = Show(ln, view)
        ld.ColorArrayName = ['POINTS', '']
        ld.AmbientColor = ld.DiffuseColor = [1.0, 0.0, 1.0]
        ld.LineWidth = 2
    view.InteractionMode = "2D"
    view.ResetCamera()
    cam = view.GetActiveCamera()
    cam.SetParallelProjection(True)
    view.CameraParallelScale *= 1.05
    Render(view)
    SaveScreenshot(a.png, view, ImageResolution=view.ViewSize)
    print(f"render_pressure: wrote {a.png} (t = {t:g} s)")
    sys.stdout.flush()
    # Skip the interpreter's teardown: under Xvfb it can abort in GLX after the picture is saved.
    os._exit(0)


if __name__ == "__main__":
    main()
