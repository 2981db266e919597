#!/usr/bin/env python3
"""Terzaghi consolidation: mesh, solve, post, and the check against eq 30-31 (SPEC terzaghi)."""
import argparse
import csv
import math
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))

# SPEC: G, K (drained), M, alpha, k, mu, H, top load.
G, K, M, ALPHA, PERM, MU, H, PZ = 2e8, 5e8, 4e9, 1.0, 8e-12, 1e-3, 10.0, 1e5
A1 = K + 4 * G / 3                     # constrained modulus alpha1
S = 1 / M + ALPHA ** 2 / A1            # storage coefficient
P0 = ALPHA * PZ / (A1 * S)             # undrained pressure (SPEC; the paper prints alpha Pz / alpha1)
C = PERM / (MU * S)                    # consolidation coefficient
TIMES = [0.5, 2.0, 5.0, 10.0]          # check times [s]
TOL = 0.05                             # of P0 for pressure, relative for settlement
TERMS = 400


def pressure(depth, t):
    """Eq 30: depth below the drained top [m]."""
    zh, th = depth / H, C * t / H ** 2
    return 2 * P0 * sum(math.sin(a * zh) / a * math.exp(-a * a * th)
                        for a in (math.pi / 2 * (2 * m + 1) for m in range(TERMS)))


def settlement(t):
    """Eq 31 at the top (z = H): downward displacement [m]."""
    th = C * t / H ** 2
    s = sum(math.exp(-a * a * th) / (a * a) for a in (math.pi / 2 * (2 * m + 1) for m in range(TERMS)))
    return -(H * PZ / A1) * (2 * ALPHA * P0 / PZ * s - 1)


def run(cmd, log):
    t0 = time.time()
    r = subprocess.run(cmd, capture_output=True, text=True)
    log.write("$ " + " ".join(cmd) + "\n" + r.stdout + r.stderr)
    if r.returncode != 0:
        sys.exit("terzaghi: %s failed (exit %d): %s" % (os.path.basename(cmd[0]), r.returncode,
                                                         r.stderr.strip().splitlines()[-1:]))
    return time.time() - t0, r.stdout


def read_csv(text):
    rows = list(csv.reader(text.strip().splitlines()))
    return [[float(v) for v in r] for r in rows[1:]]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "bin"))
    ap.add_argument("--threads", default="")
    ap.add_argument("--size", type=float, default=0.5)
    ap.add_argument("--figures", action="store_true")
    ap.add_argument("--set", action="append", default=[], help="KEY=VALUE for hfdem-mesh --set (repeatable)")
    ap.add_argument("--out", default="", help="output folder (default: out/)")
    ap.add_argument("--metrics", default="", help="write the errors and wall time as JSON here (make accuracy)")
    a = ap.parse_args()
    out = os.path.abspath(a.out) if a.out else os.path.join(HERE, "out")
    os.makedirs(out, exist_ok=True)
    model, results = os.path.join(out, "model.h5"), os.path.join(out, "results.h5")
    log = open(os.path.join(out, "log.txt"), "w")
    t_mesh, _ = run([os.path.join(a.bin, "hfdem-mesh"), os.path.join(HERE, "scene.toml"), "-o", model, "--mesh-size",
                     str(a.size), "--quiet"] + [x for kv in a.set for x in ("--set", kv)], log)
    t_post = 0.0
    cmd = [os.path.join(a.bin, "hfdem-solve"), model, "-o", results, "--no-progress"]
    if a.threads:
        cmd += ["--threads", a.threads]
    wall, _ = run(cmd, log)
    post = os.path.join(a.bin, "hfdem-post")
    worst_p, worst_u, profiles, rows = 0.0, 0.0, {}, []
    for t in TIMES:
        dt_post, txt = run([post, "line", results, "--from", "0.5,0", "--to", "0.5,10", "--field", "pore_pressure",
                            "--time", str(t), "--samples", "81"], log)
        t_post += dt_post
        prof = [(H - y, p) for _, _, y, p in read_csv(txt) if not math.isnan(p)]
        profiles[t] = prof
        err_p = max(abs(p - pressure(d, t)) for d, p in prof) / P0
        _, txt = run([post, "probe", results, "--at", "0.5,9.999", "--field", "displacement_y"], log)
        series = read_csv(txt)
        tn, uy = min(series, key=lambda r: abs(r[0] - t))
        ref = settlement(tn)
        err_u = abs(-uy - ref) / ref
        worst_p, worst_u = max(worst_p, err_p), max(worst_u, err_u)
        rows.append((tn, err_p, -uy, ref, err_u))
    with open(os.path.join(out, "check.csv"), "w") as f:
        f.write("time,max_pressure_error_over_P0,settlement,settlement_eq31,settlement_error\n")
        for r in rows:
            f.write("%.6g,%.6g,%.6g,%.6g,%.6g\n" % r)
    print("terzaghi: mesh %.3g m, solve %.1f s, P0 = %.6g Pa, c = %.4g m^2/s" % (a.size, wall, P0, C))
    for tn, ep, u, ref, eu in rows:
        print("  t = %5.2f s: max |p - eq 30| = %.2f%% of P0, settlement %.4e m vs eq 31 %.4e m (%+.2f%%)"
              % (tn, 100 * ep, u, ref, 100 * (u / ref - 1)))
    if a.metrics:
        import json
        m = {"error": max(worst_p, worst_u), "error_kind": "max of |p - eq 30| / P0 and |settlement / eq 31 - 1| at "
             "t = 0.5, 2, 5, 10 s", "errors": {"pressure_over_P0": worst_p, "settlement": worst_u},
             "wall_s": t_mesh + wall + t_post, "solve_s": wall, "passed": worst_p <= TOL and worst_u <= TOL}
        with open(a.metrics + ".tmp", "w") as f:
            json.dump(m, f)
        os.replace(a.metrics + ".tmp", a.metrics)
    if a.figures:
        figures(out, profiles, results, post, log)
    if worst_p > TOL or worst_u > TOL:
        sys.exit("terzaghi: FAILED: pressure error %.2f%% of P0, settlement error %.2f%% (tolerance %.0f%%)"
                 % (100 * worst_p, 100 * worst_u, 100 * TOL))
    print("terzaghi: passed (pressure within %.2f%% of P0, settlement within %.2f%%; tolerance %.0f%%)"
          % (100 * worst_p, 100 * worst_u, 100 * TOL))


def figures(out, profiles, results, post, log):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 2, figsize=(10, 4.2))
    for i, t in enumerate(TIMES):
        d = [r[0] for r in profiles[t]]
        ax[0].plot([p / 1e3 for _, p in profiles[t]], d, "o", ms=3, color="C%d" % i, label="hfdem t = %g s" % t)
        dd = [H * k / 200 for k in range(201)]
        ax[0].plot([pressure(x, t) / 1e3 for x in dd], dd, "-", color="C%d" % i, lw=1)
    ax[0].invert_yaxis()
    ax[0].set_xlabel("pore pressure [kPa]")
    ax[0].set_ylabel("depth below the drained top [m]")
    ax[0].set_title("pore pressure: hfdem (dots), eq 30 (lines)")
    ax[0].legend(fontsize=8)
    _, txt = run([post, "probe", results, "--at", "0.5,9.999", "--field", "displacement_y"], log)
    series = read_csv(txt)
    ax[1].plot([r[0] for r in series], [-1e3 * r[1] for r in series], "o", ms=3, label="hfdem")
    tt = [10.0 * k / 200 for k in range(201)]
    ax[1].plot(tt, [1e3 * settlement(t) for t in tt], "-", label="eq 31")
    ax[1].set_xlabel("time [s]")
    ax[1].set_ylabel("settlement of the top [mm]")
    ax[1].set_title("settlement")
    ax[1].legend()
    fig.tight_layout()
    png = os.path.join(out, "terzaghi.png")
    fig.savefig(png, dpi=120)
    img = os.path.join(ROOT, "docs", "img", "terzaghi.png")
    fig.savefig(img + ".tmp.png", dpi=120)
    os.replace(img + ".tmp.png", img)
    print("terzaghi: figure %s (copied to docs/img/terzaghi.png)" % png)


if __name__ == "__main__":
    main()
