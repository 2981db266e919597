#!/usr/bin/env python3
"""KGD fracture (plane strain, impermeable rock): mesh, solve, `hfdem-post fractures`, and the check of
half-length and inlet aperture against the M-vertex (viscosity) or K-vertex (toughness) solution."""
import argparse
import csv
import math
import os
import re
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
TOL_LENGTH, TOL_APERTURE = 0.10, 0.15


def scene_value(text, table, key):
    """A number from a TOML table of the scene (first `key = v` after `[table]` or `[[table]]`)."""
    m = re.search(r"^\[\[?%s\]\]?\s*$(.*?)^%s\s*=\s*([-+0-9.eE]+)" % (re.escape(table), key), text, re.M | re.S)
    if not m:
        sys.exit("kgd: %s has no %s.%s" % ("scene", table, key))
    return float(m.group(2))


class Reference:
    """Adachi-Detournay M-vertex, the K-vertex, and the paper's eq 28-29; Q covers both wings."""

    def __init__(self, scene):
        e, nu = scene_value(scene, "rock", "young_modulus"), scene_value(scene, "rock", "poisson_ratio")
        self.ep = e / (1 - nu * nu)                                   # E'
        self.q = scene_value(scene, "injection", "rate")
        self.mu = scene_value(scene, "fluid", "viscosity")
        self.mup = 12 * self.mu                                       # mu'
        # The path's toughness; with growth anywhere (no path), the rock's.
        g1 = scene_value(scene, "fracture_path" if "[[fracture_path]]" in scene else "rock", "fracture_energy_I")
        self.kic = math.sqrt(g1 * self.ep)                            # K_Ic = sqrt(G_I E')
        self.kp = 4 * math.sqrt(2 / math.pi) * self.kic               # K'
        self.k = self.kp * (self.ep ** 3 * self.mup * self.q) ** -0.25  # dimensionless toughness

    def length_m(self, t):
        return 0.6152 * (self.ep * self.q ** 3 / self.mup) ** (1 / 6) * t ** (2 / 3)

    def aperture_m(self, t):
        return 1.1265 * (self.mup * self.q ** 3 / self.ep) ** (1 / 6) * t ** (1 / 3)

    def length_k(self, t):
        return 0.9324 * (self.ep * self.q * t / self.kp) ** (2 / 3)

    def aperture_k(self, t):
        return 0.6828 * (self.kp ** 2 * self.q * t / self.ep ** 2) ** (1 / 3)

    def length_eq28(self, t):
        return 0.48 * (4 * self.ep * self.q ** 3 / self.mu) ** (1 / 6) * t ** (2 / 3)

    def aperture_eq29(self, t):
        return 1.32 * (16 * self.mu * self.q ** 3 / self.ep) ** (1 / 6) * t ** (1 / 3)


def run(cmd, log, name):
    t0 = time.time()
    r = subprocess.run(cmd, capture_output=True, text=True)
    log.write("$ " + " ".join(cmd) + "\n" + r.stdout + r.stderr)
    log.flush()
    if r.returncode != 0:
        sys.exit("%s: %s failed (exit %d): %s" % (name, os.path.basename(cmd[0]), r.returncode,
                                                   " ".join(r.stderr.strip().splitlines()[-1:])))
    return time.time() - t0, r.stdout


def solve_and_check(a, name, out, scene_path, ref, size, log):
    """Mesh (at `size` along the path, or the scene's), solve, post; returns the rows and the run's numbers."""
    post = os.path.join(a.bin, "hfdem-post")
    wall, steps, triangles = float("nan"), float("nan"), float("nan")
    if a.results:
        results = a.results
    else:
        stem = os.path.splitext(os.path.basename(scene_path))[0] + ("-h%g" % size if size else "")
        model, results = os.path.join(out, stem + "-model.h5"), os.path.join(out, stem + "-results.h5")
        cmd = [os.path.join(a.bin, "hfdem-mesh"), scene_path, "-o", model, "--quiet"]
        if size:
            cmd += ["--fracture-size", str(size)]
        cmd += [x for kv in a.set for x in ("--set", kv)]
        t_mesh, _ = run(cmd, log, name)
        cmd = [os.path.join(a.bin, "hfdem-solve"), model, "-o", results, "--no-progress", "--backend", a.backend]
        if a.threads:
            cmd += ["--threads", a.threads]
        t0 = time.time()
        r = subprocess.run(cmd, capture_output=True, text=True)
        wall = time.time() - t0
        log.write("$ " + " ".join(cmd) + "\n" + r.stdout + r.stderr)
        if r.returncode != 0:
            sys.exit("%s: hfdem-solve failed (exit %d): %s" % (name, r.returncode,
                                                              " ".join(r.stderr.strip().splitlines()[-1:])))
        m = re.search(r"\): (\d+) steps to", r.stderr)
        steps = int(m.group(1)) if m else float("nan")
    t_post, info = run([post, "info", results], log, name)
    m = re.search(r"triangles (\d+)", info)
    triangles = int(m.group(1)) if m else float("nan")
    dt, txt = run([post, "fractures", results], log, name)
    if not a.results:
        a.pipeline_s = t_mesh + wall + t_post + dt
    rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(txt.strip().splitlines())]
    length = ref.length_m if a.regime == "M" else ref.length_k
    aperture = ref.aperture_m if a.regime == "M" else ref.aperture_k
    # M: the width at the injection (the middle of a symmetric fracture). K: the widest, which is the
    # middle also when the nearly uniform pressure lets the fracture grow off-centre (README.md).
    col = "injection_aperture" if a.regime == "M" else "max_aperture"
    table = []
    for r in rows:
        t = r["time"]
        if t <= 0:
            continue
        table.append((t, r["hf_half_length"], length(t), r["hf_half_length"] / length(t) - 1, r[col], aperture(t),
                      r[col] / aperture(t) - 1, r["injection_pressure"], t >= a.after - 1e-9))
    if not any(row[8] for row in table):
        sys.exit("%s: no output at or after t = %g s to check" % (name, a.after))
    return table, wall, steps, triangles, col, results


def off_axis(results):
    """Growth without a path: the largest |y| of a broken rock joint's midpoint (the crack's distance from
    the axis y = 0 the M-vertex assumes) and the number of broken rock joints, at the last output."""
    import h5py
    import numpy as np
    with h5py.File(results, "r") as f:
        m = f["model"]
        y = m["vertices/y"][:]
        tv = m["triangles/vertex"][:].reshape(-1, 3)
        jt, je = m["joints/triangle"][:].reshape(-1, 2), m["joints/edge"][:].reshape(-1, 2)
        ya, yb = y[tv[jt[:, 0], je[:, 0]]], y[tv[jt[:, 0], (je[:, 0] + 1) % 3]]
        last = f["series"][sorted(f["series"].keys())[-1]]
        broken = (last["damage"][:] >= 1) & (m["joints/kind"][:] != 1)  # not on a [[fracture]]
        return (float(np.abs(0.5 * (ya + yb))[broken].max()) if broken.any() else 0.0), int(broken.sum())


def refine_size(scene):
    """The smallest [[mesh.refine]] size of the scene (the elements along the expected crack), or None."""
    sizes = re.findall(r"^\[\[mesh\.refine\]\]\s*\nbox\s*=.*\nsize\s*=\s*([-+0-9.eE]+)", scene, re.M)
    return min(float(v) for v in sizes) if sizes else None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", default=HERE, help="case folder (scene files, out/)")
    ap.add_argument("--scene", default="scene.toml")
    ap.add_argument("--regime", choices=["M", "K"], default="M", help="M-vertex (viscosity) or K-vertex (toughness)")
    ap.add_argument("--after", type=float, required=True, help="start-up transient: checked from this time on [s]")
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "bin"))
    ap.add_argument("--backend", default="cpu")
    ap.add_argument("--threads", default="")
    ap.add_argument("--sizes", default="", help="comma-separated element sizes along the path (default: the scene's)")
    ap.add_argument("--figures", action="store_true")
    ap.add_argument("--results", default="", help="check these results instead of running (e.g. from a GPU)")
    ap.add_argument("--set", action="append", default=[], help="KEY=VALUE for hfdem-mesh --set (repeatable)")
    ap.add_argument("--out", default="", help="output folder (default: the case's out/)")
    ap.add_argument("--metrics", default="", help="write the last size's errors and wall time as JSON here")
    a = ap.parse_args()
    a.pipeline_s = float("nan")
    name = os.path.basename(os.path.abspath(a.case))
    out = os.path.abspath(a.out) if a.out else os.path.join(a.case, "out")
    os.makedirs(out, exist_ok=True)
    scene_path = os.path.join(a.case, a.scene)
    scene_text = open(scene_path).read()
    ref = Reference(scene_text)
    # Without a declared path the crack must also stay on the axis: within 2h of y = 0 (h: the refine box's size)
    pathless = "[[fracture_path]]" not in scene_text
    h_axis = refine_size(scene_text) if pathless else None
    if pathless and h_axis is None:
        sys.exit("%s: %s has no [[fracture_path]] and no [[mesh.refine]] box: no element size for the axis check"
                 % (name, a.scene))
    log = open(os.path.join(out, "log.txt"), "w")
    sizes = [float(x) for x in a.sizes.split(",")] if a.sizes else [0.0]
    vertex = "M-vertex" if a.regime == "M" else "K-vertex"
    print("%s: %s, dimensionless toughness K = %.3g" % (name, vertex, ref.k))
    failed, summary = [], []
    for size in sizes:
        table, wall, steps, triangles, col, results = solve_and_check(a, name, out, scene_path, ref, size, log)
        label = "path elements %g m" % size if size else "the scene's mesh"
        if a.results:
            print("%s: %s, %s triangles, results from %s" % (name, label, triangles, a.results))
        else:
            print("%s: %s, %s triangles, %s steps, solve %.1f s (%s)" % (name, label, triangles, steps, wall, a.backend))
        for t, l, lr, el, w, wr, ew, p, c in table:
            print("  t = %6.3f s: half-length %.4g m vs %.4g (%+.1f%%), %s %.4g m vs %.4g (%+.1f%%)%s"
                  % (t, l, lr, 100 * el, col, w, wr, 100 * ew, "" if c else "  [start-up]"))
        worst_l = max(abs(r[3]) for r in table if r[8])
        worst_w = max(abs(r[6]) for r in table if r[8])
        summary.append((size, triangles, steps, wall, worst_l, worst_w))
        if pathless:
            dev, nbroken = off_axis(results)
            print("%s: %s: %d rock joints broken, the farthest %.4g m from the axis (2h = %.4g m)"
                  % (name, label, nbroken, dev, 2 * h_axis))
            if not dev <= 2 * h_axis:
                failed.append("%s: the crack strays %.4g m from the axis, more than 2h = %.4g m" % (label, dev, 2 * h_axis))
        if not (worst_l <= TOL_LENGTH and worst_w <= TOL_APERTURE):
            failed.append("%s: half-length within %.1f%%, %s within %.1f%%" % (label, 100 * worst_l, col, 100 * worst_w))
        else:
            print("%s: %s: from t = %g s the half-length is within %.1f%% and the %s within %.1f%% of the %s"
                  % (name, label, a.after, 100 * worst_l, col, 100 * worst_w, vertex))
        suffix = ("-h%g" % size) if len(sizes) > 1 else ""
        with open(os.path.join(out, "check%s.csv" % suffix), "w") as f:
            f.write("time,half_length,half_length_ref,length_error,aperture,aperture_ref,aperture_error,"
                    "inlet_pressure,checked\n")
            for row in table:
                f.write("%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%d\n" % row)
        if a.figures and size == sizes[-1]:
            figures(out, name, table, ref, a.regime)
    if a.metrics:
        import json
        size, triangles, steps, wall, worst_l, worst_w = summary[-1]
        m = {"error": max(worst_l, worst_w), "error_kind": "max of the half-length and %s errors against the %s "
             "from t = %g s" % (col, vertex, a.after), "errors": {"half_length": worst_l, "aperture": worst_w},
             "wall_s": a.pipeline_s, "solve_s": wall, "triangles": triangles, "steps": steps, "passed": not failed}
        with open(a.metrics + ".tmp", "w") as f:
            json.dump(m, f)
        os.replace(a.metrics + ".tmp", a.metrics)
    with open(os.path.join(out, "convergence.csv"), "w") as f:
        f.write("path_element_size,triangles,steps,solve_seconds,max_length_error,max_aperture_error\n")
        for row in summary:
            f.write("%g,%s,%s,%.3f,%.6g,%.6g\n" % row)
    if failed:
        sys.exit("%s: FAILED against the %s from t = %g s (tolerances %.0f%% on the half-length, %.0f%% on the "
                 "aperture): %s" % (name, vertex, a.after, 100 * TOL_LENGTH, 100 * TOL_APERTURE, "; ".join(failed)))
    print("%s: passed (tolerances %.0f%% on the half-length, %.0f%% on the aperture)"
          % (name, 100 * TOL_LENGTH, 100 * TOL_APERTURE))


def figures(out, name, table, ref, regime):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t_end = table[-1][0]
    tt = [t_end * (k + 1) / 200 for k in range(200)]
    fig, ax = plt.subplots(1, 2, figsize=(10, 4.2))
    ts = [r[0] for r in table]
    vertex = "M-vertex" if regime == "M" else "K-vertex"
    ax[0].plot(ts, [r[1] for r in table], "o", ms=4, label="hfdem")
    ax[0].plot(tt, [ref.length_m(t) if regime == "M" else ref.length_k(t) for t in tt], "-", label=vertex)
    ax[1].plot(ts, [1e3 * r[4] for r in table], "o", ms=4, label="hfdem")
    ax[1].plot(tt, [1e3 * (ref.aperture_m(t) if regime == "M" else ref.aperture_k(t)) for t in tt], "-", label=vertex)
    if regime == "M":
        ax[0].plot(tt, [ref.length_eq28(t) for t in tt], "--", lw=1, label="paper eq 28")
        ax[1].plot(tt, [1e3 * ref.aperture_eq29(t) for t in tt], "--", lw=1, label="paper eq 29")
    for r in table:
        if r[8]:
            for x in ax:
                x.axvline(r[0], color="0.8", lw=0.8, zorder=0)
            break
    ax[0].set_xlabel("time [s]")
    ax[0].set_ylabel("half-length [m]")
    ax[0].set_title("%s: half-length" % name)
    ax[1].set_xlabel("time [s]")
    ax[1].set_ylabel("%s aperture [mm]" % ("inlet" if regime == "M" else "largest"))
    ax[1].set_title("%s: %s" % (name, "aperture at the injection" if regime == "M" else "width at the middle"))
    for x in ax:
        x.legend(fontsize=8)
    fig.tight_layout()
    png = os.path.join(out, name + ".png")
    fig.savefig(png, dpi=120)
    img = os.path.join(ROOT, "docs", "img", name + ".png")
    fig.savefig(img + ".tmp.png", dpi=120)
    os.replace(img + ".tmp.png", img)
    print("%s: figure %s (copied to docs/img/%s.png)" % (name, png, name))


if __name__ == "__main__":
    main()
