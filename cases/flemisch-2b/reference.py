"""Reference of flemisch-2b: Flemisch et al. 2018, benchmark 2, blocking regular network.

Checked against the benchmark's published reference (cases/reference/, the fine-grid equi-dimensional
MFD solution): the matrix pressure on the diagonal (0, 0.1)-(0.9, 1) at its 41 points less the 10 within
0.02 (in x) of a crossing, which sample the fracture strip's neighbourhood (31 points). Max error
<= 2e-3 on the finest mesh and <= 1e-2 on every mesh. Also the features of the profile on y = 0.7 -- a
jump at each blocking fracture it crosses (x = 0.5, 0.625, 0.75) -- and mesh convergence (finest two
within 1%) on y = 0.7 and x = 0.5 (sampled 1e-6 to the right of that fracture, on one face).
"""
import checks

LINES = [("y0.7", (0.0, 0.7), (1.0, 0.7)), ("x0.5", (0.500001, 0.0), (0.500001, 1.0)),
         ("diagonal", (0.0, 0.1), (0.9, 1.0))]
PRESSURE_DROP = None
EXCLUDE = [(0.5, 0.7), (0.625, 0.7), (0.75, 0.7)]
EXCLUDE_X05 = [(0.500001, 0.5), (0.500001, 0.625), (0.500001, 0.75)]  # where x = 0.5 meets the horizontal fractures
ACCEPT_STATUS = ("steady",)
EXPLICIT = True
PUBLISHED = {"diagonal": "flemisch-2b-matrix-diagonal.csv"}
CROSSINGS_X = (0.4, 0.5, 0.525, 0.625, 0.65, 0.75)  # where the diagonal crosses a fracture
PEER = ("porepy-1.9-flemisch-2.csv", "2b")


def keep(x, y):
    return all(abs(x - c) >= 0.02 for c in CROSSINGS_X)


def published_error(lines, h):
    return checks.reference_error(lines["diagonal"][h], checks.published(PUBLISHED["diagonal"]), keep)


def reference_curve(ln):
    if ln not in PUBLISHED:
        return None
    s, _, _, v = checks.published(PUBLISHED[ln])
    return s, v, "Flemisch et al. 2018 (published reference)"


def check(lines, sizes, smoke):
    for h in sizes:
        err, n = published_error(lines, h)
        tol = 2e-3 if h == sizes[-1] else 1e-2
        yield err <= tol, f"h = {h:g}: max error {err:.2e} at the {n} published points <= {tol:g}"
    for h in sizes:
        for px, py in EXCLUDE:
            yield checks.jump(lines["y0.7"][h], px, py, PRESSURE_DROP, 0.05, f"h = {h:g}")
    if not smoke:
        for ln in ("y0.7", "x0.5"):
            yield checks.agree(lines[ln][sizes[-2]], lines[ln][sizes[-1]], PRESSURE_DROP, 0.01,
                               EXCLUDE if ln == "y0.7" else EXCLUDE_X05, f"line {ln}: h = {sizes[-2]:g} and {sizes[-1]:g}")
