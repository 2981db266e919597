#!/usr/bin/env python3
"""make accuracy: what accuracy costs in time, per case and per knob.

Every case folder with a `sweep.toml` names its runner and its knobs. Each knob value is one run of the
case with that one scene key changed (`hfdem-mesh --set`, or the runner's mesh-size flag), measured by the
case's own reference through the runner's `--metrics` JSON: error and wall time (mesh + solve + post).
Writes OUT/NAME.csv per case, then the page (docs/accuracy.md) with one error-against-time figure per
case (docs/img/accuracy-NAME.png), a table and one sentence of advice. `--quick` runs each knob's
`quick` values only and writes the page under OUT (CI exercises the machinery with it).
"""
import argparse
import csv
import datetime
import json
import os
import platform
import subprocess
import sys
import time
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
PY = sys.executable or "/usr/bin/python3"


def die(msg):
    print(f"accuracy: error: {msg}", file=sys.stderr)
    sys.exit(1)


def load_sweep(case):
    path = os.path.join(HERE, case, "sweep.toml")
    with open(path, "rb") as f:
        sw = tomllib.load(f)
    for key in ("command", "reference", "knob"):
        if key not in sw:
            die(f"{path}: {key} is required")
    for i, k in enumerate(sw["knob"]):
        for key in ("key", "values", "default"):
            if key not in k:
                die(f"{path}: knob[{i}].{key} is required")
        if k["default"] not in k["values"]:
            die(f"{path}: knob[{i}] ({k['key']}): default {k['default']!r} is not among its values")
    return sw


def fmt(v):
    return ("%g" % v) if isinstance(v, float) else str(v)


def default_size(sw):
    for k in sw["knob"]:
        if k["key"] == sw.get("size_key", "mesh.size"):
            return k["default"]
    return sw.get("size", "")


def knob_name(k):
    return k.get("label") or (k["key"] if isinstance(k["key"], str) else "+".join(k["key"]))


def run_one(case, sw, sets, size, out_dir, a, extra=(), need_error=True, threads=None):
    """One run of the case's runner; returns its metrics (dict) and the wall time of the runner."""
    os.makedirs(out_dir, exist_ok=True)
    metrics = os.path.join(out_dir, "metrics.json")
    if os.path.exists(metrics):
        os.remove(metrics)
    subst = {"py": PY, "root": ROOT, "case": os.path.join(HERE, case),
             "threads": a.threads if threads is None else fmt(threads), "size": fmt(size),
             "backend": a.backend}
    cmd = [c.format(**subst) for c in sw["command"]]
    for key, value in sets:
        cmd += ["--set", f"{key}={fmt(value)}"]
    cmd += ["--out", out_dir, "--metrics", metrics] + list(extra)
    t0 = time.perf_counter()
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    wall = time.perf_counter() - t0
    with open(os.path.join(out_dir, "run.txt"), "w") as f:
        f.write("$ " + " ".join(cmd) + "\n" + r.stdout)
    if not os.path.exists(metrics):
        tail = " | ".join(r.stdout.strip().splitlines()[-3:])
        die(f"{case}: {' '.join(f'{k}={fmt(v)}' for k, v in sets) or 'defaults'}: the run wrote no metrics "
            f"(exit {r.returncode}): {tail}")
    with open(metrics) as f:
        m = json.load(f)
    if need_error and not (isinstance(m.get("error"), (int, float)) and m["error"] == m["error"] and m.get("wall_s", 0) > 0):
        die(f"{case}: {out_dir}: the metrics have no finite error or wall time: {m}")
    return m, wall


def sweep_case(case, a):
    sw = load_sweep(case)
    out = os.path.join(a.out, case)
    ref_extra = []
    if "reference_run" in sw:  # the error is against our own finest run
        rr = sw["reference_run"]
        d = os.path.join(out, "reference")
        print(f"accuracy: {case}: reference run ({rr.get('label', '')})", flush=True)
        run_one(case, sw, list(rr.get("set", {}).items()), rr.get("size", default_size(sw)), d, a, need_error=False)
        ref_extra = ["--reference-lines", d]
    rows, seen = [], {}
    size_key = sw.get("size_key", "mesh.size")
    for k in sw["knob"]:
        values = k.get("quick", []) if a.quick else k["values"]
        for v in values:
            keys = k["key"] if isinstance(k["key"], list) else [k["key"]]
            # "threads" is the solver's, not a scene key; the size may travel in the runner's command.
            sets = [] if keys == ["threads"] or (keys == [size_key] and sw.get("size_in_command")) else \
                [(key, v) for key in keys]
            size = v if k["key"] == size_key else default_size(sw)
            name = knob_name(k)
            tag = (name, fmt(v)) if v != k["default"] else ("default", "")
            if tag in seen:  # every knob's default is the same run
                m, wall = seen[tag]
            else:
                d = os.path.join(out, f"{name.replace('[', '').replace(']', '').replace(' ', '_')}={fmt(v)}")
                print(f"accuracy: {case}: {name} = {fmt(v)}", flush=True)
                m, wall = run_one(case, sw, sets if v != k["default"] else [], size, d, a, ref_extra,
                                  threads=v if keys == ["threads"] else None)
                seen[tag] = (m, wall)
            rows.append({"case": case, "knob": name, "value": fmt(v), "default": int(v == k["default"]),
                         "error": m["error"], "error_kind": m["error_kind"], "wall_s": m["wall_s"],
                         "solve_s": m.get("solve_s", float("nan")), "passed": int(bool(m.get("passed"))),
                         "device": a.device})
    path = os.path.join(a.out, f"{case}.csv")
    keys = ["case", "knob", "value", "default", "error", "error_kind", "wall_s", "solve_s", "passed", "device"]
    with open(path + ".tmp", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: (("%.6g" % r[k]) if isinstance(r[k], float) else r[k]) for k in keys})
    os.replace(path + ".tmp", path)
    return sw, rows


def figure(case, sw, rows, png):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for i, k in enumerate(sw["knob"]):
        pts = [r for r in rows if r["knob"] == knob_name(k)]
        if not pts:
            continue
        ax.loglog([r["wall_s"] for r in pts], [max(r["error"], 1e-12) for r in pts], "o-", color=f"C{i}",
                  label=knob_name(k))
        for r in pts:
            ax.annotate(r["value"], (r["wall_s"], max(r["error"], 1e-12)), textcoords="offset points",
                        xytext=(4, 3), fontsize=7, color=f"C{i}")
    d = [r for r in rows if r["default"]]
    if d:
        ax.loglog([d[0]["wall_s"]], [max(d[0]["error"], 1e-12)], "k*", ms=14, label="as the case ships", zorder=5)
    peer = sw.get("peer")
    if peer:
        sys.path.insert(0, HERE)
        import checks
        pr = checks.peer_rows(peer["file"], peer["case"])
        for kind, style in (("simplex", "s--"), ("Cartesian", "^:")):
            p = [r for r in pr if r["grid"].startswith(kind)]
            if p:
                ax.loglog([float(r["wall_s"]) for r in p], [float(r["max_err"]) for r in p], style, color="0.5",
                          label=f"{peer['name']}, {kind}")
    ax.set_xlabel("wall time, mesh + solve + post [s]")
    ax.set_ylabel("error")
    import textwrap
    ax.set_title("\n".join(textwrap.wrap(f"{case}: error against {sw['reference']}", 70)), fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(png + ".tmp.png", dpi=110)
    os.replace(png + ".tmp.png", png)
    plt.close(fig)


def advice(sw, rows):
    d = [r for r in rows if r["default"]]
    if not d:
        return ""
    d = d[0]
    text = f"As the case ships: {d['error']:.3g} in {d['wall_s']:.3g} s."
    better = [r for r in rows if r["error"] < 0.5 * d["error"]]
    if better:
        b = min(better, key=lambda r: r["wall_s"])
        text += (f" Half that error or less first comes from {b['knob']} = {b['value']}: {b['error']:.3g} in "
                 f"{b['wall_s']:.3g} s ({b['wall_s'] / d['wall_s']:.2g}× the time).")
    cheaper = [r for r in rows if r["wall_s"] < 0.7 * d["wall_s"] and r["error"] <= 2 * d["error"]]
    if cheaper:
        c = min(cheaper, key=lambda r: r["wall_s"])
        text += (f" Within twice that error, the cheapest is {c['knob']} = {c['value']}: {c['error']:.3g} "
                 f"in {c['wall_s']:.3g} s.")
    return text


def page(results, a):
    img_dir = os.path.join(os.path.dirname(a.page), "img")
    os.makedirs(img_dir, exist_ok=True)
    lines = ["# What accuracy costs in time", "",
             "Generated by `make accuracy` (`cases/accuracy.py`; do not edit by hand) on "
             f"{datetime.date.today().isoformat()}; rows made on "
             f"{', '.join(sorted({r['device'] for _, rows in results.values() for r in rows}))} (each row's device "
             "is in its CSV). Each case's "
             "`sweep.toml` lists its knobs; every point is one run of the case with that one scene key changed "
             "and everything else as the case ships it (its scene, and hfdem's defaults for the keys the scene "
             "leaves unset), timed over the whole pipeline (`hfdem-mesh` + `hfdem-solve` + `hfdem-post`). The "
             "star is the run with every knob as shipped. The last column is the case's own check on that one "
             "run (for a flow case, with its one mesh as the finest). "
             "Raw numbers: [accuracy/CASE.csv](accuracy/)." + (" QUICK=1: each knob's quick values only." if a.quick else ""),
             ""]
    data_dir = os.path.join(os.path.dirname(a.page), "accuracy")
    os.makedirs(data_dir, exist_ok=True)
    for case, (sw, rows) in results.items():
        src = os.path.join(a.out, f"{case}.csv")
        with open(src) as f, open(os.path.join(data_dir, f"{case}.csv.tmp"), "w") as g:
            g.write(f.read())
        os.replace(os.path.join(data_dir, f"{case}.csv.tmp"), os.path.join(data_dir, f"{case}.csv"))
        png = os.path.join(img_dir, f"accuracy-{case}.png")
        figure(case, sw, rows, png)
        lines += [f"## {case}", "", sw.get("about", "").strip(), "",
                  f"Error: {rows[0]['error_kind']} (reference: {sw['reference']}).", "",
                  f"![{case}](img/accuracy-{case}.png)", "",
                  "| knob | value | error | wall time [s] | solve [s] | check |", "| --- | --- | --- | --- | --- | --- |"]
        for r in rows:
            mark = " (as shipped)" if r["default"] else ""
            lines.append(f"| {r['knob']} | {r['value']}{mark} | {r['error']:.3g} | {r['wall_s']:.3g} | "
                         f"{r['solve_s']:.3g} | {'pass' if r['passed'] else 'fails'} |")
        lines += ["", advice(sw, rows), ""]
        notes = sw.get("notes", "").strip()
        if notes:
            lines += [notes, ""]
    with open(a.page + ".tmp", "w") as f:
        f.write("\n".join(lines).rstrip() + "\n")
    os.replace(a.page + ".tmp", a.page)
    print(f"accuracy: wrote {a.page}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="each knob's quick values only (CI)")
    ap.add_argument("--cases", default="", help="comma-separated cases (default: every case with a sweep.toml)")
    ap.add_argument("--threads", default="")
    ap.add_argument("--backend", default="cpu")
    ap.add_argument("--out", default=os.path.join(ROOT, "build", "accuracy"))
    ap.add_argument("--page", default="", help="default: docs/accuracy.md, or OUT/accuracy.md with --quick")
    ap.add_argument("--page-only", action="store_true", help="redraw the page from the tables under OUT, no runs")
    a = ap.parse_args()
    a.out = os.path.abspath(a.out)
    a.page = os.path.abspath(a.page or (os.path.join(a.out, "accuracy.md") if a.quick else
                                        os.path.join(ROOT, "docs", "accuracy.md")))
    cpu = platform.processor() or platform.machine()
    a.device = (f"{a.backend.upper()} ({os.cpu_count()} cores, {cpu}), {a.threads or 'all'} threads" if a.backend == "cpu"
                else a.backend)
    cases = [c for c in (a.cases.split(",") if a.cases else sorted(os.listdir(HERE)))
             if os.path.exists(os.path.join(HERE, c, "sweep.toml"))]
    if a.quick:
        cases = [c for c in cases if any(k.get("quick") for k in load_sweep(c)["knob"])]
    if not cases:
        die("no case with a sweep.toml" + (" and quick values" if a.quick else ""))
    os.makedirs(a.out, exist_ok=True)
    for c in cases if not a.page_only else []:
        sweep_case(c, a)
    # The page: every case with a sweep and a table under OUT (this run's and earlier runs' with --cases).
    results = {}
    for c in sorted(os.listdir(HERE)):
        path = os.path.join(a.out, f"{c}.csv")
        if os.path.exists(os.path.join(HERE, c, "sweep.toml")) and os.path.exists(path) and (not a.quick or c in cases):
            results[c] = (load_sweep(c), read_rows(path))
    page(results, a)


def read_rows(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for k in ("error", "wall_s", "solve_s"):
            r[k] = float(r[k])
        for k in ("default", "passed"):
            r[k] = int(r[k])
    return rows


if __name__ == "__main__":
    main()
