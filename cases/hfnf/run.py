#!/usr/bin/env python3
"""Hydraulic fracture meeting two natural fractures (paper 4.5, SPEC hf-nf-*): mesh, solve and
`hfdem-post interaction` at each element size (and each in-situ stress of hf-nf-stress), a summary table,
and the check of the interaction modes (and offsets) against the crossing criteria (README.md)."""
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


def scene_value(text, table, key, default=None):
    """A number from a TOML table of the scene (first `key = v` after `[table]` or `[[table]]`)."""
    m = re.search(r"^\[\[?%s\]\]?\s*$(.*?)^%s\s*=\s*([-+0-9.eE]+)" % (re.escape(table), key), text, re.M | re.S)
    if not m:
        if default is not None:
            return default
        sys.exit("hf-nf: the scene has no %s.%s" % (table, key))
    return float(m.group(2))


def natural_fractures(text):
    """(from, to) of each [[fracture]] that is not the starter (the one through the injection)."""
    inj = [float(v) for v in re.search(r"^\[\[injection\]\]\s*\nat\s*=\s*\[([^\]]*)\]", text, re.M).group(1).split(",")]
    out = []
    for m in re.finditer(r"^\[\[fracture\]\]\s*\nfrom\s*=\s*\[([^\]]*)\]\s*\nto\s*=\s*\[([^\]]*)\]", text, re.M):
        a = [float(v) for v in m.group(1).split(",")]
        b = [float(v) for v in m.group(2).split(",")]
        ux, uy = b[0] - a[0], b[1] - a[1]
        ln = math.hypot(ux, uy)
        cross = abs(ux * (inj[1] - a[1]) - uy * (inj[0] - a[0])) / ln
        along = ((inj[0] - a[0]) * ux + (inj[1] - a[1]) * uy) / ln
        if not (cross < 1e-9 and -1e-9 <= along <= ln + 1e-9):
            out.append((a, b))
    return out


def criteria(text, sx, sy):
    """Renshaw-Pollard (orthogonal) and the NF's stability under the in-situ stress alone, per NF angle."""
    t0 = scene_value(text, "rock", "tensile_strength")
    lines = []
    for (a, b) in natural_fractures(text)[:1]:
        th = math.atan2(b[1] - a[1], b[0] - a[0])
        phi = scene_value(text, "fracture", "friction_angle", scene_value(text, "rock", "friction_angle", 30.0))
        mu = math.tan(math.radians(phi))
        sn = sx * math.sin(th) ** 2 + sy * math.cos(th) ** 2   # normal stress on the NF (compressive)
        tau = abs((sx - sy) * math.sin(th) * math.cos(th))
        deg = math.degrees(th) % 180
        lines.append("NF at %.0f deg: in-situ sigma_n %.2f MPa, tau %.2f MPa: tau/sigma_n %.3f against tan(phi) %.3f (%s)" % (
            deg, sn / 1e6, tau / 1e6, tau / sn, mu, "stable" if tau / sn < mu else "slides under the in-situ stress alone"))
        if abs(deg - 90) < 1e-6:
            lhs, rhs = sn / (t0 + sy), (1 + 1 / mu) / 3
            lines.append("Renshaw-Pollard: sigma_H/(T0 + sigma_h) = %.3f against (1 + 1/mu)/3 = %.3f: %s (margin %.2f)" % (
                lhs, rhs, "crossing" if lhs > rhs else "no crossing", lhs / rhs))
    return lines


def without_natural_fractures(text):
    """The scene with its natural fractures removed (the starter, through the injection, stays)."""
    nfs = [(list(a), list(b)) for a, b in natural_fractures(text)]
    keep = []
    for block in re.split(r"(?m)^(?=\[)", text):
        m = re.match(r"\[\[fracture\]\]\s*\nfrom\s*=\s*\[([^\]]*)\]\s*\nto\s*=\s*\[([^\]]*)\]", block)
        if m and ([float(v) for v in m.group(1).split(",")], [float(v) for v in m.group(2).split(",")]) in nfs:
            continue
        keep.append(block)
    return "".join(keep)


def straightness(results, reach, direction=(1.0, 0.0)):
    """Broken rock joints within `reach` of the injection along `direction`: the largest distance from the
    axis [m], and per wing (side, its tip over all broken joints [m], the angle [deg] of the
    least-squares line through the midpoints within reach)."""
    import h5py
    import numpy as np
    f = h5py.File(results, "r")
    m = f["model"]
    x, y = m["vertices/x"][:], m["vertices/y"][:]
    tv = m["triangles/vertex"][:].reshape(-1, 3)
    jt, je = m["joints/triangle"][:].reshape(-1, 2), m["joints/edge"][:].reshape(-1, 2)
    a, b = tv[jt[:, 0], je[:, 0]], tv[jt[:, 0], (je[:, 0] + 1) % 3]
    last = sorted(f["series"].keys())[-1]
    broken = (f["series"][last]["damage"][:] >= 1) & (m["joints/kind"][:] != 1)
    mx, my = 0.5 * (x[a] + x[b]), 0.5 * (y[a] + y[b])
    ux, uy = direction
    s, d = mx * ux + my * uy, -mx * uy + my * ux
    sel = broken & (np.abs(s) <= reach)
    wings = []
    for side in (-1, 1):
        w = sel & (side * s > 0)
        tip = float(np.abs(s[broken & (side * s > 0)]).max()) if (broken & (side * s > 0)).any() else 0.0
        slope = np.polyfit(s[w], d[w], 1)[0] if w.sum() >= 2 else float("nan")
        wings.append((side, side * tip, abs(math.degrees(math.atan(slope)))))
    return (float(np.abs(d[sel]).max()) if sel.any() else float("nan")), wings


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
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--case", required=True)
    ap.add_argument("--scene", default="scene.toml")
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "bin"))
    ap.add_argument("--sizes", default="", help="element sizes of the scene's first [[mesh.refine]] box, comma separated")
    ap.add_argument("--stress-y", default="", help="in_situ_stress.y values [Pa] (hf-nf-stress)")
    ap.add_argument("--expect", required=True, choices=["crossed", "not-crossed", "offset-falls"])
    ap.add_argument("--threads", default="")
    ap.add_argument("--backend", default="cpu")
    ap.add_argument("--control", action="store_true",
                    help="the scene without its natural fractures: the crack must grow straight along x")
    ap.add_argument("--set", action="append", default=[], help="KEY=VALUE for hfdem-mesh --set (repeatable)")
    ap.add_argument("--out", default="", help="output folder (default: the case's out/)")
    ap.add_argument("--metrics", default="",
                    help="write the error (with --control the crack's largest distance from the axis, else the mean "
                         "re-initiation offset along the NFs) and times as JSON here (make accuracy)")
    a = ap.parse_args()
    case = os.path.abspath(a.case)
    name = os.path.basename(case)
    out = os.path.abspath(a.out) if a.out else os.path.join(case, "out")
    os.makedirs(out, exist_ok=True)
    scene_path = os.path.join(case, a.scene)
    text = open(scene_path).read()
    # h: the element size of the last [[mesh.refine]] box (along the crack's expected line); the first
    # box (the band around it) gets 2h.
    boxes = re.findall(r"^\[\[mesh\.refine\]\]\s*\nbox\s*=.*\nsize\s*=\s*([-+0-9.eE]+)", text, re.M)
    if len(boxes) != 2:
        sys.exit("hf-nf: %s: expected two [[mesh.refine]] boxes (the band, then the line), got %d" % (scene_path, len(boxes)))
    sizes = [float(s) for s in a.sizes.split(",") if s] or [float(boxes[1])]
    sx0, sy0 = scene_value(text, "in_situ_stress", "x"), scene_value(text, "in_situ_stress", "y")
    stresses = [float(s) for s in a.stress_y.split(",") if s] or [sy0]
    nfs = natural_fractures(text)
    angle = math.degrees(math.atan2(nfs[0][1][1] - nfs[0][0][1], nfs[0][1][0] - nfs[0][0][0])) % 180
    for ln in criteria(text, sx0, stresses[0]):
        print("%s: %s" % (name, ln))
    if a.control:
        sys.exit(control(a, name, out, text, sizes[0]))
    log = open(os.path.join(out, "run.log"), "w")
    rows = []
    for sy in stresses:
        for h in sizes:
            stem = "%s-sy%g-h%g" % (os.path.splitext(a.scene)[0], sy / 1e6, h)
            model, results = os.path.join(out, stem + "-model.h5"), os.path.join(out, stem + "-results.h5")
            sets = ["--set", "mesh.refine[0].size=%r" % (2 * h), "--set", "mesh.refine[1].size=%r" % h,
                    "--set", "in_situ_stress.y=%r" % sy] + [x for kv in a.set for x in ("--set", kv)]
            tm, _ = run([os.path.join(a.bin, "hfdem-mesh"), scene_path, "-o", model, "--quiet"] + sets, log, name)
            cmd = [os.path.join(a.bin, "hfdem-solve"), model, "-o", results, "--backend", a.backend, "--no-progress"]
            if a.threads:
                cmd += ["--threads", a.threads]
            ts, _ = run(cmd, log, name)
            csv_path = os.path.join(out, stem + "-interaction.csv")
            tp, _ = run([os.path.join(a.bin, "hfdem-post"), "interaction", results, "-o", csv_path], log, name)
            tf, _ = run([os.path.join(a.bin, "hfdem-post"), "fractures", results, "-o", os.path.join(out, stem + "-fractures.csv")], log, name)
            for r in csv.DictReader(open(csv_path)):
                rows.append({"case": name, "angle": "%.0f" % angle, "sigma_x": sx0, "sigma_y": sy,
                             "stress_difference": sx0 - sy, "h": h, "fracture": r["fracture"], "mode": r["mode"],
                             "offset": r["offset"], "contact_time": r["contact_time"], "branch": r["branch"],
                             "mesh_s": "%.2f" % tm, "solve_s": "%.2f" % ts, "post_s": "%.2f" % (tp + tf)})
                print("%s: sigma_y %g MPa, h %g: fracture %s %s, offset %s m, contact at %s s (solve %.0f s)" % (
                    name, sy / 1e6, h, r["fracture"], r["mode"], r["offset"] or "-", r["contact_time"] or "-", ts))
    with open(os.path.join(out, "summary.csv.tmp"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    os.replace(os.path.join(out, "summary.csv.tmp"), os.path.join(out, "summary.csv"))
    failure = check(name, a.expect, rows, sizes, stresses)
    if a.metrics:
        write_metrics(a.metrics, rows, nfs, failure)
    sys.exit(failure)


def write_metrics(path, rows, nfs, failure):
    """make accuracy: the mean distance along the NFs from the contact to where the crack goes on beyond
    them (0: crossed at the contact), of the last mesh and stress; an NF met and not left counts half its
    length (the farthest the crack can go on along it), an NF not met its whole length."""
    import json
    last = [r for r in rows if r["h"] == rows[-1]["h"] and r["sigma_y"] == rows[-1]["sigma_y"]]
    half = [0.5 * math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in nfs]
    dist = []
    for r in last:
        hf = half[min(int(r["fracture"]), len(half) - 1)]
        if r["mode"] == "none":
            dist.append(2 * hf)
        elif r["offset"]:
            dist.append(float(r["offset"]))
        else:
            dist.append(0.0 if r["mode"] == "crossed" else hf)
    m = {"error": sum(dist) / len(dist),
         "error_kind": "mean distance along the NFs from the contact to the crack's re-initiation beyond them [m] "
                       "(0: crossed at the contact; an NF met and not left counts half its length, one not met its whole length)",
         "wall_s": sum(float(last[0][k]) for k in ("mesh_s", "solve_s", "post_s")), "solve_s": float(last[0]["solve_s"]),
         "passed": not failure, "modes": [r["mode"] for r in last]}
    with open(path + ".tmp", "w") as f:
        json.dump(m, f)
    os.replace(path + ".tmp", path)


def control(a, name, out, text, h, reach=0.3, max_angle=5.0, end=0.12):
    """Without natural fractures the crack must run along sigma_H (x): |y| <= 2h and each wing's line
    within max_angle of x over |x| <= reach, both wings reaching it by t = end (the scene's end may be
    earlier). 0 when it holds, else the failure."""
    scene = os.path.join(out, "control.toml")
    with open(scene + ".tmp", "w") as f:
        f.write(without_natural_fractures(text))
    os.replace(scene + ".tmp", scene)
    log = open(os.path.join(out, "control.log"), "w")
    model, results = os.path.join(out, "control-model.h5"), os.path.join(out, "control-results.h5")
    tm, _ = run([os.path.join(a.bin, "hfdem-mesh"), scene, "-o", model, "--quiet", "--set",
                 "mesh.refine[0].size=%r" % (2 * h), "--set", "mesh.refine[1].size=%r" % h, "--set", "time.end=%r" % end]
                + [x for kv in a.set for x in ("--set", kv)], log, name)
    cmd = [os.path.join(a.bin, "hfdem-solve"), model, "-o", results, "--backend", a.backend, "--no-progress"]
    ts, _ = run(cmd + (["--threads", a.threads] if a.threads else []), log, name)
    t0 = time.time()
    dev, wings = straightness(results, reach)
    tp = time.time() - t0
    with open(os.path.join(out, "control.csv.tmp"), "w") as f:
        f.write("h,max_distance_from_axis,wing,reach,angle_deg,solve_s\n")
        for side, ext, ang in wings:
            f.write("%g,%.6g,%s,%.6g,%.4g,%.1f\n" % (h, dev, "-" if side < 0 else "+", ext, ang, ts))
    os.replace(os.path.join(out, "control.csv.tmp"), os.path.join(out, "control.csv"))
    print("%s control (no natural fractures), h %g: max |y| %.4f m (2h = %.4f); wings to %s; angles %s deg (solve %.0f s)" % (
        name, h, dev, 2 * h, ", ".join("%.3f" % e for _, e, _ in wings), ", ".join("%.2f" % g for _, _, g in wings), ts))
    failure = 0
    if any(abs(e) < reach for _, e, _ in wings):
        failure = "%s: control FAILED: a wing stops short of %g m (%s)" % (name, reach, ", ".join("%.3f" % e for _, e, _ in wings))
    elif not dev <= 2 * h:
        failure = "%s: control FAILED: the crack strays %.4f m from the axis, more than 2h = %.4f m" % (name, dev, 2 * h)
    elif not all(g <= max_angle for _, _, g in wings):
        failure = "%s: control FAILED: a wing turns %.2f deg from x (more than %g)" % (name, max(g for _, _, g in wings), max_angle)
    if a.metrics:
        import json
        m = {"error": dev, "error_kind": "the crack's largest distance from the x axis [m] within %g m of the "
             "injection, without the natural fractures, at t = %g s" % (reach, end),
             "wall_s": tm + ts + tp, "solve_s": ts, "passed": not failure,
             "angles_deg": [g for _, _, g in wings], "wings_m": [e for _, e, _ in wings]}
        with open(a.metrics + ".tmp", "w") as f:
            json.dump(m, f)
        os.replace(a.metrics + ".tmp", a.metrics)
    if not failure:
        print("%s: control passed" % name)
    return failure


def check(name, expect, rows, sizes, stresses):
    """0 when the modes (and offsets) hold; else the failure line."""
    met = [r for r in rows if r["mode"] != "none"]
    if not met:
        return "%s: FAILED: the hydraulic fracture met no natural fracture" % name
    for sy in stresses:  # a mode counts only where every mesh gives it
        for f in sorted({r["fracture"] for r in rows}):
            modes = {r["h"]: r["mode"] for r in rows if r["sigma_y"] == sy and r["fracture"] == f}
            if len(set(modes.values())) > 1:
                return "%s: FAILED: fracture %s at sigma_y %g MPa: the meshes disagree (%s)" % (
                    name, f, sy / 1e6, ", ".join("h %g: %s" % kv for kv in sorted(modes.items())))
    if expect == "crossed":
        bad = [r for r in met if r["mode"] != "crossed"]
        if bad or len(met) < len(rows):
            r = (bad or [x for x in rows if x["mode"] == "none"])[0]
            return "%s: FAILED: fracture %s (h %g) is %s, expected crossed (Renshaw-Pollard)" % (name, r["fracture"], r["h"], r["mode"])
    elif expect == "not-crossed":
        bad = [r for r in met if r["mode"] == "crossed"]
        if bad:
            return "%s: FAILED: fracture %s (h %g) is crossed, expected not (Gu-Weng)" % (name, bad[0]["fracture"], bad[0]["h"])
    else:  # the offset does not increase as sigma_x - sigma_y grows; the largest difference beats the smallest by 2h
        # A met NF the crack has not left by the end (dilated or arrested, no re-initiation) counts as an
        # infinite offset: the fluid stays in the NF.
        for h in sizes:
            off = []
            for sy in stresses:
                vals = [float(r["offset"]) if r["offset"] else (0.0 if r["mode"] == "crossed" else math.inf)
                        for r in rows if r["h"] == h and r["sigma_y"] == sy and r["mode"] != "none"]
                if not vals:
                    return "%s: FAILED: at sigma_y %g MPa, h %g the crack met no NF" % (name, sy / 1e6, h)
                off.append((rows[0]["sigma_x"] - sy, sum(vals) / len(vals)))
                print("%s: sigma_x - sigma_y %g MPa, h %g: mean offset %s" % (
                    name, off[-1][0] / 1e6, h, "none (no re-initiation)" if math.isinf(off[-1][1]) else "%.4f m" % off[-1][1]))
            off.sort()
            for (d0, o0), (d1, o1) in zip(off, off[1:]):
                if o1 > o0 + 1e-9:
                    return "%s: FAILED: h %g: the offset grows from %.3f to %.3f m as sigma_x - sigma_y goes %g -> %g MPa" % (
                        name, h, o0, o1, d0 / 1e6, d1 / 1e6)
            if not off[-1][1] < off[0][1] - 2 * h:
                return "%s: FAILED: h %g: offset %.3f m at the largest difference, not 2h below %.3f m at the smallest" % (
                    name, h, off[-1][1], off[0][1])
    print("%s: check passed (%s)" % (name, expect))
    return 0


if __name__ == "__main__":
    main()
