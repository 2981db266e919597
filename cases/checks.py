"""Feature checks shared by the cases' reference.py files.

Every function takes a profile (s, x, y, v as lists) and returns (passed, message) pairs; the case's
reference.py decides what to assert and with which tolerance.
"""
import csv
import math
import os


def nearest(s, x, y, px, py):
    return min(range(len(s)), key=lambda i: math.hypot(x[i] - px, y[i] - py))


def jump(prof, px, py, drop, minimum, label):
    """A jump of at least `minimum` (fraction of the drop) across (px, py), steeper than the smooth change."""
    s, x, y, v = prof
    c = nearest(s, x, y, px, py)
    lo, hi = max(c - 2, 0), min(c + 2, len(s) - 1)
    j = abs(v[lo] - v[hi]) / drop
    smooth = abs(v[max(lo - 4, 0)] - v[lo]) / drop
    ok = j >= minimum and j > 3 * smooth
    return ok, f"{label}: jump {100 * j:.1f}% of the drop at ({px:g}, {py:g}) >= {100 * minimum:.0f}%"


def no_jump(prof, px, py, drop, label):
    s, x, y, v = prof
    c = nearest(s, x, y, px, py)
    lo, hi = max(c - 2, 0), min(c + 2, len(s) - 1)
    j = abs(v[lo] - v[hi]) / drop
    smooth = abs(v[max(lo - 4, 0)] - v[lo]) / drop
    return j <= 3 * max(smooth, 1e-3), f"{label}: continuous at ({px:g}, {py:g}) ({100 * j:.2f}% of the drop)"


def slope(prof, i0, i1):
    s, _, _, v = prof
    return (v[i1] - v[i0]) / (s[i1] - s[i0])


def kink(prof, px, py, width, minimum, label):
    """The slope changes across (px, py) by at least `minimum` of the larger one-sided slope.

    One-sided slopes are chords over [px - 2 width, px - width] and [px + width, px + 2 width] along s."""
    s, x, y, v = prof
    c = nearest(s, x, y, px, py)
    sc = s[c]

    def at(target):
        return min(range(len(s)), key=lambda i: abs(s[i] - target))
    left = slope(prof, at(sc - 2 * width), at(sc - width))
    right = slope(prof, at(sc + width), at(sc + 2 * width))
    change = abs(left - right) / max(abs(left), abs(right), 1e-300)
    return change >= minimum, (f"{label}: kink at ({px:g}, {py:g}): slope {left:.4g} -> {right:.4g} "
                               f"({100 * change:.0f}% change >= {100 * minimum:.0f}%)")


def linear_between(prof, s0, s1, margin, drop, tol, label):
    """Between s0 + margin and s1 - margin the profile stays within tol (fraction of the drop) of its chord."""
    s, _, _, v = prof
    idx = [i for i in range(len(s)) if s0 + margin <= s[i] <= s1 - margin]
    if len(idx) < 3:
        return False, f"{label}: too few samples in [{s0:g}, {s1:g}]"
    a, b = idx[0], idx[-1]
    worst = max(abs(v[i] - (v[a] + (v[b] - v[a]) * (s[i] - s[a]) / (s[b] - s[a]))) for i in idx) / drop
    return worst <= tol, (f"{label}: linear on s in [{s0 + margin:.3g}, {s1 - margin:.3g}] within "
                          f"{100 * worst:.2f}% <= {100 * tol:.1f}% of the drop")


def agree(prof_a, prof_b, drop, tol, exclude, label):
    """Two meshes agree within tol (fraction of the drop), off the points in `exclude` (fracture crossings)."""
    s, x, y, va = prof_a
    vb = prof_b[3]
    ext = math.hypot(x[-1] - x[0], y[-1] - y[0])
    keep = [i for i in range(len(s)) if all(math.hypot(x[i] - px, y[i] - py) > 1e-6 * ext for px, py in exclude)]
    d = max(abs(va[i] - vb[i]) for i in keep) / drop
    return d <= tol, f"{label}: agree within {100 * d:.2f}% <= {100 * tol:.1f}% of the pressure drop"


def antisymmetric(prof, total, exclude, tol, label):
    """p(s) + p(L - s) = total (a mirror symmetry that swaps the boundary pressures)."""
    s, x, y, v = prof
    n = len(v)
    ext = math.hypot(x[-1] - x[0], y[-1] - y[0])
    keep = [i for i in range(n) if all(math.hypot(x[i] - px, y[i] - py) > 1e-6 * ext for px, py in exclude)]
    worst = max(abs(v[i] + v[n - 1 - i] - total) for i in keep)
    return worst <= tol * total, f"{label}: antisymmetry p + p(mirror) = {total:g} within {worst:.3g} <= {tol * total:.3g}"


def plateau(prof, s0, s1, drop, ratio, label):
    """Across [s0, s1] the pressure changes by at most `ratio` times what the mean slope would give."""
    s, _, _, v = prof
    i0 = min(range(len(s)), key=lambda i: abs(s[i] - s0))
    i1 = min(range(len(s)), key=lambda i: abs(s[i] - s1))
    mean = drop / (s[-1] - s[0])
    change = abs(v[i1] - v[i0])
    r = change / (mean * abs(s[i1] - s[i0]))
    return r <= ratio, (f"{label}: plateau on s in [{s0:g}, {s1:g}]: change {change:.3g} is {r:.2f} x the mean-slope "
                        f"change (<= {ratio:g})")


def conductive_network_profile(lines, sizes, smoke, line, y, kinks_at, drop, label_line=False):
    """Features of a profile across conductive fractures in full contact: at each x in `kinks_at` the
    slope changes by at least 20% and the pressure stays continuous; the finest two meshes agree within 1%."""
    fine = lines[line][sizes[-1]]
    for x in kinks_at:
        yield kink(fine, x, y, 0.04, 0.2, f"h = {sizes[-1]:g}")
        yield no_jump(fine, x, y, drop, f"h = {sizes[-1]:g}")
    if not smoke:
        yield agree(lines[line][sizes[-2]], fine, drop, 0.01, [],
                    (f"line {line}: " if label_line else "") + f"h = {sizes[-2]:g} and {sizes[-1]:g}")


REFERENCE_DIR = os.path.join(os.path.dirname(__file__), "reference")


def published(name):
    """A published reference curve of cases/reference/: lists s, x, y, value (its last column)."""
    with open(os.path.join(REFERENCE_DIR, name)) as f:
        rows = list(csv.DictReader(f))
    last = list(rows[0].keys())[-1]
    return ([float(r["s"]) for r in rows], [float(r["x"]) for r in rows], [float(r["y"]) for r in rows],
            [float(r[last]) for r in rows])


def at_points(prof, ref):
    """The profile linearly interpolated in s at the reference's points (same line, same start)."""
    s, _, _, v = prof
    out = []
    for sr in ref[0]:
        i = min(max(next((k for k in range(len(s)) if s[k] >= sr - 1e-12), len(s) - 1), 1), len(s) - 1)
        t = (sr - s[i - 1]) / (s[i] - s[i - 1]) if s[i] != s[i - 1] else 0.0
        out.append(v[i - 1] + t * (v[i] - v[i - 1]))
    return out


def reference_error(prof, ref, keep=None, transform=None):
    """Max |ours - reference| over the reference's points (those `keep(x, y)` accepts), and the count."""
    ours = at_points(prof, ref)
    errs = []
    for i, (x, y, r) in enumerate(zip(ref[1], ref[2], ref[3])):
        if keep is not None and not keep(x, y):
            continue
        o = transform(ours[i], x, y) if transform else ours[i]
        errs.append(abs(o - r))
    return max(errs), len(errs)


def peer_rows(name, case):
    """Rows of a peer's measured accuracy and cost (cases/reference/porepy-*.csv) for one case."""
    with open(os.path.join(REFERENCE_DIR, name)) as f:
        return [r for r in csv.DictReader(f) if r["case"] == case]
