#!/usr/bin/env python3
"""Brazilian disc test: mesh, solve, post and check (cases/brazilian/README.md).

    run.py [--bin DIR] [--threads N] [--figures] [--rates]

Runs hfdem-mesh and hfdem-solve from --bin (default ROOT/build/bin) on scene.toml, reads the results
with h5py and checks:
  * the run completed, and the load P (reaction of the top platen) peaked and then dropped by at least
    DROP (the disc split);
  * the Brazilian strength 2P/(pi D t) from the peak is within TOL_STRENGTH of rock.tensile_strength;
  * before the peak the two platen reactions balance within BALANCE of the peak load, median over the
    outputs (quasi-static loading; a joint breaking sends a short transient);
  * at the split (the first output after the peak with the load below DROP of it) at least CENTRAL of the
    broken joint length lies within |x| < D/10, and those joints cover at least SPAN of the height between
    the platens (the split runs along the loaded diameter). The last output is reported too.
Writes out/load_displacement.csv and out/summary.txt; --figures also out/load_displacement.png and
out/cracks.png (copied to docs/img/brazilian-load.png and docs/img/brazilian-cracks.png);
--rates reruns the solve at half and twice the platen speed and writes out/rates.csv.
Exits 1 with a line starting "FAIL" for each failed check.
"""
import argparse
import csv
import math
import os
import shutil
import subprocess
import sys
import time
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, HERE)
import scene  # noqa: E402  (the scene generator: parameters and variants)

TOL_STRENGTH = 0.15  # |2P/(pi D) / f_t - 1|
DROP = 0.85          # the load falls below DROP * peak after the peak (the split)
BALANCE = 0.02       # median |F_top + F_bottom| / peak load before the peak (outputs with P > 20 % of the peak)
CENTRAL = 0.75       # fraction of the broken length within |x| < D/10 at the split
SPAN = 0.8           # fraction of the platen-to-platen height covered by the central broken joints
RATE_FACTORS = (0.5, 2.0)  # --rates: platen speed factors besides the scene's
# Passive OpenMP waits unless the caller chose: on a machine shared with other work, spinning threads made the
# 2-thread solve 2-7x slower (README, "Results").
ENV = dict(os.environ, OMP_WAIT_POLICY=os.environ.get("OMP_WAIT_POLICY", "PASSIVE"))


def fail_exit(msg):
    print(f"FAIL {msg}", file=sys.stderr)
    sys.exit(1)


def run(cmd, log):
    t0 = time.perf_counter()
    with open(log, "a") as f:
        f.write("$ " + " ".join(cmd) + "\n")
        f.flush()
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=ENV)
        f.write(r.stdout)
    if r.returncode != 0:
        sys.stderr.write(r.stdout)
        fail_exit(f"{os.path.basename(cmd[0])} exited with {r.returncode} (log: {log})")
    return time.perf_counter() - t0


def mesh_and_solve(bin_dir, scene_path, out, tag, threads, log, overrides=()):
    model = os.path.join(out, f"model{tag}.h5")
    results = os.path.join(out, f"results{tag}.h5")
    t_mesh = run([os.path.join(bin_dir, "hfdem-mesh"), scene_path, "-o", model, "--quiet"] +
                 [x for kv in overrides for x in ("--set", kv)], log)
    cmd = [os.path.join(bin_dir, "hfdem-solve"), model, "-o", results, "--no-progress"]
    if threads:
        cmd += ["--threads", str(threads)]
    t_solve = run(cmd, log)
    return results, t_mesh, t_solve


class Setup:
    """What the checks need from the scene: diameter, platen speed, strength, platen height."""

    def __init__(self, scene_path):
        with open(scene_path, "rb") as f:
            s = tomllib.load(f)
        poly = s["domain"]["polygon"]
        self.D = 2 * max(math.hypot(x, y) for x, y in poly)
        self.H = max(y for _, y in poly) - min(y for _, y in poly)  # flat to flat
        self.v = -s["boundary"][0]["velocity"][1]
        self.ft = s["rock"]["tensile_strength"]
        self.alpha = math.asin(max(abs(x) for x, y in poly if y > 0.999 * max(q for _, q in poly)) / (0.5 * self.D))


class Results:
    """The series of one results file: time, platen reactions, and the joints of the model copy."""

    def __init__(self, path):
        import h5py
        import numpy as np

        self.np = np
        with h5py.File(path, "r") as f:
            self.summary = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f["summary"].attrs.items()}
            ser = f["series"]
            keys = sorted(ser.keys())
            self.t = np.array([ser[k].attrs["time"] for k in keys])
            force = np.array([ser[k]["boundary_force"][:] for k in keys])
            self.top_y, self.bottom_y = force[:, 1], force[:, 3]
            last = ser[keys[-1]]
            self.damage = last["damage"][:]
            self.mode = last["break_mode"][:].astype(int)
            self.break_time = last["break_time"][:]
            m = f["model"]
            self.vx, self.vy = m["vertices/x"][:], m["vertices/y"][:]
            self.tri = m["triangles/vertex"][:].reshape(-1, 3)
            jt = m["joints/triangle"][:].reshape(-1, 2)
            je = m["joints/edge"][:].reshape(-1, 2)
        # Joint end points from side 0: local edge m joins corners m and m+1.
        self.ja = self.tri[jt[:, 0], je[:, 0]]
        self.jb = self.tri[jt[:, 0], (je[:, 0] + 1) % 3]
        self.P = -self.top_y  # the disc pushes the top platen up: P > 0 in compression


def covered(lo, hi):
    """Length of the union of the intervals [lo_i, hi_i]."""
    total, cur = 0.0, None
    for a, b in sorted(zip(lo, hi)):
        if cur is None or a > cur[1]:
            if cur is not None:
                total += cur[1] - cur[0]
            cur = [a, b]
        else:
            cur[1] = max(cur[1], b)
    return total + (cur[1] - cur[0] if cur is not None else 0.0)


def crack(res, su, t):
    """Broken joints at time t (from the break times): fraction of their length within |x| < D/10, the
    share of the platen-to-platen height those cover, and the length share of each break mode."""
    np = res.np
    x0, y0, x1, y1 = res.vx[res.ja], res.vy[res.ja], res.vx[res.jb], res.vy[res.jb]
    length = np.hypot(x1 - x0, y1 - y0)
    broken = (res.damage >= 1) & (res.break_time <= t)
    central = broken & (np.abs(0.5 * (x0 + x1)) < su.D / 10)
    total = float(length[broken].sum())
    return dict(
        t=float(t), broken=int(broken.sum()), length=total,
        central=float(length[central].sum() / total) if total > 0 else 0.0,
        span=covered(np.minimum(y0, y1)[central], np.maximum(y0, y1)[central]) / su.H,
        modes={k: float(length[broken & (res.mode == k)].sum() / max(total, 1e-300)) for k in (1, 2, 3)},
    )


def analyse(res, su):
    """Peak load, strength, balance and crack measures (dict), and the list of failed checks."""
    np = res.np
    P = res.P
    ip = int(np.argmax(P))
    p_peak = float(P[ip])
    sigma = 2 * p_peak / (math.pi * su.D)  # t = 1 m
    after = P[ip:]
    drop = float(after.min() / p_peak) if p_peak > 0 else 1.0
    below = np.nonzero(after < DROP * p_peak)[0]
    t_split = float(res.t[ip + below[0]]) if len(below) else None
    pre = (np.arange(len(P)) <= ip) & (P > 0.2 * p_peak)
    gap = np.abs(res.top_y[pre] + res.bottom_y[pre]) / p_peak if pre.any() else np.array([float("nan")])
    imbalance, imbalance_max = float(np.median(gap)), float(np.max(gap))
    # Where the split started: the first joint to break in the central band, away from the platens.
    mx = 0.5 * (res.vx[res.ja] + res.vx[res.jb])
    my = 0.5 * (res.vy[res.ja] + res.vy[res.jb])
    broken = res.damage >= 1
    inner = broken & (np.abs(mx) < su.D / 10) & (np.abs(my) < 0.5 * su.H - 0.1 * su.D)
    if inner.any():
        k = np.nonzero(inner)[0][np.argmin(res.break_time[inner])]
        start = (float(mx[k]), float(my[k]), float(res.break_time[k]))
    else:
        start = None
    r = dict(
        p_peak=p_peak, t_peak=float(res.t[ip]), delta_peak=float(su.v * res.t[ip]), sigma=sigma,
        error=sigma / su.ft - 1, drop=drop, t_split=t_split, imbalance=imbalance, imbalance_max=imbalance_max,
        split=crack(res, su, t_split) if t_split is not None else None, end=crack(res, su, res.t[-1]),
        start=start, first_break=float(res.break_time[broken].min()) if broken.any() else float("nan"),
        steps=int(res.summary.get("steps", 0)), status=res.summary.get("status", "?"),
    )
    failed = []
    if r["status"] != "completed":
        failed.append(f"the solve did not complete (status {r['status']})")
    if t_split is None:
        failed.append(f"no split: the load never fell below {DROP:.0%} of its peak after the peak "
                      f"(lowest {drop:.1%}); raise time.end")
    if not abs(r["error"]) <= TOL_STRENGTH:
        failed.append(f"strength 2P/(pi D) = {sigma / 1e6:.3f} MPa is {r['error']:+.1%} off tensile_strength "
                      f"{su.ft / 1e6:.3f} MPa (tolerance {TOL_STRENGTH:.0%})")
    if not imbalance <= BALANCE:
        failed.append(f"not quasi-static: the platen reactions differ by {imbalance:.1%} of the peak load before the "
                      f"peak, median (tolerance {BALANCE:.0%}); load more slowly")
    if r["split"] is not None:
        c = r["split"]
        if not c["central"] >= CENTRAL:
            failed.append(f"the crack is not on the loaded diameter: at the split (t = {t_split * 1e3:.4g} ms) "
                          f"{c['central']:.1%} of the broken length lies within |x| < D/10 (at least {CENTRAL:.0%} needed)")
        if not c["span"] >= SPAN:
            failed.append(f"the crack does not span the disc: at the split (t = {t_split * 1e3:.4g} ms) the broken "
                          f"joints within |x| < D/10 cover {c['span']:.1%} of the platen-to-platen height "
                          f"(at least {SPAN:.0%} needed)")
    return r, failed


def describe(c):
    return (f"{c['broken']} broken joints, {c['length'] * 1e3:.1f} mm: {c['central']:.1%} within |x| < D/10, "
            f"covering {c['span']:.1%} of the height; mode I {c['modes'][1]:.0%}, mode II {c['modes'][2]:.0%}, "
            f"mixed {c['modes'][3]:.0%} of the length")


def report(r, su, t_mesh, t_solve, t_post):
    k = flattened_factor(su.alpha)
    lines = [
        f"disc D = {su.D * 1e3:.4g} mm, loading angle 2 alpha = {math.degrees(2 * su.alpha):.4g} deg, "
        f"platen speed {su.v:g} m/s, tensile_strength {su.ft / 1e6:.4g} MPa",
        f"peak load P = {r['p_peak'] / 1e3:.2f} kN/m at t = {r['t_peak'] * 1e3:.4g} ms "
        f"(platen displacement {r['delta_peak'] * 1e6:.1f} um)",
        f"Brazilian strength 2P/(pi D t) = {r['sigma'] / 1e6:.3f} MPa: {r['error']:+.1%} vs tensile_strength "
        f"(tolerance {TOL_STRENGTH:.0%})",
        f"flattened-disc correction k = {k:.4f} (Wang et al. 2004): k 2P/(pi D t) = {k * r['sigma'] / 1e6:.3f} MPa, "
        f"{k * r['sigma'] / su.ft - 1:+.1%}",
        f"after the peak the load fell to {r['drop']:.1%} of it; before the peak the platen reactions differ by "
        f"{r['imbalance']:.2%} of the peak load (median; at most {r['imbalance_max']:.2%}, as joints break)",
    ]
    if r["split"] is not None:
        lines.append(f"split (first output below {DROP:.0%} of the peak, t = {r['t_split'] * 1e3:.4g} ms): "
                     + describe(r["split"]))
    lines.append(f"end (t = {r['end']['t'] * 1e3:.4g} ms): " + describe(r["end"]))
    if r["start"]:
        x, y, tb = r["start"]
        lines.append(f"first joint to break in the central band (away from the platens) at ({x * 1e3:.2f}, "
                     f"{y * 1e3:.2f}) mm, t = {tb * 1e3:.4g} ms; first joint anywhere at t = {r['first_break'] * 1e3:.4g} ms")
    lines.append(f"wall time: mesh {t_mesh:.2f} s, solve {t_solve:.2f} s ({r['steps']} steps), post {t_post:.2f} s")
    return lines


def flattened_factor(alpha):
    """Wang, Jia & Kou (2004), flattened Brazilian disc: sigma_t = k 2P/(pi D t) for the loading angle 2 alpha."""
    sa = math.sin(alpha) / alpha
    return (2 * math.cos(alpha) ** 3 + math.cos(alpha) + sa) ** 2 / (8 * (math.cos(alpha) + sa)) / sa


def write_curve(res, su, path):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time_s", "platen_displacement_m", "load_top_N_per_m", "load_bottom_N_per_m", "sigma_BD_Pa"])
        for t, pt, fb in zip(res.t, res.P, res.bottom_y):
            w.writerow([f"{t:.6e}", f"{su.v * t:.6e}", f"{pt:.6e}", f"{fb:.6e}", f"{2 * pt / (math.pi * su.D):.6e}"])


def plot_cracks(res, su, r, path, note=""):
    """Crack pattern at the last output: mesh outline faint, broken joints thick by break mode."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    np = res.np
    fig, ax = plt.subplots(figsize=(6, 6))
    ax.triplot(res.vx * 1e3, res.vy * 1e3, res.tri, color="0.82", lw=0.3)
    colours = {1: ("tab:red", "mode I"), 2: ("tab:blue", "mode II"), 3: ("tab:purple", "mixed")}
    broken = res.damage >= 1
    for k, (c, name) in colours.items():
        sel = np.nonzero(broken & (res.mode == k))[0]
        segs = [[(res.vx[res.ja[j]] * 1e3, res.vy[res.ja[j]] * 1e3), (res.vx[res.jb[j]] * 1e3, res.vy[res.jb[j]] * 1e3)]
                for j in sel]
        ax.add_collection(LineCollection(segs, colors=c, linewidths=2.4, label=f"{name} ({len(sel)})"))
    for s in (-1, 1):
        ax.axvline(s * su.D / 10 * 1e3, color="0.5", lw=0.6, ls=":")
        half, yf = 0.5 * su.D * math.sin(su.alpha) * 1e3, 0.5 * su.H * 1e3
        ax.plot([-half, half], [s * (yf + 0.4), s * (yf + 0.4)], color="k", lw=4, solid_capstyle="butt")
    ax.text(0, 0.5 * su.H * 1e3 + 1.2, "platen (driven)", ha="center", va="bottom", fontsize=8)
    ax.text(0, -0.5 * su.H * 1e3 - 1.2, "platen (fixed)", ha="center", va="top", fontsize=8)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    e, sp = r["end"], r["split"]
    title = (f"broken joints at the end, t = {e['t'] * 1e3:.3g} ms (peak at {r['t_peak'] * 1e3:.3g} ms): "
             f"{e['central']:.0%} of the length\nwithin |x| < D/10 (dotted)")
    if sp is not None:
        title += f"; at the split (t = {sp['t'] * 1e3:.3g} ms) {sp['central']:.0%}, covering {sp['span']:.0%} of the height"
    ax.set_title(note + title, fontsize=8.5)
    ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def figures(res, su, r, out):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    # Load-displacement curve.
    fig, ax = plt.subplots(figsize=(6, 4.2))
    d = su.v * res.t * 1e6
    ax.plot(d, res.P / 1e3, color="tab:blue", lw=1.6, label="top platen reaction P")
    ax.plot(d, res.bottom_y / 1e3, color="tab:orange", lw=1, ls="--", label="bottom platen reaction")
    p_ref = su.ft * math.pi * su.D / 2
    ax.axhline(p_ref / 1e3, color="0.4", lw=0.8, ls=":", label=r"$\pi D f_t / 2$ (where $2P/\pi D = f_t$)")
    ax.axhspan(p_ref * (1 - TOL_STRENGTH) / 1e3, p_ref * (1 + TOL_STRENGTH) / 1e3, color="0.85", alpha=0.5,
               label=f"±{TOL_STRENGTH:.0%}")
    ax.plot([r["delta_peak"] * 1e6], [r["p_peak"] / 1e3], "o", color="tab:red",
            label=f"peak: 2P/πD = {r['sigma'] / 1e6:.2f} MPa ({r['error']:+.1%})")
    ax.set_xlabel("platen displacement [µm]")
    ax.set_ylabel("load P [kN/m]")
    ax.set_title(f"Brazilian disc D = {su.D * 1e3:g} mm, $f_t$ = {su.ft / 1e6:g} MPa")
    ax.set_xlim(0, d.max())
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=8, loc="upper left")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "load_displacement.png"), dpi=130)
    plt.close(fig)

    plot_cracks(res, su, r, os.path.join(out, "cracks.png"))
    img = os.path.join(ROOT, "docs", "img")
    os.makedirs(img, exist_ok=True)
    shutil.copyfile(os.path.join(out, "cracks.png"), os.path.join(img, "brazilian-cracks.png"))
    shutil.copyfile(os.path.join(out, "load_displacement.png"), os.path.join(img, "brazilian-load.png"))


def rate_row(fac, v, r, t_solve):
    sp = r["split"] or dict(central=float("nan"), span=float("nan"))
    return dict(factor=fac, velocity=v, p_peak=r["p_peak"], sigma=r["sigma"], error=r["error"],
                delta_peak=r["delta_peak"], imbalance=r["imbalance"], split_central=sp["central"],
                split_span=sp["span"], end_central=r["end"]["central"], solve_s=t_solve)


def rates(a, out, log, base_row):
    """Reruns at other platen speeds (end time and output interval scaled with 1/speed) and tabulates the
    peaks. The variants' results files are deleted once read (they are ~100 MB each)."""
    rows = [base_row]
    for fac in RATE_FACTORS:
        v = scene.VELOCITY * fac
        path = os.path.join(out, f"scene_rate{fac:g}.toml")
        with open(path, "w") as f:
            # As far again for the platen, plus 15 % (the peak comes later at higher speeds); same output spacing.
            f.write(scene.scene_text(velocity=v, end=1.15 * scene.END / fac, outputs=round(1.15 * scene.OUTPUTS)))
        results, _, t_solve = mesh_and_solve(a.bin, path, out, f"_rate{fac:g}", a.threads, log)
        r, _ = analyse(Results(results), Setup(path))
        os.remove(results)
        rows.append(rate_row(fac, v, r, t_solve))
        q = rows[-1]
        split = (f"split {q['split_central']:.0%} within D/10" if r["split"] is not None
                 else "NO SPLIT within the run: the peak is a lower bound")
        print(f"brazilian: rate x{fac:g} (v = {v:g} m/s): P = {r['p_peak'] / 1e3:.2f} kN/m, 2P/(pi D) = "
              f"{r['sigma'] / 1e6:.3f} MPa ({r['error']:+.1%}) at {r['delta_peak'] * 1e6:.1f} um; {split}; "
              f"reactions differ by {r['imbalance']:.2%}; solve {t_solve:.1f} s")
    rows.sort(key=lambda q: q["velocity"])
    with open(os.path.join(out, "rates.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    ref = next(q for q in rows if q["factor"] == 1.0)["p_peak"]
    for q in rows:
        print(f"brazilian:   v = {q['velocity']:g} m/s: peak {q['p_peak'] / 1e3:.2f} kN/m "
              f"({q['p_peak'] / ref - 1:+.2%} vs the scene's speed)")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "bin"), help="folder of hfdem-mesh and hfdem-solve")
    ap.add_argument("--threads", default="")
    ap.add_argument("--figures", action="store_true")
    ap.add_argument("--rates", action="store_true", help="also rerun at half and twice the platen speed")
    ap.add_argument("--set", action="append", default=[], help="KEY=VALUE for hfdem-mesh --set (repeatable)")
    ap.add_argument("--out", default="", help="output folder (default: out/)")
    ap.add_argument("--metrics", default="", help="write the strength error and wall time as JSON here")
    a = ap.parse_args()
    a.bin = os.path.abspath(a.bin)
    for tool in ("hfdem-mesh", "hfdem-solve"):
        if not os.access(os.path.join(a.bin, tool), os.X_OK):
            fail_exit(f"{os.path.join(a.bin, tool)} not found: build it, or pass BIN=DIR to make")

    scene_path = os.path.join(HERE, "scene.toml")
    with open(scene_path) as f:
        if f.read() != scene.scene_text():
            fail_exit("scene.toml differs from what scene.py writes: edit the parameters in scene.py and run "
                      "`python3 scene.py`")
    out = os.path.abspath(a.out) if a.out else os.path.join(HERE, "out")
    os.makedirs(out, exist_ok=True)
    log = os.path.join(out, "run.log")
    open(log, "w").close()

    results, t_mesh, t_solve = mesh_and_solve(a.bin, scene_path, out, "", a.threads, log, a.set)
    t0 = time.perf_counter()
    su = Setup(scene_path)
    res = Results(results)
    r, failed = analyse(res, su)
    write_curve(res, su, os.path.join(out, "load_displacement.csv"))
    t_post = time.perf_counter() - t0
    lines = report(r, su, t_mesh, t_solve, t_post)
    with open(os.path.join(out, "summary.txt"), "w") as f:
        f.write("\n".join(lines) + "\n")
    for line in lines:
        print("brazilian: " + line)
    if a.figures:
        figures(res, su, r, out)
        print("brazilian: wrote out/load_displacement.png, out/cracks.png, docs/img/brazilian-{load,cracks}.png")
    if a.rates:
        rates(a, out, log, rate_row(1.0, su.v, r, t_solve))
    if a.metrics:
        import json
        m = {"error": abs(r["error"]), "error_kind": "|2 P_peak / (pi D) / tensile_strength - 1|",
             "wall_s": t_mesh + t_solve + t_post, "solve_s": t_solve, "passed": not failed}
        with open(a.metrics + ".tmp", "w") as f:
            json.dump(m, f)
        os.replace(a.metrics + ".tmp", a.metrics)
    for msg in failed:
        print(f"FAIL brazilian: {msg}", file=sys.stderr)
    if failed:
        sys.exit(1)
    print("brazilian: all checks passed")


if __name__ == "__main__":
    main()
