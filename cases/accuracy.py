#!/usr/bin/env python3
"""make accuracy: what accuracy costs in time, per case and per knob.

Every case folder with a `sweep.toml` names its runner and its knobs (a folder may hold more sweeps,
`sweep-NAME.toml`, drawn as the case `FOLDER-NAME`). Each knob value is one run of the
case with that one scene key changed (`hfdem-mesh --set`, or the runner's mesh-size flag), measured by the
case's own reference through the runner's `--metrics` JSON: error and wall time (mesh + solve + post).
Writes OUT/NAME.csv per case, then the page (docs/accuracy.md) with one error-against-time figure per
case (docs/img/accuracy-NAME.png), a table and one sentence of advice. `--quick` runs each knob's
`quick` values only and writes the page under OUT (CI exercises the machinery with it).

A sweep's keys: `command` (the runner, with {py} {root} {case} {threads} {size} {backend}), `reference`,
`[[knob]]` (`key`, `values`, `default`, optional `label`, `quick`); optional `about`, `notes`, `scene`,
`size_key` and `size_in_command` (the mesh size travels in the command), `reference_run` (the error is
against that run of ours), `remote` (the runner checks given results: --prepare / --collect), `peer`,
`error_floor` (errors below it, a 0, drawn on it) and `compare_times = false` (times taken beside other
work: no advice drawn from them).
"""
import argparse
import csv
import datetime
import json
import os
import platform
import re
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


def sweeps():
    """Every sweep: its name (the folder's for sweep.toml, FOLDER-NAME for sweep-NAME.toml) -> (folder, file)."""
    found = {}
    for d in sorted(os.listdir(HERE)):
        if os.path.isdir(os.path.join(HERE, d)):
            for f in sorted(os.listdir(os.path.join(HERE, d))):
                m = re.fullmatch(r"sweep(-[a-z0-9-]+)?\.toml", f)
                if m:
                    found[d + (m.group(1) or "")] = (d, os.path.join(HERE, d, f))
    return dict(sorted(found.items()))


SWEEPS = sweeps()


def case_folder(case):
    return SWEEPS[case][0]


def load_sweep(case):
    path = SWEEPS[case][1]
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
    subst = {"py": PY, "root": ROOT, "case": os.path.join(HERE, case_folder(case)),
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


def plan(case, sw, quick):
    """The runs of a case's sweep: (knob name, value, scene sets, size, threads, shipped?, tag)."""
    size_key = sw.get("size_key", "mesh.size")
    for k in sw["knob"]:
        for v in (k.get("quick", []) if quick else k["values"]):
            keys = k["key"] if isinstance(k["key"], list) else [k["key"]]
            # "threads" is the solver's, not a scene key; the size may travel in the runner's command.
            sets = [] if keys == ["threads"] or (keys == [size_key] and sw.get("size_in_command")) else \
                [(key, v) for key in keys]
            size = v if k["key"] == size_key else default_size(sw)
            name = knob_name(k)
            shipped = v == k["default"]
            tag = "default" if shipped else f"{name.replace('[', '').replace(']', '').replace(' ', '_')}={fmt(v)}"
            yield name, v, sets if not shipped else [], size, v if keys == ["threads"] else None, shipped, tag


def table_path(out, case, backend):
    return os.path.join(out, f"{case}.csv" if backend == "cpu" else f"{case}-{backend}.csv")


def write_table(path, rows):
    keys = ["case", "knob", "value", "default", "error", "error_kind", "wall_s", "solve_s", "passed", "device"]
    with open(path + ".tmp", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: (("%.6g" % r[k]) if isinstance(r[k], float) else r[k]) for k in keys})
    os.replace(path + ".tmp", path)


def row(case, name, v, shipped, m, device):
    return {"case": case, "knob": name, "value": fmt(v), "default": int(shipped), "error": m["error"],
            "error_kind": m["error_kind"], "wall_s": m["wall_s"], "solve_s": m.get("solve_s", float("nan")),
            "passed": int(bool(m.get("passed"))), "device": device}


def sweep_case(case, a):
    sw = load_sweep(case)
    out = os.path.join(a.out, case if a.backend == "cpu" else f"{case}-{a.backend}")
    ref_extra = []
    if "reference_run" in sw:  # the error is against our own finest run
        rr = sw["reference_run"]
        d = os.path.join(out, "reference")
        print(f"accuracy: {case}: reference run ({rr.get('label', '')})", flush=True)
        run_one(case, sw, list(rr.get("set", {}).items()), rr.get("size", default_size(sw)), d, a, need_error=False)
        ref_extra = ["--reference-lines", d]
    rows, seen = [], {}
    path = table_path(a.out, case, a.backend)
    only = [k for k in a.knobs.split(",") if k] if a.knobs else []
    if only:  # rerun these knobs only: keep the table's other rows, and its shipped run
        if not os.path.exists(path):
            die(f"{case}: --knobs needs an earlier table {path}")
        kept = read_rows(path)
        names = {knob_name(k) for k in sw["knob"]}
        for k in only:
            if k not in names:
                die(f"{case}: --knobs: no knob {k!r} (knobs: {', '.join(sorted(names))})")
        shipped_row = next((r for r in kept if r["default"]), None)
        if shipped_row:
            seen["default"] = ({"error": shipped_row["error"], "error_kind": shipped_row["error_kind"],
                                "wall_s": shipped_row["wall_s"], "solve_s": shipped_row["solve_s"],
                                "passed": shipped_row["passed"]}, shipped_row["wall_s"])
    for name, v, sets, size, threads, shipped, tag in plan(case, sw, a.quick):
        if only and name not in only:
            old = [r for r in kept if r["knob"] == name and r["value"] == fmt(v)]
            if old:
                rows.append(old[0])
                continue
        if tag not in seen:  # every knob's default is the same run
            print(f"accuracy: {case}: {name} = {fmt(v)}", flush=True)
            seen[tag] = run_one(case, sw, sets, size, os.path.join(out, tag), a, ref_extra, threads=threads)
        rows.append(row(case, name, v, shipped, seen[tag][0], a.device))
    write_table(path, rows)
    return sw, rows


def remote_key(case, tag):
    """A file name of letters, digits, '.', '_' and '-' only."""
    return re.sub(r"[^A-Za-z0-9._-]", "-", f"{case}.{tag}".replace("+", ""))


def remote_cases(cases):
    """Cases whose runner checks given results (sweep.toml `remote = true`): solvable on another machine."""
    return [c for c in cases if load_sweep(c).get("remote")]


def prepare_remote(cases, a, folder):
    """Meshes every run of the remote cases into FOLDER and writes FOLDER/solve.sh, which solves them with
    `--backend cuda` on a machine with a GPU but no Python ($OUT: where the results and times go)."""
    os.makedirs(folder, exist_ok=True)
    manifest, lines = {}, ["#!/usr/bin/env bash", "# Made by cases/accuracy.py --prepare: solve each model, "
                           "time it (cases/accuracy.py --collect reads the times).",
                           'cd "$(dirname "$0")"; OUT=${OUT:-out}; BIN=${BIN:-.}; W=$(mktemp -d); mkdir -p "$OUT"',
                           'nvidia-smi -L | head -1 > "$OUT/device.txt"']
    for case in remote_cases(cases):
        sw = load_sweep(case)
        scene = os.path.join(HERE, case_folder(case), sw.get("scene", "scene.toml"))
        only = [k for k in a.knobs.split(",") if k]
        for name, v, sets, size, threads, shipped, tag in plan(case, sw, a.quick):
            key = remote_key(case, tag)
            if threads is not None or key in manifest or (only and name not in only and not shipped):
                continue
            model = os.path.join(folder, f"{key}.h5")
            cmd = [os.path.join(ROOT, "build", "bin", "hfdem-mesh"), scene, "-o", model, "--quiet"]
            cmd += [x for k, val in sets for x in ("--set", f"{k}={fmt(val)}")]
            t0 = time.perf_counter()
            r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            if r.returncode:
                die(f"{case}: {name} = {fmt(v)}: hfdem-mesh failed: {r.stdout.strip()}")
            manifest[key] = {"case": case, "tag": tag, "mesh_s": time.perf_counter() - t0}
            lines += [f't0=$(date +%s%N); $BIN/hfdem-solve {key}.h5 -o "$W/{key}.h5" --backend ${{BACKEND:-cuda}} '
                      f'--no-progress --fields aperture,damage,fracture_pressure >> "$OUT/solve.log" 2>&1; rc=$?; '
                      f'mv "$W/{key}.h5" "$OUT/" 2>/dev/null',
                      f'echo "{key} $rc $(( ($(date +%s%N) - t0) / 1000000 ))" | tee -a "$OUT/times.txt"']
    if not manifest:
        die("no remote case among " + ",".join(cases) + " (sweep.toml: remote = true)")
    with open(os.path.join(folder, "manifest.json"), "w") as f:
        json.dump(manifest, f, indent=1)
    with open(os.path.join(folder, "solve.sh"), "w") as f:
        f.write("\n".join(lines) + "\n")
    os.chmod(os.path.join(folder, "solve.sh"), 0o755)
    print(f"accuracy: {len(manifest)} models and solve.sh in {folder}")


def collect_remote(cases, a, folder, results):
    """Checks the results of solve.sh (in RESULTS) with each case's runner; writes OUT/CASE-cuda.csv."""
    with open(os.path.join(folder, "manifest.json")) as f:
        manifest = json.load(f)
    with open(os.path.join(results, "device.txt")) as f:
        device = f.read().strip().split(" (UUID")[0].split(": ", 1)[-1] + " (cuda; mesh and post on this machine)"
    times = {}
    with open(os.path.join(results, "times.txt")) as f:
        for line in f:
            key, rc, ms = line.split()
            times[key] = (int(rc), int(ms))
    for case in remote_cases(cases):
        sw = load_sweep(case)
        rows, seen = [], {}
        path = table_path(a.out, case, "cuda")
        kept = read_rows(path) if os.path.exists(path) else []  # rows of knobs this folder did not solve
        for name, v, sets, size, threads, shipped, tag in plan(case, sw, a.quick):
            key = remote_key(case, tag)
            if threads is not None:
                continue
            if key not in manifest:
                rows += [r for r in kept if r["knob"] == name and r["value"] == fmt(v)][:1]
                continue
            if key not in seen:
                res = os.path.join(results, f"{key}.h5")
                if key not in times:
                    die(f"{key}: no time in {results}/times.txt (was it solved?)")
                rc, ms = times[key]
                if rc:
                    die(f"{key}: the solve failed there (exit {rc}): see {results}/solve.log")
                m, wall = run_one(case, sw, sets, size, os.path.join(a.out, f"{case}-cuda", tag), a,
                                  ["--results", res], need_error=False)
                m["solve_s"] = ms / 1000
                m["wall_s"] = manifest[key]["mesh_s"] + ms / 1000 + wall  # mesh here + solve there + check here
                seen[key] = m
            rows.append(row(case, name, v, shipped, seen[key], device))
        write_table(path, rows)
        print(f"accuracy: {case}: {len(rows)} GPU rows -> {path}")


def is_gpu(r):
    return "cuda" in r["device"].lower()


def gpu(rows):
    return any(is_gpu(r) for r in rows)


def figure(case, sw, rows, png):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    lo = float(sw.get("error_floor", 1e-12))  # errors below it (a 0) drawn on it
    for on_gpu, style in ((False, "o-"), (True, "D--")):
        for i, k in enumerate(sw["knob"]):
            pts = [r for r in rows if r["knob"] == knob_name(k) and is_gpu(r) == on_gpu]
            if not pts:
                continue
            ax.loglog([r["wall_s"] for r in pts], [max(r["error"], lo) for r in pts], style, color=f"C{i}",
                      label=knob_name(k) + (" (GPU)" if on_gpu else ""), mfc="none" if on_gpu else None)
            for r in pts:
                ax.annotate(r["value"], (r["wall_s"], max(r["error"], lo)), textcoords="offset points",
                            xytext=(4, 3), fontsize=7, color=f"C{i}")
        d = [r for r in rows if r["default"] and is_gpu(r) == on_gpu]
        if d:
            ax.loglog([d[0]["wall_s"]], [max(d[0]["error"], lo)], "k*", ms=14, zorder=5, mfc="none" if on_gpu else None,
                      label="as the case ships" + (" (GPU)" if on_gpu else ""))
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
    ax.set_ylabel("error" + (f" (below {lo:g}: drawn at {lo:g})" if "error_floor" in sw else ""))
    import textwrap
    ax.set_title("\n".join(textwrap.wrap(f"{case}: error against {sw['reference']}", 70)), fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(png + ".tmp.png", dpi=110)
    os.replace(png + ".tmp.png", png)
    plt.close(fig)


def advice(sw, rows):
    if sw.get("compare_times") is False:  # the sweep's times were taken beside other work (its notes say)
        return advice_on([r for r in rows if r["default"] and not is_gpu(r)])
    text = advice_on([r for r in rows if not is_gpu(r)])
    g = [r for r in rows if is_gpu(r) and r["default"]]
    c = [r for r in rows if not is_gpu(r) and r["default"]]
    if g and c:
        text += (f" On the GPU ({g[0]['device'].split(' (')[0]}) as shipped: {g[0]['error']:.3g} in {g[0]['wall_s']:.3g} s "
                 f"({c[0]['wall_s'] / g[0]['wall_s']:.2g}× faster than the CPU row).")
    return text


def advice_on(rows):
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
             "`sweep.toml` (or `sweep-NAME.toml`: the section FOLDER-NAME) lists its knobs; every point is one run of the case with that one scene key changed "
             "and everything else as the case ships it (its scene, and hfdem's defaults for the keys the scene "
             "leaves unset), timed over the whole pipeline (`hfdem-mesh` + `hfdem-solve` + `hfdem-post`). The "
             "star is the run with every knob as shipped. The last column is the case's own check on that one "
             "run (for a flow case, with its one mesh as the finest). "
             "Raw numbers: [accuracy/CASE.csv](accuracy/)." + (" QUICK=1: each knob's quick values only." if a.quick else ""),
             ""]
    data_dir = os.path.join(os.path.dirname(a.page), "accuracy")
    os.makedirs(data_dir, exist_ok=True)
    for case, (sw, rows) in results.items():
        for b in ("cpu", "cuda"):
            src = table_path(a.out, case, b)
            if os.path.exists(src):
                dst = os.path.join(data_dir, os.path.basename(src))
                with open(src) as f, open(dst + ".tmp", "w") as g:
                    g.write(f.read())
                os.replace(dst + ".tmp", dst)
        png = os.path.join(img_dir, f"accuracy-{case}.png")
        figure(case, sw, rows, png)
        lines += [f"## {case}", "", sw.get("about", "").strip(), "",
                  f"Error: {rows[0]['error_kind']} (reference: {sw['reference']}).", "",
                  f"![{case}](img/accuracy-{case}.png)", "",
                  "| knob | value | error | wall time [s] | solve [s] | check |" + (" device |" if gpu(rows) else ""),
                  "| --- | --- | --- | --- | --- | --- |" + (" --- |" if gpu(rows) else "")]
        for r in rows:
            mark = " (as shipped)" if r["default"] else ""
            lines.append(f"| {r['knob']} | {r['value']}{mark} | {r['error']:.3g} | {r['wall_s']:.3g} | "
                         f"{r['solve_s']:.3g} | {'pass' if r['passed'] else 'fails'} |" +
                         (f" {r['device']} |" if gpu(rows) else ""))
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
    ap.add_argument("--knobs", default="", help="comma-separated knob names (labels): run only these, keep the "
                    "table's other rows and its shipped run")
    ap.add_argument("--prepare", default="", help="mesh the remote cases' runs into DIR with a solve.sh for a GPU "
                    "machine without Python")
    ap.add_argument("--collect", default="", help="DIR of --prepare: check the results in --results-dir, write "
                    "OUT/CASE-cuda.csv, redraw the page")
    ap.add_argument("--results-dir", default="", help="with --collect: where solve.sh put its $OUT")
    a = ap.parse_args()
    a.out = os.path.abspath(a.out)
    a.page = os.path.abspath(a.page or (os.path.join(a.out, "accuracy.md") if a.quick else
                                        os.path.join(ROOT, "docs", "accuracy.md")))
    cpu = platform.processor() or platform.machine()
    a.device = (f"{a.backend.upper()} ({os.cpu_count()} cores, {cpu}), {a.threads or 'all'} threads" if a.backend == "cpu"
                else a.backend)
    for c in (a.cases.split(",") if a.cases else []):
        if c not in SWEEPS:
            die(f"--cases: no sweep {c!r} (sweeps: {', '.join(SWEEPS)})")
    cases = a.cases.split(",") if a.cases else list(SWEEPS)
    if a.quick:
        cases = [c for c in cases if any(k.get("quick") for k in load_sweep(c)["knob"])]
    if not cases:
        die("no case with a sweep.toml" + (" and quick values" if a.quick else ""))
    os.makedirs(a.out, exist_ok=True)
    if a.prepare:
        return prepare_remote(cases, a, os.path.abspath(a.prepare))
    if a.collect:
        collect_remote(cases, a, os.path.abspath(a.collect), os.path.abspath(a.results_dir or a.collect))
    for c in cases if not (a.page_only or a.collect) else []:
        sweep_case(c, a)
    # The page: every case with a sweep and a table under OUT (this run's and earlier runs' with --cases).
    results = {}
    for c in SWEEPS:
        paths = [p for p in (table_path(a.out, c, b) for b in ("cpu", "cuda")) if os.path.exists(p)]
        if paths and (not a.quick or c in cases):
            results[c] = (load_sweep(c), [r for p in paths for r in read_rows(p)])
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
