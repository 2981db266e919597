"""Reference of flemisch-2a: Flemisch et al. 2018, benchmark 2, conductive regular network.

Checked against the benchmark's published reference (cases/reference/, the fine-grid equi-dimensional
MFD solution): the matrix pressure on y = 0.7 and the pressure along the fracture x = 0.5 (sampled 1e-6
to its right, on one face, where full contact holds the matrix at the fracture's pressure), 41 points
each, max error <= 1e-3 on every mesh. Also the features of the profile on y = 0.7 -- continuous, with
kinks at the conductive fractures x = 0.5 and 0.75 -- and mesh convergence (finest two within 1%).
"""
import checks

LINES = [("y0.7", (0.0, 0.7), (1.0, 0.7)), ("x0.5", (0.500001, 0.0), (0.500001, 1.0))]
PRESSURE_DROP = None  # range of the finest profile on y = 0.7
EXCLUDE = []
ACCEPT_STATUS = ("steady",)
PUBLISHED = {"y0.7": "flemisch-2a-matrix-y0.7.csv", "x0.5": "flemisch-2a-fracture-x0.5.csv"}
PUBLISHED_TOL = 1e-3
PEER = ("porepy-1.9-flemisch-2.csv", "2a")


def published_error(lines, h):
    """Max error against the published points over both lines, and the number of points."""
    e = [checks.reference_error(lines[ln][h], checks.published(f)) for ln, f in PUBLISHED.items()]
    return max(v for v, _ in e), sum(n for _, n in e)


def reference_curve(ln):
    if ln not in PUBLISHED:
        return None
    s, _, _, v = checks.published(PUBLISHED[ln])
    return s, v, "Flemisch et al. 2018 (published reference)"


def check(lines, sizes, smoke):
    for h in sizes:
        err, n = published_error(lines, h)
        yield err <= PUBLISHED_TOL, f"h = {h:g}: max error {err:.2e} at the {n} published points <= {PUBLISHED_TOL:g}"
    yield from checks.conductive_network_profile(lines, sizes, smoke, "y0.7", 0.7, (0.5, 0.75), PRESSURE_DROP, True)
    if not smoke:
        yield checks.agree(lines["x0.5"][sizes[-2]], lines["x0.5"][sizes[-1]], PRESSURE_DROP, 0.01, EXCLUDE,
                           f"line x0.5: h = {sizes[-2]:g} and {sizes[-1]:g}")
