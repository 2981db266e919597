#!/usr/bin/python3
"""Checks a sweep's summary.csv (tests/sweep): row counts by status and sane measures.
  check_summary.py SUMMARY.csv --finished N [--failed ID:TEXT]... [--slurm]"""
import argparse
import csv
import math
import sys

ap = argparse.ArgumentParser()
ap.add_argument("summary")
ap.add_argument("--finished", type=int, required=True)
ap.add_argument("--failed", action="append", default=[], help="ID:TEXT the row's error must contain")
ap.add_argument("--slurm", action="store_true", help="finished rows name their Slurm job")
a = ap.parse_args()
rows = list(csv.DictReader(open(a.summary)))
bad = []
fin = [r for r in rows if r["status"] == "finished"]
if len(fin) != a.finished:
    bad.append(f"{len(fin)} finished rows, expected {a.finished}: " +
               ", ".join(f"{r['id']}={r['status']} {r['error']}" for r in rows))
for r in fin:
    p, q = float(r["p_centre"]), float(r["outflow"])
    if not 0 < p < 1000:
        bad.append(f"{r['id']}: p_centre {p} outside (0, 1000) Pa")
    if not q > 0:
        bad.append(f"{r['id']}: outflow {q} not positive")
    if not abs(float(r["balance"])) < 0.1:
        bad.append(f"{r['id']}: inflow and outflow differ by {r['balance']}")
    if not float(r["k_eff_ratio"]) > 0.99:
        bad.append(f"{r['id']}: k_eff_ratio {r['k_eff_ratio']} below 1 with conductive fractures")
    if not float(r["steady_residual"]) < 1e-6:
        bad.append(f"{r['id']}: steady_residual {r['steady_residual']}")
    for c in ("wall_mesh_s", "wall_solve_s", "wall_post_s"):
        if not (r[c] and math.isfinite(float(r[c])) and float(r[c]) >= 0):
            bad.append(f"{r['id']}: {c} = '{r[c]}'")
    if r["solve_status"] != "steady" or r["backend"] != "cpu" or not r["device"] or not r["host"]:
        bad.append(f"{r['id']}: solve_status/backend/device/host = {r['solve_status']}/{r['backend']}/{r['device']}/{r['host']}")
    if a.slurm and not r["slurm_job"]:
        bad.append(f"{r['id']}: no slurm_job")
# outflow grows with the aperture at each rock permeability
by_k = {}
for r in fin:
    by_k.setdefault(r["rock.permeability"], []).append((float(r["fracture[0].aperture"]), float(r["outflow"])))
for k, pts in by_k.items():
    pts.sort()
    if any(b[1] <= a_[1] for a_, b in zip(pts, pts[1:])):
        bad.append(f"rock.permeability {k}: outflow does not grow with the aperture: {pts}")
for spec in a.failed:
    rid, text = spec.split(":", 1)
    r = [x for x in rows if x["id"] == rid]
    if not r:
        bad.append(f"no row {rid}")
    elif r[0]["status"] != "failed" or text not in r[0]["error"]:
        bad.append(f"row {rid}: status {r[0]['status']}, error '{r[0]['error']}' (expected failed with '{text}')")
if len(rows) != a.finished + len(a.failed):
    bad.append(f"{len(rows)} rows, expected {a.finished + len(a.failed)}")
for b in bad:
    print("FAIL " + b)
if bad:
    sys.exit(1)
print(f"PASS {a.summary}: {len(fin)} finished" + (f", {len(a.failed)} failed as expected" if a.failed else ""))
