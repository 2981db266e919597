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
        g1 = scene_value(scene, "fracture_path", "fracture_energy_I")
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


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", default=HERE, help="case folder (scene files, out/)")
    ap.add_argument("--scene", default="scene.toml")
    ap.add_argument("--regime", choices=["M", "K"], default="M", help="M-vertex (viscosity) or K-vertex (toughness)")
    ap.add_argument("--after", type=float, required=True, help="start-up transient: checked from this time on [s]")
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "bin"))
    ap.add_argument("--backend", default="cpu")
    ap.add_argument("--threads", default="")
    ap.add_argument("--figures", action="store_true")
    ap.add_argument("--results", default="", help="check these results instead of running (e.g. from a GPU)")
    a = ap.parse_args()
    name = os.path.basename(os.path.abspath(a.case))
    out = os.path.join(a.case, "out")
    os.makedirs(out, exist_ok=True)
    scene_path = os.path.join(a.case, a.scene)
    scene = open(scene_path).read()
    ref = Reference(scene)
    log = open(os.path.join(out, "log.txt"), "w")
    post = os.path.join(a.bin, "hfdem-post")
    wall = float("nan")
    if a.results:
        results = a.results
    else:
        stem = os.path.splitext(a.scene)[0]
        model, results = os.path.join(out, stem + "-model.h5"), os.path.join(out, stem + "-results.h5")
        run([os.path.join(a.bin, "hfdem-mesh"), scene_path, "-o", model, "--quiet"], log, name)
        cmd = [os.path.join(a.bin, "hfdem-solve"), model, "-o", results, "--no-progress", "--backend", a.backend]
        if a.threads:
            cmd += ["--threads", a.threads]
        wall, _ = run(cmd, log, name)
    _, txt = run([post, "fractures", results], log, name)
    rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(txt.strip().splitlines())]
    length = ref.length_m if a.regime == "M" else ref.length_k
    aperture = ref.aperture_m if a.regime == "M" else ref.aperture_k
    checked = [r for r in rows if r["time"] >= a.after - 1e-9]
    if not checked:
        sys.exit("%s: no output at or after t = %g s to check" % (name, a.after))
    table = []
    for r in rows:
        t = r["time"]
        if t <= 0:
            continue
        el = r["hf_half_length"] / length(t) - 1
        ew = r["injection_aperture"] / aperture(t) - 1
        table.append((t, r["hf_half_length"], length(t), el, r["injection_aperture"], aperture(t), ew,
                      r["injection_pressure"], t >= a.after - 1e-9))
    with open(os.path.join(out, "check.csv"), "w") as f:
        f.write("time,half_length,half_length_ref,length_error,inlet_aperture,inlet_aperture_ref,aperture_error,"
                "inlet_pressure,checked\n")
        for row in table:
            f.write("%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%d\n" % row)
    vertex = "M-vertex" if a.regime == "M" else "K-vertex"
    print("%s: %s, dimensionless toughness K = %.3g, solve %.1f s (%s)" % (name, vertex, ref.k, wall, a.backend))
    for t, l, lr, el, w, wr, ew, p, c in table:
        print("  t = %6.3f s: half-length %.4g m vs %.4g (%+.1f%%), inlet aperture %.4g m vs %.4g (%+.1f%%)%s"
              % (t, l, lr, 100 * el, w, wr, 100 * ew, "" if c else "  [start-up]"))
    worst_l = max(abs(r[3]) for r in table if r[8])
    worst_w = max(abs(r[6]) for r in table if r[8])
    if a.figures:
        figures(out, name, table, ref, a.regime)
    if not (worst_l <= TOL_LENGTH and worst_w <= TOL_APERTURE):
        sys.exit("%s: FAILED against the %s from t = %g s: half-length within %.1f%% (tolerance %.0f%%), "
                 "inlet aperture within %.1f%% (tolerance %.0f%%)"
                 % (name, vertex, a.after, 100 * worst_l, 100 * TOL_LENGTH, 100 * worst_w, 100 * TOL_APERTURE))
    print("%s: passed: from t = %g s the half-length is within %.1f%% and the inlet aperture within %.1f%% of "
          "the %s (tolerances %.0f%%, %.0f%%)" % (name, a.after, 100 * worst_l, 100 * worst_w, vertex,
                                                 100 * TOL_LENGTH, 100 * TOL_APERTURE))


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
    ax[1].set_ylabel("inlet aperture [mm]")
    ax[1].set_title("%s: aperture at the injection" % name)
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
