#!/usr/bin/env python3
"""Coupled step throughput (make bench): the KGD of cases/kgd (fracture flow, mechanics, growth along
its path) run for a fixed number of steps on each backend and thread count; one markdown row each, the
wall time per step split by module from the results' summary. The device names its row."""
import argparse, os, subprocess, sys, tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "studies"))
from sweep import device_name, h5_summary  # noqa: E402  (the study tool's device names and summary reader)


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "bin"))
    ap.add_argument("--scene", default=os.path.join(ROOT, "cases", "kgd", "scene.toml"))
    ap.add_argument("--steps", type=int, default=4000)
    ap.add_argument("--threads", default="1,2", help="CPU thread counts")
    ap.add_argument("--backend", default="cpu", help="cpu, cuda or cpu,cuda")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        model = os.path.join(d, "model.h5")
        r = subprocess.run([os.path.join(a.bin, "hfdem-mesh"), a.scene, "-o", model, "--quiet"], capture_output=True,
                           text=True)
        if r.returncode != 0:
            sys.exit("bench_coupled: " + (r.stderr.strip() or "hfdem-mesh failed"))
        runs = []
        for backend in a.backend.split(","):
            for t in (a.threads.split(",") if backend == "cpu" else ["1"]):
                res = os.path.join(d, f"r-{backend}-{t}.h5")
                cmd = [os.path.join(a.bin, "hfdem-solve"), model, "-o", res, "--backend", backend, "--threads", t,
                       "--no-progress", "--max-steps", str(a.steps)]
                r = subprocess.run(cmd, capture_output=True, text=True)
                if r.returncode not in (0, 130) or not os.path.exists(res):  # 130: stopped at --max-steps
                    print(f"bench_coupled: {backend} x{t}: skipped ({(r.stderr.strip().splitlines() or ['failed'])[-1]})",
                          file=sys.stderr)
                    continue
                runs.append((backend, t, h5_summary(res)))
    if not runs:
        sys.exit("bench_coupled: no run completed")
    cpu = device_name("cpu")
    gpu = device_name("cuda") if any(b == "cuda" for b, _, _ in runs) else ""
    print(f"Coupled step, {os.path.relpath(a.scene, ROOT)} ({a.steps} steps from its start; CPU: {cpu}"
          + (f"; GPU: {gpu}" if gpu else "") + ")\n")
    mods = ["mechanics", "fracture_solid", "fracture_flow", "fluid_wall", "output"]
    print("| device | threads | steps | total [us/step] | " + " | ".join(f"{m} [us/step]" for m in mods) +
          " | fracture flow share |")
    print("| --- | --- | --- | --- | " + " | ".join("---" for _ in mods) + " | --- |")
    for backend, t, s in runs:
        n = max(1.0, float(s.get("steps", 0)))
        per = {m: 1e6 * float(s.get("wall_" + m, 0.0)) / n for m in mods}
        total = 1e6 * float(s.get("wall_total", 0.0)) / n
        dev = gpu if backend == "cuda" else "CPU"
        share = per["fracture_flow"] / total if total > 0 else 0.0
        print(f"| {dev} | {t} | {int(n)} | {total:.1f} | " + " | ".join(f"{per[m]:.1f}" for m in mods) +
              f" | {100 * share:.1f} % |")


if __name__ == "__main__":
    main()
