#!/usr/bin/python3
"""Install smoke test: `cmake --install BUILD --prefix PREFIX`, then from a temporary folder outside the tree
runs the installed hfdem-mesh, hfdem-solve and hfdem-post on a small seepage scene and checks the layout
(PREFIX/bin: the three tools only; share/hfdem: the pvpython scripts; share/doc/hfdem: the docs).
Prints one line per failed check and exits 1 if any failed."""
import argparse
import glob
import os
import py_compile
import shutil
import subprocess
import sys
import tempfile

TOOLS = ("hfdem-mesh", "hfdem-solve", "hfdem-post")
SCENE = "cases/seepage-impervious-1/scene.toml"  # impervious fracture at x = 1, p = 1000 left, 0 right

failures = []


def check(ok, what):
    print(("ok    " if ok else "FAIL  ") + what)
    if not ok:
        failures.append(what)
    return ok


def run(cmd, cwd, env):
    r = subprocess.run(cmd, cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                       timeout=300)
    return r.returncode, r.stdout, r.stderr


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cmake", default="cmake")
    ap.add_argument("--build", required=True)
    ap.add_argument("--prefix", required=True)
    ap.add_argument("--source", required=True)
    a = ap.parse_args()
    prefix, source = os.path.abspath(a.prefix), os.path.abspath(a.source)

    shutil.rmtree(prefix, ignore_errors=True)
    r = subprocess.run([a.cmake, "--install", a.build, "--prefix", prefix], stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True)
    if not check(r.returncode == 0, "cmake --install %s --prefix %s" % (a.build, prefix)):
        print(r.stdout)
        return 1

    # Layout.
    bindir = os.path.join(prefix, "bin")
    installed = sorted(os.listdir(bindir)) if os.path.isdir(bindir) else []
    check(installed == sorted(TOOLS), "bin/ holds exactly %s (has %s)" % (", ".join(TOOLS), ", ".join(installed)))
    for t in TOOLS:
        check(os.access(os.path.join(bindir, t), os.X_OK), "bin/%s is executable" % t)
    scripts = sorted(os.path.basename(p) for p in glob.glob(os.path.join(source, "post", "*.py")))
    check("render_pressure.py" in scripts, "post/render_pressure.py is in the source tree")
    for s in scripts:
        p = os.path.join(prefix, "share", "hfdem", s)
        if check(os.path.isfile(p), "share/hfdem/%s installed" % s):
            try:
                py_compile.compile(p, cfile=os.path.join(tempfile.gettempdir(), "hfdem-install-%d.pyc" % os.getpid()),
                                   doraise=True)
                check(True, "share/hfdem/%s compiles" % s)
            except py_compile.PyCompileError as e:
                check(False, "share/hfdem/%s compiles: %s" % (s, e))
    docdir = os.path.join(prefix, "share", "doc", "hfdem")
    docs = ["README.md"] + sorted(os.path.relpath(p, os.path.join(source, "docs"))
                                  for p in glob.glob(os.path.join(source, "docs", "*.md")))
    missing = [d for d in docs if not os.path.isfile(os.path.join(docdir, d))]
    check(not missing, "share/doc/hfdem holds README.md and docs/*.md (missing: %s)" % (", ".join(missing) or "none"))
    check(os.path.isdir(os.path.join(docdir, "img")), "share/doc/hfdem/img installed")

    # Shared libraries resolve.
    for t in TOOLS:
        r = subprocess.run(["ldd", os.path.join(bindir, t)], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           text=True)
        bad = [l.strip() for l in r.stdout.splitlines() if "not found" in l]
        check(r.returncode == 0 and not bad, "ldd bin/%s resolves%s" % (t, (": " + "; ".join(bad)) if bad else ""))

    # Run from a folder outside the tree and the build dir, the installed tools first on PATH.
    work = tempfile.mkdtemp(prefix="hfdem-install-")
    env = {k: v for k, v in os.environ.items() if k not in ("LD_LIBRARY_PATH",)}
    env["PATH"] = bindir + os.pathsep + env.get("PATH", "")
    env["OMP_NUM_THREADS"] = "1"
    try:
        for t in TOOLS:
            rc, out, err = run([os.path.join(bindir, t), "--help"], work, env)
            check(rc == 0 and ("usage: " + t) in out + err, "%s --help: exit 0 and usage" % t)
            rc, out, err = run([os.path.join(bindir, t)], work, env)
            check(rc != 0 and "usage: " + t in err, "%s without arguments: non-zero exit and usage on stderr" % t)
        shutil.copy(os.path.join(source, SCENE), os.path.join(work, "scene.toml"))

        rc, out, err = run(["hfdem-mesh", "scene.toml", "-o", "model.h5", "--mesh-size", "0.25", "--quiet"], work, env)
        check(rc == 0 and os.path.isfile(os.path.join(work, "model.h5")),
              "hfdem-mesh scene.toml -o model.h5: exit %d%s" % (rc, (", " + err.strip()) if rc else ""))
        rc, out, err = run(["hfdem-solve", "model.h5", "-o", "results.h5", "--threads", "1", "--no-progress"], work, env)
        check(rc == 0 and os.path.isfile(os.path.join(work, "results.h5")),
              "hfdem-solve model.h5 -o results.h5: exit %d%s" % (rc, (", " + err.strip()) if rc else ""))
        rc, out, err = run(["hfdem-post", "info", "results.h5"], work, env)
        check(rc == 0 and "pore_pressure" in out and "steady" in out,
              "hfdem-post info: exit %d, lists pore_pressure and a steady status" % rc)

        values = {}
        for x in ("0.5", "1.5"):
            rc, out, err = run(["hfdem-post", "probe", "results.h5", "--at", x + ",1", "--field", "pore_pressure",
                                "-o", "probe-%s.csv" % x], work, env)
            lines = []
            p = os.path.join(work, "probe-%s.csv" % x)
            if os.path.isfile(p):
                lines = open(p).read().split()
            ok = rc == 0 and len(lines) >= 2 and lines[0] == "time,value"
            if ok:
                try:
                    values[x] = float(lines[-1].split(",")[1])
                except (IndexError, ValueError):
                    ok = False
            check(ok, "hfdem-post probe --at %s,1: exit %d, time,value CSV" % (x, rc))
        if len(values) == 2:
            lo, hi = values["1.5"], values["0.5"]
            check(0 < lo < hi < 1000 and hi - lo > 300,
                  "pressure drops across the impervious fracture: p(0.5,1) = %g, p(1.5,1) = %g" % (hi, lo))

        rc, out, err = run(["hfdem-post", "vtk", "results.h5", "-o", "vtk"], work, env)
        check(rc == 0 and os.path.isfile(os.path.join(work, "vtk", "results.pvd")), "hfdem-post vtk -o vtk: exit %d" % rc)
    finally:
        if failures:
            print("outputs kept in %s" % work)
        else:
            shutil.rmtree(work, ignore_errors=True)

    print("%d check(s) failed" % len(failures) if failures else "all install checks passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
