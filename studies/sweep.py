#!/usr/bin/python3
"""Parameter sweeps over hfdem scenes: one folder per row of a params table (docs/studies.md).

  sweep.py run     --params P.csv --scene S.toml [--study T.toml] --out DIR [--slurm] [...]
                   prepare, run every row with Snakemake (studies/Snakefile), then gather
  sweep.py prepare --params P.csv --scene S.toml [--study T.toml] --out DIR
                   check the table, write DIR/rows.json and DIR/rows/ID/params.json
  sweep.py step mesh|solve|post --out DIR --row ID     one step of one row (the Snakefile's rules)
  sweep.py task    --out DIR [--index N]   a whole row, skipping steps that are up to date
                   (studies/sweep-array.sbatch: N = SLURM_ARRAY_TASK_ID)
  sweep.py array   --params ... --out DIR [...]   prepare, sbatch --array the rows and a gather job
  sweep.py gather  --out DIR          DIR/summary.csv and DIR/summary.png from the rows' records

Every file is written as PATH.tmp and renamed. Exit status: 0 when every row finished, 1 when a row
failed or is missing (the summary is written either way), 2 on a bad table, scene or study.
"""
import argparse
import csv
import json
import os
import re
import shlex
import shutil
import socket
import subprocess
import sys
import time
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
PY = "/usr/bin/python3"
ID_COLUMN = "id"
ID_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]*$")
KEY_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\[[0-9]+\])?(\.[A-Za-z_][A-Za-z0-9_]*(\[[0-9]+\])?)*$")
MEASURE_KINDS = ("probe", "line", "summary", "table")
MEASURE_KEYS = ("name", "probe", "line", "summary", "table", "field", "column", "reduce", "time", "samples")
TABLES = ("fractures", "loads", "quasi-static")
REDUCE = ("last", "first", "min", "max", "mean")
INTERRUPTED = 130


class SweepError(Exception):
    """A bad table, scene or study: one line, exit status 2."""


# ---------------------------------------------------------------- files

def write_atomic(path, text):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def write_json(path, obj):
    write_atomic(path, json.dumps(obj, indent=1) + "\n")


def write_if_changed(path, text):
    """Keeps the file (and its mtime) when its text is the same: an unchanged row is not rerun."""
    try:
        with open(path) as f:
            if f.read() == text:
                return False
    except FileNotFoundError:
        pass
    write_atomic(path, text)
    return True


def read_json(path, default=None):
    try:
        with open(path) as f:
            return json.load(f)
    except (FileNotFoundError, json.JSONDecodeError):
        return default


def row_dir(out, rid):
    return os.path.join(out, "rows", rid)


# ---------------------------------------------------------------- params table and study

def read_params(path):
    """The params table: a header of scene keys (and `id`), one row per run. Returns (keys, rows)."""
    if not os.path.isfile(path):
        raise SweepError(f"{path}: no such params table")
    with open(path, newline="") as f:
        lines = list(enumerate(csv.reader(f), start=1))
    lines = [(n, [c.strip() for c in r]) for n, r in lines
             if r and any(c.strip() for c in r) and not r[0].lstrip().startswith("#")]
    if not lines:
        raise SweepError(f"{path}: empty params table (a header of scene keys, then one line per run)")
    hline, header = lines[0]
    if len(set(header)) != len(header):
        dup = sorted({h for h in header if header.count(h) > 1})
        raise SweepError(f"{path}:{hline}: column '{dup[0]}' appears twice")
    for h in header:
        if h != ID_COLUMN and not KEY_RE.match(h):
            raise SweepError(f"{path}:{hline}: column '{h}' is not a scene key (section.key or fracture[0].key)")
    keys = [h for h in header if h != ID_COLUMN]
    if not keys:
        raise SweepError(f"{path}:{hline}: no scene-key column (only '{ID_COLUMN}')")
    rows, seen = [], {}
    for n, cells in lines[1:]:
        if len(cells) != len(header):
            raise SweepError(f"{path}:{n}: {len(cells)} fields, the header (line {hline}) has {len(header)}")
        rec = dict(zip(header, cells))
        rid = rec.pop(ID_COLUMN, "") or f"row{len(rows) + 1:03d}"
        if not ID_RE.match(rid):
            raise SweepError(f"{path}:{n}: id '{rid}' may hold only letters, digits, '.', '_', '-'")
        if rid in seen:
            raise SweepError(f"{path}:{n}: id '{rid}' already used on line {seen[rid]}")
        for k, v in rec.items():
            if v == "":
                raise SweepError(f"{path}:{n}: empty value for '{k}'")
        seen[rid] = n
        rows.append({"id": rid, "line": n, "params": rec})
    if not rows:
        raise SweepError(f"{path}: no rows under the header")
    return keys, rows


def read_study(path, copied=False):
    """study.toml: name, [[measure]] entries, an optional hook and [plot]. None: no measures.
    COPIED: the sweep folder's copy, whose hook is study/hook.py beside it."""
    if path is None:
        return {"measure": [], "plot": {}}
    try:
        with open(path, "rb") as f:
            s = tomllib.load(f)
    except FileNotFoundError:
        raise SweepError(f"{path}: no such study file")
    except tomllib.TOMLDecodeError as e:
        raise SweepError(f"{path}: {e}")
    known = {"name", "about", "measure", "hook", "plot"}
    for k in s:
        if k not in known:
            raise SweepError(f"{path}: unknown key '{k}' (known: {', '.join(sorted(known))})")
    names = set()
    for i, m in enumerate(s.setdefault("measure", [])):
        where = f"{path}: measure[{i}]"
        name = m.get("name")
        if not name or not ID_RE.match(name):
            raise SweepError(f"{where}: needs a name of letters, digits, '.', '_', '-'")
        if name in names:
            raise SweepError(f"{where}: name '{name}' used twice")
        names.add(name)
        for k in m:
            if k not in MEASURE_KEYS:
                raise SweepError(f"{where} ({name}): unknown key '{k}' (known: {', '.join(MEASURE_KEYS)}; "
                                 f"top-level keys such as hook go before the first [[measure]])")
        kinds = [k for k in MEASURE_KINDS if k in m]
        if len(kinds) != 1:
            raise SweepError(f"{where} ({name}): give exactly one of {', '.join(MEASURE_KINDS)}")
        kind = kinds[0]
        if kind in ("probe", "line") and "field" not in m:
            raise SweepError(f"{where} ({name}): {kind} needs field = \"pore_pressure\" (or another field)")
        if kind == "probe" and not (isinstance(m["probe"], list) and len(m["probe"]) == 2):
            raise SweepError(f"{where} ({name}): probe = [x, y]")
        if kind == "line":
            ln = m["line"]
            if not (isinstance(ln, list) and len(ln) == 2 and all(isinstance(p, list) and len(p) == 2 for p in ln)):
                raise SweepError(f"{where} ({name}): line = [[x0, y0], [x1, y1]]")
        if kind == "table":
            if m["table"] not in TABLES or "column" not in m:
                raise SweepError(f"{where} ({name}): table = one of {', '.join(TABLES)}, with column = \"...\"")
        red = m.get("reduce", "mean" if kind == "line" else "last")
        if red not in REDUCE:
            raise SweepError(f"{where} ({name}): reduce = one of {', '.join(REDUCE)}")
        m["reduce"] = red
    hook = s.get("hook")
    if hook is not None:
        hp = os.path.join(os.path.dirname(path), "hook.py" if copied else hook)
        if not os.path.isfile(hp):
            raise SweepError(f"{path}: hook '{hook}' not found next to the study file")
        s["hook_path"] = os.path.abspath(hp)
    s.setdefault("plot", {})
    return s


def read_out_study(out):
    f = os.path.join(out, "study", "study.toml")
    return read_study(f if os.path.exists(f) and os.path.getsize(f) else None, copied=True)


def find_study(params, scene, study):
    if study:
        return study
    for d in (os.path.dirname(os.path.abspath(params)), os.path.dirname(os.path.abspath(scene))):
        p = os.path.join(d, "study.toml")
        if os.path.isfile(p):
            return p
    return None


def prepare(a):
    """Checks the inputs and lays out OUT; returns the row ids."""
    keys, rows = read_params(a.params)
    if not os.path.isfile(a.scene):
        raise SweepError(f"{a.scene}: no such scene")
    study_path = find_study(a.params, a.scene, a.study)
    study = read_study(study_path)
    out = a.out
    os.makedirs(os.path.join(out, "rows"), exist_ok=True)
    os.makedirs(os.path.join(out, "study"), exist_ok=True)
    with open(a.scene) as f:
        write_if_changed(os.path.join(out, "scene.toml"), f.read())
    study_text = ""
    if study_path:
        with open(study_path) as f:
            study_text = f.read()
    write_if_changed(os.path.join(out, "study", "study.toml"), study_text)
    hook_text = ""
    if "hook_path" in study:
        with open(study["hook_path"]) as f:
            hook_text = f.read()
    write_if_changed(os.path.join(out, "study", "hook.py"), hook_text)
    for r in rows:
        d = row_dir(out, r["id"])
        os.makedirs(d, exist_ok=True)
        write_if_changed(os.path.join(d, "params.json"), json.dumps(r["params"], indent=1) + "\n")
    bin_dir = os.path.abspath(a.bin)
    for tool in ("hfdem-mesh", "hfdem-solve", "hfdem-post"):
        if not os.access(os.path.join(bin_dir, tool), os.X_OK):
            raise SweepError(f"{bin_dir}/{tool}: not built (make build)")
    conf = {"params": os.path.abspath(a.params), "scene": os.path.abspath(a.scene),
            "study": os.path.abspath(study_path) if study_path else "", "keys": keys,
            "ids": [r["id"] for r in rows], "bin": bin_dir, "sweep": os.path.abspath(__file__),
            "backend": a.backend, "threads": a.threads, "signal_s": a.signal_s}
    write_json(os.path.join(out, "rows.json"), conf)
    # For studies/sweep-array.sbatch, which runs from Slurm's spool and finds this file through OUT.
    write_atomic(os.path.join(out, "sweep.conf"), f"SWEEP={shlex.quote(os.path.abspath(__file__))}\n")
    return conf


# ---------------------------------------------------------------- one row's steps

def error_line(text, tool):
    """The tool's one error line (the last `...: error:` line), else its last non-empty line."""
    lines = [l.strip() for l in text.splitlines() if l.strip()]
    errs = [l for l in lines if ": error:" in l]
    if errs:
        return errs[-1]
    return lines[-1] if lines else f"{tool} gave no message"


def run_tool(argv, log, csv_out=False):
    """Runs a tool, its messages into LOG (appended) and onto our stderr; returns (rc, text, wall). text is
    stdout and stderr together, or with csv_out the CSV on stdout (stderr on failure), kept apart."""
    t0 = time.monotonic()
    p = subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE if csv_out else subprocess.STDOUT,
                       text=True)
    wall = time.monotonic() - t0
    msgs = p.stderr if csv_out else p.stdout
    with open(log, "a") as f:
        f.write("$ " + shlex.join(argv) + "\n" + msgs)
    sys.stderr.write(msgs)
    if csv_out:
        return p.returncode, p.stdout if p.returncode == 0 else p.stderr, wall
    return p.returncode, p.stdout, wall


class StepFailed(Exception):
    def __init__(self, rc, step, line):
        super().__init__(line)
        self.rc, self.step, self.line = rc, step, line


def fail(d, step, rc, line):
    write_json(os.path.join(d, "failed.json"), {"step": step, "rc": rc, "error": line,
                                                "host": socket.gethostname(), "slurm_job": slurm_job()})
    raise StepFailed(rc, step, line)


def slurm_job():
    if os.environ.get("SLURM_ARRAY_JOB_ID"):
        return f"{os.environ['SLURM_ARRAY_JOB_ID']}_{os.environ.get('SLURM_ARRAY_TASK_ID', '')}"
    return os.environ.get("SLURM_JOB_ID", "")


def step_mesh(out, conf, rid):
    d = row_dir(out, rid)
    params = read_json(os.path.join(d, "params.json"))
    if params is None:
        raise SweepError(f"{d}/params.json: missing (run `sweep.py prepare` first)")
    # A new model invalidates everything after it, a half-run solve included.
    # (A half-run solve in rows/ID/solve/ stays: step_solve continues it only if it ran these inputs.)
    for f in ("failed.json", "results.h5", "row.json", "solve.json"):
        if os.path.exists(os.path.join(d, f)):
            os.remove(os.path.join(d, f))
    argv = [os.path.join(conf["bin"], "hfdem-mesh"), os.path.join(out, "scene.toml"),
            "-o", os.path.join(d, "model.h5"), "--quiet"]
    for k, v in params.items():
        argv += ["--set", f"{k}={v}"]
    rc, text, wall = run_tool(argv, os.path.join(d, "mesh.log"))
    if rc != 0:
        fail(d, "mesh", rc, error_line(text, "hfdem-mesh"))
    write_json(os.path.join(d, "mesh.json"), {"wall_s": wall})


def h5_summary(path):
    import h5py
    with h5py.File(path, "r") as f:
        if "summary" not in f:
            return {}
        out = {}
        for k, v in f["summary"].attrs.items():
            if isinstance(v, bytes):
                v = v.decode()
            elif hasattr(v, "item"):
                v = v.item()
            out[k] = v
        return out


def device_name(backend):
    if backend == "cuda":
        try:
            q = ["nvidia-smi", "--query-gpu=name", "--format=csv,noheader"]
            vis = os.environ.get("CUDA_VISIBLE_DEVICES")
            if vis:
                q += ["-i", vis.split(",")[0]]
            name = subprocess.run(q, capture_output=True, text=True, timeout=20).stdout.strip().splitlines()
            if name:
                return name[0]
        except (OSError, subprocess.SubprocessError):
            pass
        return "GPU " + os.environ.get("CUDA_VISIBLE_DEVICES", "?")
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "cpu"


def step_solve(out, conf, rid):
    """Solves into rows/ID/solve/, continuing an interrupted attempt with --restart; renames the
    results to rows/ID/results.h5 when the run ends. Exit 130 when interrupted (time limit)."""
    d = row_dir(out, rid)
    sd = os.path.join(d, "solve")
    os.makedirs(sd, exist_ok=True)
    part = os.path.join(sd, "results.h5")
    rec = read_json(os.path.join(sd, "attempts.json"), {"attempts": 0, "wall_s": 0.0})
    solve = os.path.join(conf["bin"], "hfdem-solve")
    common = ["--backend", conf["backend"], "--no-progress"]
    if conf.get("threads"):
        common += ["--threads", str(conf["threads"])]
    restart = None
    inputs = ""
    for f in (os.path.join(d, "params.json"), os.path.join(out, "scene.toml")):
        with open(f) as fh:
            inputs += fh.read()
    stamp = os.path.join(sd, "inputs.txt")
    same = os.path.exists(stamp) and open(stamp).read() == inputs
    if not same:  # a half-run solve of other parameters (or none): start afresh
        shutil.rmtree(sd, ignore_errors=True)
        os.makedirs(sd)
        write_atomic(stamp, inputs)
        rec = {"attempts": 0, "wall_s": 0.0}
    if os.path.exists(part) and h5_summary(part).get("status") == "interrupted":
        restart = part
    elif os.path.exists(part + ".tmp"):
        restart = part + ".tmp"  # a killed run, flushed at its last output
    if restart:
        argv = [solve, "--restart", restart, "-o", part] + common
    else:
        for f in (part, part + ".tmp"):
            if os.path.exists(f):
                os.remove(f)
        argv = [solve, os.path.join(d, "model.h5"), "-o", part] + common
    # Under Slurm the solver is its own job step, so that a time limit reaches it as SIGTERM
    # signal_s seconds before the end: it finalizes its outputs and the next attempt restarts.
    if os.environ.get("SLURM_JOB_ID") and shutil.which("srun") and conf.get("signal_s", 0) > 0:
        srun = ["srun", "-n1", f"--signal=TERM@{conf['signal_s']}", "--kill-on-bad-exit=0",
                f"--job-name=hfdem-solve-{rid}"]
        if os.environ.get("SLURM_STEP_ID") not in (None, "", "4294967294", "4294967290"):
            srun.append("--overlap")  # already inside a step (Snakemake's job step): share its CPUs
        argv = srun + argv
    rc, text, wall = run_watched(argv, os.path.join(d, "solve.log"), conf.get("signal_s", 0))
    rec["attempts"] += 1
    rec["wall_s"] += wall
    rec.setdefault("restarts", 0)
    if restart:
        rec["restarts"] += 1
    write_json(os.path.join(sd, "attempts.json"), rec)
    if rc == INTERRUPTED:
        sys.stderr.write(f"sweep: row {rid}: solver interrupted (time limit); the next attempt continues "
                         f"with --restart\n")
        raise StepFailed(rc, "solve", "interrupted")
    if rc != 0:
        fail(d, "solve", rc, error_line(text, "hfdem-solve"))
    summ = h5_summary(part)
    backend = summ.get("backend", conf["backend"])
    write_json(os.path.join(d, "solve.json"), {
        "wall_s": rec["wall_s"], "attempts": rec["attempts"], "restarts": rec["restarts"],
        "solve_status": summ.get("status", ""), "backend": backend, "device": device_name(backend),
        "host": socket.gethostname(), "threads": conf.get("threads") or 0, "slurm_job": slurm_job(),
        "solver_wall_s": summ.get("wall_total", "")})
    os.replace(part, os.path.join(d, "results.h5"))
    shutil.rmtree(sd, ignore_errors=True)


def slurm_time_left():
    """Seconds left to this Slurm job (squeue %L), None when unlimited or not in a job."""
    job = os.environ.get("SLURM_JOB_ID")
    if not job or not shutil.which("squeue"):
        return None
    try:
        left = subprocess.run(["squeue", "-h", "-j", job, "-o", "%L"], capture_output=True, text=True,
                              timeout=30).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    m = re.match(r"^(?:(\d+)-)?(?:(\d+):)?(\d+):(\d+)$", left)
    if not m:
        return None
    d, h, mi, se = (int(x) if x else 0 for x in m.groups())
    return ((d * 24 + h) * 60 + mi) * 60 + se


def run_watched(argv, log, signal_s):
    """run_tool for the solver: SIGTERM to it signal_s seconds before the Slurm job's time limit (at
    half the time left when that is shorter), and any SIGTERM this process gets (scancel, sbatch
    --signal) passed on, so that it stops at its next step with its outputs finalized (exit 130)."""
    import signal
    import threading
    t0 = time.monotonic()
    with open(log, "a") as f:
        f.write("$ " + shlex.join(argv) + "\n")
        f.flush()
        p = subprocess.Popen(argv, stdout=f, stderr=subprocess.STDOUT)
    def stop(*_):
        if p.poll() is not None:
            return
        if argv[0] == "srun":
            # srun cancels its step on SIGTERM; scancel -s only signals the step's tasks
            name = next(a for a in argv if a.startswith("--job-name=")).split("=", 1)[1]
            job = os.environ["SLURM_JOB_ID"]
            steps = subprocess.run(["squeue", "-h", "-s", "-j", job, "-o", "%i %j"], capture_output=True,
                                   text=True).stdout.split("\n")
            ids = [l.split()[0] for l in steps if l.split()[1:] == [name]]
            if ids:
                subprocess.run(["scancel", "-s", "TERM", ids[0]])
                return
        p.send_signal(signal.SIGTERM)

    prev = signal.signal(signal.SIGTERM, stop)
    timer = None
    left = slurm_time_left() if signal_s > 0 else None
    if left is not None:
        at = max(left - signal_s, left / 2)
        sys.stderr.write(f"sweep: {left} s left to job {os.environ['SLURM_JOB_ID']}: SIGTERM to the solver "
                         f"in {at:.0f} s\n")
        timer = threading.Timer(at, stop)
        timer.daemon = True
        timer.start()
    rc = p.wait()
    if timer:
        timer.cancel()
    signal.signal(signal.SIGTERM, prev)
    wall = time.monotonic() - t0
    with open(log) as f:
        text = f.read().split("$ " + shlex.join(argv) + "\n")[-1]
    sys.stderr.write(text)
    return rc, text, wall


def reduce_values(vals, how):
    vals = [v for v in vals if v == v]  # drop nan (a point outside the mesh)
    if not vals:
        return float("nan")
    if how == "last":
        return vals[-1]
    if how == "first":
        return vals[0]
    if how == "min":
        return min(vals)
    if how == "max":
        return max(vals)
    return sum(vals) / len(vals)


def post_csv(conf, d, argv, log):
    rc, text, wall = run_tool([os.path.join(conf["bin"], "hfdem-post")] + argv, log, csv_out=True)
    if rc != 0:
        fail(d, "post", rc, error_line(text, "hfdem-post"))
    rows = list(csv.DictReader(text.splitlines()))
    return rows, wall


def step_post(out, conf, rid):
    d = row_dir(out, rid)
    res = os.path.join(d, "results.h5")
    log = os.path.join(d, "post.log")
    study = read_out_study(out)
    params = read_json(os.path.join(d, "params.json"))
    t0 = time.monotonic()
    measures = {}
    summ = h5_summary(res)
    for m in study["measure"]:
        name, how = m["name"], m["reduce"]
        if "summary" in m:
            v = summ.get(m["summary"])
            if v is None:
                fail(d, "post", 1, f"measure {name}: results have no /summary attribute '{m['summary']}' "
                                   f"(present: {', '.join(sorted(summ))})")
            measures[name] = v
            continue
        if "probe" in m:
            x, y = m["probe"]
            rows, _ = post_csv(conf, d, ["probe", res, "--at", f"{x},{y}", "--field", m["field"]], log)
        elif "line" in m:
            (x0, y0), (x1, y1) = m["line"]
            rows, _ = post_csv(conf, d, ["line", res, "--from", f"{x0},{y0}", "--to", f"{x1},{y1}",
                                         "--field", m["field"], "--time", str(m.get("time", "last")),
                                         "--samples", str(m.get("samples", 101))], log)
        else:
            rows, _ = post_csv(conf, d, [m["table"], res], log)
        col = m.get("column", "value")
        if rows and col not in rows[0]:
            fail(d, "post", 1, f"measure {name}: no column '{col}' (columns: {', '.join(rows[0])})")
        measures[name] = reduce_values([float(r[col]) for r in rows], how)
    hook = os.path.join(out, "study", "hook.py")
    if os.path.getsize(hook):
        import importlib.util
        spec = importlib.util.spec_from_file_location("sweep_hook", hook)
        mod = importlib.util.module_from_spec(spec)
        try:
            spec.loader.exec_module(mod)
            extra = mod.measures(res, dict(params))
        except Exception as e:  # the hook's own error, named
            fail(d, "post", 1, f"hook {study.get('hook')}: {type(e).__name__}: {e}")
        if not isinstance(extra, dict):
            fail(d, "post", 1, f"hook {study.get('hook')}: measures() returned {type(extra).__name__}, not a dict")
        for k, v in extra.items():
            measures[k] = v
    wall = time.monotonic() - t0
    rec = {"id": rid, "params": params, "measures": measures,
           "wall_mesh_s": (read_json(os.path.join(d, "mesh.json")) or {}).get("wall_s", ""),
           "wall_post_s": wall}
    rec.update(read_json(os.path.join(d, "solve.json")) or {})
    rec["wall_solve_s"] = rec.pop("wall_s", "")
    write_json(os.path.join(d, "row.json"), rec)


STEPS = {"mesh": step_mesh, "solve": step_solve, "post": step_post}


def newer(target, *sources):
    if not os.path.exists(target):
        return False
    t = os.path.getmtime(target)
    return all(not os.path.exists(s) or os.path.getmtime(s) <= t for s in sources)


def task(out, conf, rid):
    """A whole row as make would: each step only when its output is missing or older than its inputs."""
    d = row_dir(out, rid)
    model, res, row = (os.path.join(d, f) for f in ("model.h5", "results.h5", "row.json"))
    if not newer(model, os.path.join(d, "params.json"), os.path.join(out, "scene.toml")):
        step_mesh(out, conf, rid)
    if not newer(res, model):
        step_solve(out, conf, rid)
    if not newer(row, res, os.path.join(out, "study", "study.toml"), os.path.join(out, "study", "hook.py")):
        step_post(out, conf, rid)
    if os.path.exists(os.path.join(d, "failed.json")):
        os.remove(os.path.join(d, "failed.json"))


# ---------------------------------------------------------------- gather

def gather(out):
    conf = read_json(os.path.join(out, "rows.json"))
    if conf is None:
        raise SweepError(f"{out}/rows.json: missing (not a sweep folder)")
    study = read_out_study(out)
    keys = conf["keys"]
    recs, mnames = [], [m["name"] for m in study["measure"]]
    for rid in conf["ids"]:
        d = row_dir(out, rid)
        rec = read_json(os.path.join(d, "row.json"))
        params = read_json(os.path.join(d, "params.json"), {})
        if rec is not None and newer(os.path.join(d, "row.json"), os.path.join(d, "params.json")):
            rec["status"], rec["error"] = "finished", ""
            for k in rec["measures"]:
                if k not in mnames:
                    mnames.append(k)
        else:
            failed = read_json(os.path.join(d, "failed.json"))
            rec = {"id": rid, "params": params, "measures": {}}
            if failed:
                rec["status"] = "failed"
                rec["error"] = f"{failed['step']}: {failed['error']}"
                rec["slurm_job"] = failed.get("slurm_job", "")
                rec["host"] = failed.get("host", "")
            else:
                att = read_json(os.path.join(d, "solve", "attempts.json"))
                rec["status"] = "interrupted" if att else "missing"
                rec["error"] = ("solve: interrupted (time limit); rerun to continue with --restart" if att
                                else "no result (not run, or its job was killed: see the row's logs)")
            for f in ("mesh.json",):
                w = read_json(os.path.join(d, f))
                if w:
                    rec["wall_mesh_s"] = w["wall_s"]
        recs.append(rec)
    cols = (["id", "status"] + keys + mnames +
            ["wall_mesh_s", "wall_solve_s", "wall_post_s", "solve_status", "backend", "device", "host",
             "threads", "attempts", "restarts", "slurm_job", "error"])
    tmp = os.path.join(out, "summary.csv.tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for r in recs:
            line = []
            for c in cols:
                if c in keys:
                    v = r["params"].get(c, "")
                elif c in mnames:
                    v = r["measures"].get(c, "")
                else:
                    v = r.get(c, "")
                if isinstance(v, float):
                    v = f"{v:.10g}"
                line.append(v)
            w.writerow(line)
    os.replace(tmp, os.path.join(out, "summary.csv"))
    plot(out, study, keys, mnames, recs)
    bad = [r for r in recs if r["status"] != "finished"]
    print(f"sweep: {len(recs) - len(bad)} of {len(recs)} rows finished -> {out}/summary.csv")
    for r in bad:
        print(f"sweep: row {r['id']} {r['status']}: {r['error']}")
    return 0 if not bad else 1


def num(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return None


def plot(out, study, keys, mnames, recs):
    """summary.png: [plot] x, y (one or a list), series, logx, logy; default the first key against
    the first measure, one line per value of the second key."""
    if not mnames:
        return
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    p = study.get("plot", {})
    x = p.get("x", keys[0])
    ys = p.get("y", mnames[0])
    ys = [ys] if isinstance(ys, str) else list(ys)
    series = p.get("series", keys[1] if len(keys) > 1 and x != keys[1] else None)
    done = [r for r in recs if r["status"] == "finished"]

    def value(r, c):
        return num(r["params"].get(c, r["measures"].get(c)))

    fig, axes = plt.subplots(1, len(ys), figsize=(5.2 * len(ys), 4), squeeze=False)
    for ax, y in zip(axes[0], ys):
        groups = {}
        for r in done:
            key = r["params"].get(series, "") if series else ""
            groups.setdefault(key, []).append(r)
        for key in sorted(groups, key=lambda s: (num(s) is None, num(s) or 0, s)):
            pts = sorted((value(r, x), value(r, y)) for r in groups[key]
                         if value(r, x) is not None and value(r, y) is not None)
            if pts:
                ax.plot([a for a, _ in pts], [b for _, b in pts], "o-", label=f"{series} = {key}" if series else None)
        ax.set_xlabel(x)
        ax.set_ylabel(y)
        if p.get("logx"):
            ax.set_xscale("log")
        if p.get("logy"):
            ax.set_yscale("log")
        ax.grid(True, alpha=0.3)
        if series:
            ax.legend(fontsize=8)
    fig.suptitle(study.get("name", os.path.basename(os.path.abspath(out))) +
                 f" ({len(done)} of {len(recs)} rows)", fontsize=10)
    fig.tight_layout()
    tmp = os.path.join(out, "summary.tmp.png")
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    os.replace(tmp, os.path.join(out, "summary.png"))


# ---------------------------------------------------------------- drivers

def snakemake_argv(a, conf):
    argv = ["snakemake", "-s", os.path.join(HERE, "Snakefile"), "-d", os.path.abspath(a.out),
            "--keep-going", "--rerun-incomplete", "--rerun-triggers", "mtime",
            "--config", f"sweep={os.path.abspath(__file__)}", f"runtime={a.runtime}",
            f"mem_mb={a.mem_mb}", f"gpus={1 if a.backend == 'cuda' else 0}"]
    if a.slurm:
        os.environ.setdefault("USER", os.environ.get("LOGNAME") or "root")
        argv += ["--slurm", "--jobs", str(a.jobs or 100), "--max-status-checks-per-second", "1",
                 "--retries", str(a.retries), "--latency-wait", "10"]
        res = [f"runtime={a.runtime}", f"mem_mb={a.mem_mb}"]
        if a.partition:
            res.append(f"slurm_partition={a.partition}")
        if a.account:
            res.append(f"slurm_account={a.account}")
        argv += ["--default-resources"] + res
    else:
        argv += ["--cores", str(a.jobs or os.cpu_count() or 1)]
    argv += a.snakemake_args
    return argv


def cmd_run(a):
    conf = prepare(a)
    if not shutil.which("snakemake"):
        raise SweepError("snakemake not installed (scripts/install-deps.sh installs it)")
    argv = snakemake_argv(a, conf)
    print("sweep: " + shlex.join(argv), flush=True)
    rc = subprocess.run(argv).returncode
    g = gather(a.out)
    if rc != 0 and g == 0:
        print(f"sweep: snakemake exited {rc} (see its log in {a.out}/.snakemake/log)")
        return 1
    return g


def cmd_array(a):
    conf = prepare(a)
    n = len(conf["ids"])
    script = os.path.join(HERE, "sweep-array.sbatch")
    out = os.path.abspath(a.out)
    logs = os.path.join(out, "slurm-logs")
    os.makedirs(logs, exist_ok=True)
    argv = ["sbatch", "--parsable", f"--array=0-{n - 1}" + (f"%{a.jobs}" if a.jobs else ""),
            "-t", str(a.runtime), f"--mem={a.mem_mb}", f"--cpus-per-task={max(1, a.threads or 1)}",
            "-o", os.path.join(logs, "%A_%a.log")]
    if a.backend == "cuda":
        argv.append("--gres=gpu:1")
    if a.partition:
        argv += ["-p", a.partition]
    if a.account:
        argv += ["-A", a.account]
    argv += [script, out]
    job = subprocess.run(argv, capture_output=True, text=True)
    if job.returncode != 0:
        raise SweepError("sbatch: " + (job.stderr.strip() or job.stdout.strip()))
    jid = job.stdout.strip().split(";")[0]
    gargv = ["sbatch", "--parsable", f"--dependency=afterany:{jid}", "-t", "10", "--mem=500",
             "-J", "hfdem-sweep-gather", "-o", os.path.join(logs, "gather-%j.log"),
             "--wrap", shlex.join([PY, os.path.abspath(__file__), "gather", "--out", out])]
    if a.partition:
        gargv += ["-p", a.partition]
    if a.account:
        gargv += ["-A", a.account]
    g = subprocess.run(gargv, capture_output=True, text=True)
    if g.returncode != 0:
        raise SweepError("sbatch (gather): " + (g.stderr.strip() or g.stdout.strip()))
    gid = g.stdout.strip().split(";")[0]
    write_atomic(os.path.join(out, "array-jobs.txt"), f"array {jid}\ngather {gid}\n")
    print(f"sweep: {n} rows as array job {jid}, gather job {gid} (after all of them) -> {out}/summary.csv")
    if a.wait:
        while subprocess.run(["squeue", "-h", "-j", f"{jid},{gid}"], capture_output=True,
                             text=True).stdout.strip():
            time.sleep(2)
        return gather(out)
    return 0


def add_inputs(p):
    p.add_argument("--params", required=True, help="params table (CSV): a header of scene keys, one row per run")
    p.add_argument("--scene", required=True, help="the scene every row starts from")
    p.add_argument("--study", help="study.toml (measures, hook, plot); default: next to the table or scene")
    p.add_argument("--out", required=True, help="output folder, one subfolder per row")
    p.add_argument("--bin", default=os.environ.get("HFDEM_BIN", os.path.join(ROOT, "build", "bin")))
    p.add_argument("--backend", default="cpu", choices=["cpu", "cuda"])
    p.add_argument("--threads", type=int, default=1, help="solver threads per row (0: OpenMP default)")
    p.add_argument("--signal-s", type=int, default=60,
                   help="under Slurm: SIGTERM to the solver this many seconds before the time limit (0: none)")


def add_slurm(p):
    p.add_argument("--jobs", type=int, default=0, help="rows at once (local: cores; Slurm: jobs in the queue)")
    p.add_argument("--runtime", type=int, default=60, help="Slurm time limit per row [min]")
    p.add_argument("--mem-mb", type=int, default=2000, help="Slurm memory per row [MB]")
    p.add_argument("--partition", default=os.environ.get("SWEEP_PARTITION", ""))
    p.add_argument("--account", default=os.environ.get("SWEEP_ACCOUNT", ""))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("run")
    add_inputs(p)
    add_slurm(p)
    p.add_argument("--slurm", action="store_true", help="submit each row as a Slurm job (snakemake --slurm)")
    p.add_argument("--retries", type=int, default=3, help="Slurm: attempts after a time limit (each restarts)")
    p.add_argument("snakemake_args", nargs="*", help="after --: passed to snakemake")
    p = sub.add_parser("prepare")
    add_inputs(p)
    p = sub.add_parser("array")
    add_inputs(p)
    add_slurm(p)
    p.add_argument("--wait", action="store_true", help="wait for the jobs, then print the summary")
    p = sub.add_parser("step")
    p.add_argument("step", choices=list(STEPS))
    p.add_argument("--out", required=True)
    p.add_argument("--row", required=True)
    p = sub.add_parser("task")
    p.add_argument("--out", required=True)
    p.add_argument("--index", type=int, help="row index from 0 (default SLURM_ARRAY_TASK_ID)")
    p = sub.add_parser("gather")
    p.add_argument("--out", required=True)
    a = ap.parse_args()
    try:
        if a.cmd == "run":
            return cmd_run(a)
        if a.cmd == "prepare":
            prepare(a)
            return 0
        if a.cmd == "array":
            return cmd_array(a)
        if a.cmd == "gather":
            return gather(a.out)
        conf = read_json(os.path.join(a.out, "rows.json"))
        if conf is None:
            raise SweepError(f"{a.out}/rows.json: missing (run `sweep.py prepare` first)")
        if a.cmd == "step":
            if a.row not in conf["ids"]:
                raise SweepError(f"{a.out}: no row '{a.row}' in rows.json")
            try:
                STEPS[a.step](a.out, conf, a.row)
            except SweepError as e:  # recorded in the row, so that the summary names it
                fail(row_dir(a.out, a.row), a.step, 2, str(e))
            if a.step == "post" and os.path.exists(os.path.join(row_dir(a.out, a.row), "failed.json")):
                os.remove(os.path.join(row_dir(a.out, a.row), "failed.json"))
            return 0
        idx = a.index if a.index is not None else int(os.environ.get("SLURM_ARRAY_TASK_ID", "-1"))
        if not 0 <= idx < len(conf["ids"]):
            raise SweepError(f"{a.out}: row index {idx} outside 0..{len(conf['ids']) - 1}")
        task(a.out, conf, conf["ids"][idx])
        return 0
    except SweepError as e:
        print(f"sweep: error: {e}", file=sys.stderr)
        return 2
    except StepFailed as e:
        print(f"sweep: row failed in {e.step}: {e.line}", file=sys.stderr)
        return INTERRUPTED if e.line == "interrupted" else 1


if __name__ == "__main__":
    sys.exit(main())
