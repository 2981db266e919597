"""Pieces shared by the pvbatch scripts of post/ (render_pressure.py, render_cracks.py)."""
from paraview.simple import Threshold


def threshold(src, array, lo, hi):
    """The cells of `src` whose cell field `array` lies in [lo, hi] (either ParaView's threshold API)."""
    th = Threshold(Input=src)
    th.Scalars = ["CELLS", array]
    try:
        th.LowerThreshold, th.UpperThreshold = lo, hi
    except AttributeError:
        th.ThresholdRange = [lo, hi]
    return th


def plain_view(view, size):
    """A white view of `size` pixels without the orientation axes."""
    view.ViewSize = size
    view.OrientationAxesVisibility = 0
    view.Background = [1, 1, 1]
    try:
        view.UseColorPaletteForBackground = 0
    except AttributeError:
        pass
    return view
