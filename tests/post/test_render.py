#!/usr/bin/env python3
"""post/render_cracks.py end to end: a small growth run (a crack grown anywhere from a starter, one natural
fracture), `hfdem-post vtk`, then the picture and the frames under pvbatch. Checks the PNG's size, that each
of its three panels is drawn (not blank), that --frames writes one frame per output and that a missing
series is one error line and a non-zero exit. Skipped (exit 77) without pvbatch or xvfb-run (CI has no X
server: scripts/install-deps.sh --render installs xvfb)."""
import argparse
import os
import shutil
import struct
import subprocess
import time
import sys
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))

SCENE = """title = "render test: growth anywhere from a starter, one natural fracture"
[domain]
rectangle = [-0.2, -0.15, 0.2, 0.15]
[mesh]
algorithm = "meshadapt"
size = 0.03
[[mesh.refine]]
box = [-0.2, -0.05, 0.2, 0.05]
size = 0.01
[[mesh.refine]]
box = [-0.15, -0.02, 0.15, 0.02]
size = 0.005
[physics]
fracture_flow = true
mechanics = true
fracturing = true
[fluid]
viscosity = 1.0e-3
bulk_modulus = 2.2e9
[rock]
density = 2700.0
young_modulus = 10.0e9
poisson_ratio = 0.2
tensile_strength = 3.0e6
cohesion = 1.0e7
friction_angle = 35.0
fracture_energy_I = 20.0
fracture_energy_II = 200.0
[in_situ_stress]
x = 8.0e6
y = 3.0e6
[mechanics]
growth = "anywhere"
mass_scaling = 100.0
[[fracture]]
from = [0.1, -0.1]
to = [0.1, 0.1]
aperture = 1.0e-6
[[fracture]]
from = [-0.01, 0.0]
to = [0.01, 0.0]
aperture = 1.0e-5
[[injection]]
at = [0.0, 0.0]
rate = 8.5e-4
[[boundary]]
side = "left"
fix_x = true
[[boundary]]
side = "right"
fix_x = true
[[boundary]]
side = "top"
fix_y = true
[[boundary]]
side = "bottom"
fix_y = true
[time]
fracture_flow = "implicit"
end = 0.012
output_interval = 0.004
"""


def png_rows(path):
    """Width, height and RGB rows of an 8-bit RGB or RGBA PNG (zlib only, no imaging library)."""
    with open(path, "rb") as f:
        data = f.read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path}: not a PNG"
    pos, idat, w = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, colour = struct.unpack(">IIBB", body[:10])
            assert depth == 8 and colour in (2, 6), f"{path}: depth {depth}, colour type {colour}"
            bpp = 3 if colour == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw, rows, prev = zlib.decompress(idat), [], bytearray(w * bpp)
    stride = w * bpp
    for y in range(h):
        ftype, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            if ftype == 1:
                line[i] = (line[i] + a) & 255
            elif ftype == 2:
                line[i] = (line[i] + b) & 255
            elif ftype == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif ftype == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    return w, h, bpp, rows


def coloured_pixels(rows, bpp, x0, x1):
    """Pixels in columns [x0, x1) that are neither grey nor white: the coloured lines and bars."""
    n = 0
    for r in rows:
        for x in range(x0, x1):
            red, green, blue = r[bpp * x], r[bpp * x + 1], r[bpp * x + 2]
            if max(red, green, blue) - min(red, green, blue) > 40:
                n += 1
    return n


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    pvbatch, xvfb = shutil.which("pvbatch"), shutil.which("xvfb-run")
    if not (pvbatch and xvfb):
        print(f"{'pvbatch' if not pvbatch else 'xvfb-run'} not found: skipped")
        return 77
    os.makedirs(a.out, exist_ok=True)
    scene, model, res, vtk = (os.path.join(a.out, n) for n in ("scene.toml", "model.h5", "results.h5", "vtk"))
    with open(scene, "w") as f:
        f.write(SCENE)
    for cmd in ([os.path.join(a.bin, "hfdem-mesh"), scene, "-o", model, "--quiet"],
                [os.path.join(a.bin, "hfdem-solve"), model, "-o", res, "--no-progress"],
                [os.path.join(a.bin, "hfdem-post"), "vtk", res, "-o", vtk]):
        r = subprocess.run(cmd, capture_output=True, text=True)
        assert r.returncode == 0, f"{' '.join(cmd)}: exit {r.returncode}\n{r.stderr[-2000:]}"
    script = os.path.join(ROOT, "post", "render_cracks.py")
    pvd = os.path.join(vtk, "results.pvd")

    def render(*args):
        cmd = [xvfb, "-a", "-s", "-screen 0 1280x1024x24", pvbatch, script] + list(args)
        for k in range(5):  # pvbatch under Xvfb now and then aborts in GLX before it renders (seen on a
            r = subprocess.run(cmd, capture_output=True, text=True)  # loaded machine): try again, later
            if r.returncode == 0 or "render_cracks:" in r.stdout + r.stderr:
                break
            time.sleep(2 + 2 * k)
        return r

    png = os.path.join(a.out, "cracks.png")
    r = render(pvd, png, "--size", "900,300")
    assert r.returncode == 0 and os.path.exists(png), f"render_cracks: exit {r.returncode}\n{r.stderr[-2000:]}"
    w, h, bpp, rows = png_rows(png)
    assert (w, h) == (900, 300), f"{png}: {w} x {h}, asked for 900 x 300"
    for k, name in enumerate(("break time", "aperture", "pressure")):  # above the colour bars (lower 25 %)
        n = coloured_pixels(rows[: int(0.72 * h)], bpp, k * w // 3, (k + 1) * w // 3)
        assert n > 100, f"{png}: the {name} panel has {n} coloured pixels above its bar: no crack drawn"
    print(f"render: {png} {w} x {h}, three panels drawn")

    frames = os.path.join(a.out, "frames")
    r = render(pvd, os.path.join(a.out, "last.png"), "--size", "600,200", "--frames", frames)
    assert r.returncode == 0, f"render_cracks --frames: exit {r.returncode}\n{r.stderr[-2000:]}"
    got = sorted(os.listdir(frames))
    assert got == [f"frame-{i:04d}.png" for i in range(4)], f"frames: {got} (4 outputs)"
    print(f"render: {len(got)} frames")

    r = render(os.path.join(a.out, "none.pvd"), os.path.join(a.out, "x.png"))
    lines = [ln for ln in (r.stdout + r.stderr).splitlines() if ln.startswith("render_cracks:")]
    assert r.returncode != 0 and lines and "no such file" in lines[0], f"missing series: exit {r.returncode}: {lines}"
    assert not os.path.exists(os.path.join(a.out, "x.png"))
    print("render: a missing series is one error line, exit", r.returncode)
    return 0


if __name__ == "__main__":
    sys.exit(main())
