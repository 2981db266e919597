#!/usr/bin/env python3
"""Pictures of an hf-nf case from its results files (out/*-results.h5): broken joints coloured by break
time, apertures and fracture pressure, at the contact with the first natural fracture and at the end;
with --frames, one PNG per output of the finest run (out/frames/, for an animation)."""
import argparse
import csv
import glob
import os
import shutil
import subprocess
import time
import sys

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402


ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


class Run:
    def __init__(self, path):
        self.path = path
        self.f = h5py.File(path, "r")
        m = self.f["model"]
        x, y = m["vertices/x"][:], m["vertices/y"][:]
        tv = m["triangles/vertex"][:].reshape(-1, 3)
        jt, je = m["joints/triangle"][:].reshape(-1, 2), m["joints/edge"][:].reshape(-1, 2)
        a, b = tv[jt[:, 0], je[:, 0]], tv[jt[:, 0], (je[:, 0] + 1) % 3]
        self.seg = np.stack([np.stack([x[a], y[a]], 1), np.stack([x[b], y[b]], 1)], 1)
        self.kind = m["joints/kind"][:]
        self.fseg_joint = m["fracture_segments/joint"][:]
        self.fnode_xy = np.stack([x[m["fracture_nodes/vertex"][:]], y[m["fracture_nodes/vertex"][:]]], 1)
        self.keys = sorted(self.f["series"].keys())
        self.times = [float(self.f["series"][k].attrs["time"]) for k in self.keys]
        self.box = (x.min(), x.max(), y.min(), y.max())

    def field(self, i, name):
        return self.f["series"][self.keys[i]][name][:]

    def draw(self, i, path):
        d, bt = self.field(i, "damage"), self.field(i, "break_time")
        ap = np.zeros(len(self.kind))
        ap[self.fseg_joint] = self.field(i, "aperture")
        p = self.field(i, "fracture_pressure")
        fig, axs = plt.subplots(1, 3, figsize=(15, 4.2), constrained_layout=True)
        nf = self.kind == 1
        rock = (self.kind != 1) & (d >= 1)
        for ax in axs:
            ax.add_collection(LineCollection(self.seg[nf], colors="0.55", linewidths=1.2))
            ax.set_xlim(self.box[0], self.box[1])
            ax.set_ylim(self.box[2], self.box[3])
            ax.set_aspect("equal")
            ax.set_xlabel("x [m]")
        axs[0].set_ylabel("y [m]")
        if rock.any():
            lc = LineCollection(self.seg[rock], array=bt[rock], cmap="viridis", linewidths=2)
            axs[0].add_collection(lc)
            fig.colorbar(lc, ax=axs[0], label="break time [s]", shrink=0.8)
        axs[0].set_title("broken rock joints (grey: natural fractures)")
        wet = ap > 0
        if wet.any():
            lc = LineCollection(self.seg[wet], array=ap[wet] * 1e3, cmap="magma_r", linewidths=2.5)
            axs[1].add_collection(lc)
            fig.colorbar(lc, ax=axs[1], label="aperture [mm]", shrink=0.8)
        axs[1].set_title("aperture")
        fl = self.field(i, "fracture_fluid") if "fracture_fluid" in self.f["series"][self.keys[i]] else p
        on = (fl > 0) & (p > 0)
        if on.any():
            sc = axs[2].scatter(self.fnode_xy[on, 0], self.fnode_xy[on, 1], c=p[on] / 1e6, s=6, cmap="plasma")
            fig.colorbar(sc, ax=axs[2], label="fracture pressure [MPa]", shrink=0.8)
        axs[2].set_title("fluid pressure")
        fig.suptitle("%s, t = %.4g s" % (os.path.basename(self.path).replace("-results.h5", ""), self.times[i]))
        fig.savefig(path + ".tmp.png", dpi=90)
        plt.close(fig)
        os.replace(path + ".tmp.png", path)


def overview(cases, path):
    """One panel per case: broken rock joints by break time and the natural fractures, at the end of
    the case's finest check run, titled with the modes of `hfdem-post interaction`."""
    fig, axs = plt.subplots(1, len(cases), figsize=(5 * len(cases), 4.2), constrained_layout=True)
    for ax, case in zip(np.atleast_1d(axs), cases):
        out = os.path.join(os.path.abspath(case), "out")
        runs = sorted(glob.glob(os.path.join(out, "*-sy*-h*-results.h5")))
        if not runs:
            sys.exit("hf-nf figures: no results in %s" % out)
        finest = min(runs, key=lambda r: float(r.rsplit("-h", 1)[1].split("-")[0]))
        r = Run(finest)
        i = len(r.keys) - 1
        d, bt = r.field(i, "damage"), r.field(i, "break_time")
        rock = (r.kind != 1) & (d >= 1)
        ax.add_collection(LineCollection(r.seg[r.kind == 1], colors="0.45", linewidths=1.5))
        lc = LineCollection(r.seg[rock], array=bt[rock], cmap="viridis", linewidths=2)
        ax.add_collection(lc)
        ax.set_xlim(r.box[0], r.box[1])
        ax.set_ylim(r.box[2], r.box[3])
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        csv_path = finest[: -len("-results.h5")] + "-interaction.csv"
        modes = [w["mode"] for w in csv.DictReader(open(csv_path))] if os.path.exists(csv_path) else []
        ax.set_title("%s: %s (t = %.3g s)" % (os.path.basename(os.path.abspath(case)), ", ".join(modes), r.times[i]))
        fig.colorbar(lc, ax=ax, label="break time [s]", shrink=0.7)
    fig.savefig(path + ".tmp.png", dpi=90)
    plt.close(fig)
    os.replace(path + ".tmp.png", path)
    print("hf-nf figures: %s" % path)


def offsets(summaries, path):
    """Offset against sigma_x - sigma_y, one marker per natural fracture and element size, from the runs'
    out/summary.csv files; an NF the crack never left (no re-initiation) sits on the top line."""
    rows = [r for f in summaries for r in csv.DictReader(open(f))]
    if not rows:
        sys.exit("hf-nf figures: no rows in %s" % ", ".join(summaries))
    finite = [float(r["offset"]) for r in rows if r["offset"]]
    top = 1.25 * max(finite + [0.02])
    fig, ax = plt.subplots(figsize=(5.5, 3.8), constrained_layout=True)
    for h in sorted({float(r["h"]) for r in rows}):
        for mode, mark in (("crossed", "o"), ("arrested", "s"), ("dilated", "^")):
            sel = [r for r in rows if float(r["h"]) == h and r["mode"] == mode]
            if sel:
                ax.scatter([float(r["stress_difference"]) / 1e6 for r in sel],
                           [100 * (float(r["offset"]) if r["offset"] else top) for r in sel],
                           marker=mark, s=45, alpha=0.8, label="%s, h = %g mm" % (mode, 1e3 * h))
        ax.axhline(100 * max(3 * h, 0.01), color="0.6", lw=0.8, ls=":")
    ax.axhline(100 * top, color="0.3", lw=0.8, ls="--")
    ax.text(ax.get_xlim()[0], 100 * top, " no re-initiation", va="bottom", fontsize=8)
    ax.set_xlabel(r"$\sigma_x - \sigma_y$ [MPa]")
    ax.set_ylabel("offset along the NF [cm]")
    ax.set_title("hf-nf-stress (60 deg): re-initiation offset (dotted: crossed below)", fontsize=10)
    ax.legend(fontsize=8)
    fig.savefig(path + ".tmp.png", dpi=100)
    plt.close(fig)
    os.replace(path + ".tmp.png", path)
    print("hf-nf figures: %s" % path)


def paraview(results, pictures, bindir, frames=""):
    """The ParaView pictures of one run (post/render_cracks.py under pvbatch): `pictures` maps a PNG path to
    an output time; `frames` a folder for one frame per output. Returns False (with a line) without pvbatch
    or xvfb-run."""
    pvbatch, xvfb = shutil.which("pvbatch"), shutil.which("xvfb-run")
    if not (pvbatch and xvfb):
        print("hf-nf figures: %s not found: no ParaView pictures (scripts/install-deps.sh --render installs "
              "xvfb; pvbatch comes with paraview)" % ("pvbatch" if not pvbatch else "xvfb-run"))
        return False
    vtk = results[: -len("-results.h5")] + "-vtk"
    r = subprocess.run([os.path.join(bindir, "hfdem-post"), "vtk", results, "-o", vtk], capture_output=True, text=True)
    if r.returncode:
        sys.exit("hf-nf figures: hfdem-post vtk %s failed: %s" % (results, r.stderr.strip().splitlines()[-1:]))
    script = os.path.join(ROOT, "post", "render_cracks.py")
    jobs = [([] if not frames else ["--frames", frames], png, t) for png, t in pictures.items()]
    for extra, png, t in jobs:
        cmd = [xvfb, "-a", "-s", "-screen 0 1280x1024x24", pvbatch, script, os.path.join(vtk, "results.pvd"), png,
               "--time", repr(t)] + extra
        for attempt in range(5):  # pvbatch under Xvfb now and then aborts in GLX before rendering: try again
            r = subprocess.run(cmd, capture_output=True, text=True)
            if r.returncode == 0 and os.path.exists(png):
                break
            time.sleep(2 + 2 * attempt)
        else:
            sys.exit("hf-nf figures: pvbatch render_cracks.py failed for %s: %s" % (
                png, " | ".join(r.stderr.strip().splitlines()[-2:])))
        print("hf-nf figures: %s (ParaView)" % os.path.relpath(png))
    return True


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--case", action="append", default=[], help="case folder (several with --overview)")
    ap.add_argument("--offsets", default="", help="PNG: offset against sigma_x - sigma_y from --summary files")
    ap.add_argument("--summary", action="append", default=[], help="an out/summary.csv (with --offsets)")
    ap.add_argument("--frames", action="store_true")
    ap.add_argument("--overview", default="", help="PNG: one panel per --case (the study's picture)")
    ap.add_argument("--paraview", action="store_true",
                    help="ParaView pictures too (post/render_cracks.py under pvbatch; with --frames, ParaView frames)")
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "bin"), help="folder of hfdem-post")
    a = ap.parse_args()
    if a.offsets:
        offsets(a.summary, a.offsets)
        return
    if not a.case:
        ap.error("--case is required")
    if a.overview:
        overview(a.case, a.overview)
        return
    a.case = a.case[0]
    out = os.path.join(os.path.abspath(a.case), "out")
    runs = sorted(glob.glob(os.path.join(out, "*-sy*-h*-results.h5")))
    if not runs:
        sys.exit("hf-nf figures: no results in %s (run `make` or `make full` first)" % out)
    if a.frames:
        finest = min(runs, key=lambda r: float(r.rsplit("-h", 1)[1].split("-")[0]))
        r = Run(finest)
        if a.paraview:
            paraview(finest, {os.path.join(out, "frames-pv-last.png"): r.times[-1]}, a.bin, os.path.join(out, "frames-pv"))
            return
        os.makedirs(os.path.join(out, "frames"), exist_ok=True)
        for i in range(len(r.keys)):
            r.draw(i, os.path.join(out, "frames", "frame-%04d.png" % i))
        print("hf-nf figures: %d frames of %s in %s/frames" % (len(r.keys), os.path.basename(finest), out))
        return
    for path in runs:
        r = Run(path)
        stem = path[: -len("-results.h5")]
        contact = [float(w["contact_time"]) for w in csv.DictReader(open(stem + "-interaction.csv")) if w["contact_time"]] \
            if os.path.exists(stem + "-interaction.csv") else []
        if contact:
            i = int(np.argmin([abs(t - min(contact)) for t in r.times]))
            r.draw(i, stem + "-contact.png")
        r.draw(len(r.keys) - 1, stem + "-end.png")
        print("hf-nf figures: %s-{contact,end}.png" % os.path.basename(stem))
        if a.paraview:
            pics = {stem + "-pv-end.png": r.times[-1]}
            if contact:
                pics[stem + "-pv-contact.png"] = r.times[i]
            if not paraview(path, pics, a.bin):
                a.paraview = False


if __name__ == "__main__":
    main()
