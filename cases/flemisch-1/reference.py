"""Reference of flemisch-1: Flemisch et al. 2018, benchmark 1 (Hydrocoin).

Checked against the benchmark's published reference (cases/reference/hydrocoin-head-y-200.csv, the
equi-dimensional MFD solution): the hydraulic head h = p / (rho g) + y on y = -200 m, 33 points, max
error <= 2 % of the reference's head range (11.81 m) on the finest mesh; the finest two meshes agree
within 1 % of the pressure range on the line.
"""
import checks

RHO_G = 1000.0 * 9.81
LINES = [("y-200", (0.0, -200.0), (1600.0, -200.0))]
PRESSURE_DROP = None
EXCLUDE = []
ACCEPT_STATUS = ("steady",)
PUBLISHED = "hydrocoin-head-y-200.csv"
TOL = 0.02  # of the head range


def head(p, x, y):
    return p / RHO_G + y


def head_range():
    v = checks.published(PUBLISHED)[3]
    return max(v) - min(v)


def published_error(lines, h):
    """Max head error [m] at the published points, and the count."""
    return checks.reference_error(lines["y-200"][h], checks.published(PUBLISHED), transform=head)


PLOT = (head, "hydraulic head [m]")


def reference_curve(ln):
    s, _, _, v = checks.published(PUBLISHED)
    return s, v, "Flemisch et al. 2018 (published reference)"


def check(lines, sizes, smoke):
    rng = head_range()
    for h in sizes:
        err, n = published_error(lines, h)
        if h == sizes[-1]:
            yield err <= TOL * rng, (f"h = {h:g}: max head error {err:.3f} m at the {n} published points "
                                     f"<= {100 * TOL:g} % of the head range {rng:.2f} m ({100 * err / rng:.2f} %)")
        else:
            print(f"  flemisch-1: h = {h:g}: max head error {err:.3f} m ({100 * err / rng:.2f} % of the range)")
    if not smoke:
        yield checks.agree(lines["y-200"][sizes[-2]], lines["y-200"][sizes[-1]], PRESSURE_DROP, 0.01, EXCLUDE,
                           f"h = {sizes[-2]:g} and {sizes[-1]:g}")
