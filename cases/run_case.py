#!/usr/bin/env python3
"""Runs one case: mesh, solve and post at each mesh size, then checks it against its reference.

Called by cases/case.mk; the case's reference.py supplies LINE, CROSSINGS and the tolerances.
Writes out/line_h<H>.csv per size, out/convergence.csv (error against the finest run and the wall
time of each tool per size), and with --figures out/line.png and out/pressure.png.
"""
import argparse
import csv
import importlib.util
import math
import os
import re
import shutil
import subprocess
import sys
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
BIN = os.path.join(ROOT, "build", "bin")


def die(msg):
    print(f"FAIL {msg}", file=sys.stderr)
    sys.exit(1)


def run(cmd, log):
    t0 = time.perf_counter()
    with open(log, "a") as f:
        f.write("$ " + " ".join(cmd) + "\n")
        f.flush()
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        f.write(r.stdout)
    if r.returncode != 0:
        sys.stderr.write(r.stdout)
        die(f"{os.path.basename(cmd[0])} exited with {r.returncode} (log: {log})")
    return time.perf_counter() - t0, r.stdout


def load_reference(case_dir):
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # checks.py
    spec = importlib.util.spec_from_file_location("reference", os.path.join(case_dir, "reference.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def read_line(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    field = [k for k in rows[0].keys() if k not in ("s", "x", "y")][0]
    return ([float(r["s"]) for r in rows], [float(r["x"]) for r in rows], [float(r["y"]) for r in rows],
            [float(r[field]) for r in rows])


def fmt_h(h):
    return ("%g" % h).replace("/", "_")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", required=True)
    ap.add_argument("--sizes", required=True, help="comma-separated mesh sizes, coarse to fine")
    ap.add_argument("--backend", default="cpu")
    ap.add_argument("--threads", default="")
    ap.add_argument("--samples", type=int, default=801)
    ap.add_argument("--figures", action="store_true")
    ap.add_argument("--smoke", action="store_true", help="coarse sizes only: feature checks, no convergence check")
    ap.add_argument("--set", action="append", default=[], help="KEY=VALUE for hfdem-mesh --set (repeatable)")
    ap.add_argument("--no-explicit", action="store_true", help="skip the case's explicit-route run")
    ap.add_argument("--out", default="", help="output folder (default: the case's out/)")
    ap.add_argument("--metrics", default="", help="write the run's error and wall time as JSON here (make accuracy)")
    ap.add_argument("--reference-lines", default="",
                    help="folder of a reference run's line CSVs: the metrics' error is against them")
    a = ap.parse_args()

    case = os.path.abspath(a.case)
    name = os.path.basename(case)
    ref = load_reference(case)
    out = os.path.abspath(a.out) if a.out else os.path.join(case, "out")
    os.makedirs(out, exist_ok=True)
    log = os.path.join(out, "run.log")
    open(log, "w").close()
    sizes = [float(s) for s in a.sizes.split(",") if s]
    scene = os.path.join(case, "scene.toml")
    field = getattr(ref, "FIELD", "pore_pressure")
    line_defs = ref.LINES  # [(name, (x0, y0), (x1, y1)), ...]; the first is the primary line

    def solve(model, results, route):
        cmd = [os.path.join(BIN, "hfdem-solve"), model, "-o", results, "--backend", a.backend, "--no-progress",
               "--steady", route]
        if a.threads:
            cmd += ["--threads", a.threads]
        t, txt = run(cmd, log)
        m = re.search(r"hfdem-solve: ([a-z ]+) \((.*)\): (\d+) steps", txt)
        return (t,) + ((m.group(1), m.group(2), int(m.group(3))) if m else ("?", "?", 0))

    def sample(results, tag):
        prof = {}
        t = 0.0
        for ln, (x0, y0), (x1, y1) in line_defs:
            csv_path = os.path.join(out, f"line_{ln}_h{tag}.csv")
            dt, _ = run([os.path.join(BIN, "hfdem-post"), "line", results, "--from", f"{x0},{y0}", "--to",
                         f"{x1},{y1}", "--field", field, "--samples", str(a.samples), "-o", csv_path], log)
            t += dt
            prof[ln] = read_line(csv_path)
        return t, prof

    rows, lines = [], {ln: {} for ln, _, _ in line_defs}
    for h in sizes:
        tag = fmt_h(h)
        d = os.path.join(out, f"h{tag}")
        os.makedirs(d, exist_ok=True)
        model, results = os.path.join(d, "model.h5"), os.path.join(d, "results.h5")
        t_mesh, txt = run([os.path.join(BIN, "hfdem-mesh"), scene, "-o", model, "--mesh-size", str(h)] +
                            [x for kv in a.set for x in ("--set", kv)], log)
        ntri = int(re.search(r"triangles (\d+)", txt).group(1))
        npore = int(re.search(r"pore nodes (\d+)", txt).group(1))
        t_solve, status, route, steps = solve(model, results, "direct")
        t_post, prof = sample(results, tag)
        for ln in prof:
            lines[ln][h] = prof[ln]
        rows.append(dict(mesh_size=h, triangles=ntri, pore_nodes=npore, route=route, steps=steps, status=status,
                         mesh_s=t_mesh, solve_s=t_solve, post_s=t_post))
        print(f"  {name}: h = {h:g}: {ntri} triangles, {status} by {route}, {steps} steps, "
              f"mesh {t_mesh:.2f} s, solve {t_solve:.2f} s, post {t_post:.2f} s")

    # The explicit route on the coarsest mesh, for the accuracy-versus-time table.
    explicit = None
    if getattr(ref, "EXPLICIT", False) and not a.no_explicit:
        h = sizes[0]
        d = os.path.join(out, f"h{fmt_h(h)}")
        t_solve, status, route, steps = solve(os.path.join(d, "model.h5"), os.path.join(d, "explicit.h5"), "explicit")
        _, prof = sample(os.path.join(d, "explicit.h5"), fmt_h(h) + "_explicit")
        explicit = dict(mesh_size=h, triangles=rows[0]["triangles"], pore_nodes=rows[0]["pore_nodes"], route=route,
                        steps=steps, status=status, mesh_s=rows[0]["mesh_s"], solve_s=t_solve, post_s=0.0,
                        prof=prof)
        print(f"  {name}: h = {h:g}: {status} by {route}, {steps} steps, solve {t_solve:.2f} s")

    primary = line_defs[0][0]
    drop = ref.PRESSURE_DROP
    if drop is None:  # the range of the finest primary profile
        vals = [v for v in lines[primary][sizes[-1]][3] if v == v]
        drop = max(vals) - min(vals)
    ref.PRESSURE_DROP = drop
    exclude = getattr(ref, "EXCLUDE", [])
    fs, fx, fy, fv = lines[primary][sizes[-1]]
    ext = math.hypot(fx[-1] - fx[0], fy[-1] - fy[0])
    keep = [i for i in range(len(fs)) if all(math.hypot(fx[i] - px, fy[i] - py) > 1e-6 * ext for px, py in exclude)]
    table = rows + ([explicit] if explicit else [])
    for r in table:
        v = (r["prof"][primary] if "prof" in r else lines[primary][r["mesh_size"]])[3]
        diffs = [abs(v[i] - fv[i]) / drop for i in keep]
        r["error_max"] = max(diffs)
        r["error_rms"] = math.sqrt(sum(d * d for d in diffs) / len(diffs))
    published = hasattr(ref, "published_error")
    for r in table:  # against the published reference, where the case has one
        if published:
            h = r["mesh_size"]
            src = r["prof"] if "prof" in r else {ln: lines[ln][h] for ln in lines}
            r["published_error"] = ref.published_error({ln: {h: src[ln]} for ln in src}, h)[0]
    conv = os.path.join(out, "convergence.csv")
    keys = ["mesh_size", "triangles", "pore_nodes", "route", "steps", "status", "error_max", "error_rms"] + \
        (["published_error"] if published else []) + ["mesh_s", "solve_s", "post_s"]
    with open(conv + ".tmp", "w", newline="") as f:
        f.write(f"# error: max and rms of |p_h - p_finest| / {drop:g} Pa along line {primary}, "
                f"against the finest direct solve (h = {sizes[-1]:g})"
                + ("; published_error: max |p_h - p_ref| at the published reference points" if published else "")
                + "\n")
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in table:
            w.writerow({k: (("%.6g" % r[k]) if isinstance(r[k], float) else r[k]) for k in keys})
    os.replace(conv + ".tmp", conv)

    ok = True

    def report(passed, msg):
        nonlocal ok
        ok &= passed
        print(("PASS " if passed else "FAIL ") + f"{name}: {msg}")

    for r in table:
        report(r["status"] in ref.ACCEPT_STATUS, f"h = {r['mesh_size']:g} ({r['route']}) status '{r['status']}'")
    if explicit:
        d = 0.0
        for ln, _, _ in line_defs:
            va, vb = explicit["prof"][ln][3], lines[ln][sizes[0]][3]
            d = max(d, max(abs(p - q) for p, q in zip(va, vb)) / drop)
        report(d <= 1e-6, f"h = {sizes[0]:g}: explicit and direct routes agree within {d:.2e} <= 1e-6 of the drop "
                          f"({explicit['solve_s']:.2f} s vs {rows[0]['solve_s']:.2f} s)")
    for passed, msg in ref.check(lines, sizes, a.smoke):
        report(passed, msg)
    if a.metrics:
        write_metrics(a, ref, rows, lines, primary, drop, keep, ok)

    if a.figures:
        figures(case, name, out, sizes, lines, ref, field)
        if published and hasattr(ref, "PEER"):
            cost_figure(name, out, rows, ref)
    sys.exit(0 if ok else 1)


def write_metrics(a, ref, rows, lines, primary, drop, keep, ok):
    """The last size's error (published reference, else the reference run's lines) and wall times."""
    import json
    r = rows[-1]
    h = r["mesh_size"]
    if a.reference_lines:
        rs, _, _, rv = read_line(os.path.join(a.reference_lines, os.path.basename(
            [f for f in os.listdir(a.reference_lines) if f.startswith(f"line_{primary}_h")][0])))
        ours = lines[primary][h][3]
        drop = max(v for v in rv if v == v) - min(v for v in rv if v == v)  # the reference run's range
        err = max(abs(ours[i] - rv[i]) / drop for i in keep if i < len(rv))
        kind = f"max |p - p_ref| / {drop:g} along line {primary} against the reference run"
    elif "published_error" in r:
        err, kind = r["published_error"], "max error at the published reference points"
    else:
        err, kind = float("nan"), "none"
    m = {"error": err, "error_kind": kind, "wall_s": r["mesh_s"] + r["solve_s"] + r["post_s"],
         "solve_s": r["solve_s"], "triangles": r["triangles"], "passed": ok}
    with open(a.metrics + ".tmp", "w") as f:
        json.dump(m, f)
    os.replace(a.metrics + ".tmp", a.metrics)


def cost_figure(name, out, rows, ref):
    """Error at the published points against wall time (mesh + solve + post), beside a peer's measured rows."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import checks
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    t = [r["mesh_s"] + r["solve_s"] + r["post_s"] for r in rows]
    e = [r["published_error"] for r in rows]
    ax.loglog(t, e, "o-", label="hfdem (mesh + solve + post, 2 cores)")
    for r, ti, ei in zip(rows, t, e):
        ax.annotate(f"h={r['mesh_size']:g}", (ti, ei), textcoords="offset points", xytext=(4, 4), fontsize=7)
    csv_name, case = ref.PEER
    peer = checks.peer_rows(csv_name, case)
    for kind, style in (("simplex", "s--"), ("Cartesian", "^:")):
        pr = [r for r in peer if r["grid"].startswith(kind)]
        if pr:
            ax.loglog([float(r["wall_s"]) for r in pr], [float(r["max_err"]) for r in pr], style,
                      label=f"PorePy 1.9 MPFA, {kind} (set-up + solve)")
    ax.set_xlabel("wall time [s]")
    ax.set_ylabel("max error at the published points")
    ax.set_title(f"{name}: error against wall time")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "cost.png"), dpi=120)
    print(f"  {name}: wrote out/cost.png")


def figures(case, name, out, sizes, lines, ref, field):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    defs = ref.LINES
    fig, axes = plt.subplots(1, len(defs), figsize=(6.4 * len(defs), 4.0), squeeze=False)
    for ax, (ln, (x0, y0), (x1, y1)) in zip(axes[0], defs):
        shown, unit = getattr(ref, "PLOT", (None, f"{field} [Pa]"))  # PLOT: (f(value, x, y), axis label)
        for h in sizes:
            s, xs, ys, v = lines[ln][h]
            ax.plot(s, [shown(q, px, py) for q, px, py in zip(v, xs, ys)] if shown else v, label=f"h = {h:g} m")
        if hasattr(ref, "reference_curve"):
            rc = ref.reference_curve(ln)
            if rc:
                ax.plot(rc[0], rc[1], "k--", label=rc[2])
        ax.set_xlabel(f"distance along ({x0:g}, {y0:g}) -> ({x1:g}, {y1:g}) [m]")
        ax.set_ylabel(unit)
        ax.set_title(f"{name}: line {ln}")
        ax.grid(alpha=0.3)
        ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "line.png"), dpi=120)
    print(f"  {name}: wrote out/line.png")
    finest = fmt_h(sizes[-1])
    vtk_dir = os.path.join(out, "vtk")
    subprocess.run([os.path.join(BIN, "hfdem-post"), "vtk", os.path.join(out, f"h{finest}", "results.h5"), "-o",
                    vtk_dir], check=True)
    pvbatch = shutil.which("pvbatch")
    xvfb = shutil.which("xvfb-run")
    if not pvbatch or not xvfb:
        print(f"  {name}: pvbatch or xvfb-run not found (make deps-render installs them): no pressure map")
        return
    png = os.path.join(out, "pressure.png")
    (x0, y0), (x1, y1) = defs[0][1], defs[0][2]
    cmd = [xvfb, "-a", pvbatch, os.path.join(ROOT, "post", "render_pressure.py"), os.path.join(vtk_dir, "results.pvd"),
           png, "--field", field, "--line", f"{x0},{y0},{x1},{y1}"]
    for attempt in range(3):  # xvfb-run -a occasionally loses its X server connection at start
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if r.returncode == 0 and os.path.exists(png):
            break
    if r.returncode != 0 or not os.path.exists(png):
        sys.stderr.write(r.stdout)
        die(f"{name}: pressure map rendering failed")
    print(f"  {name}: wrote out/pressure.png")


if __name__ == "__main__":
    main()
