#!/usr/bin/python3
"""The XDMF companion of the results (docs/formats.md, "XDMF companion"), end to end.

Meshes and solves a flow-only scene and a coupled mechanics scene, then parses each RESULTS.xdmf with
xml.etree and checks it against the HDF5: every DataItem names an existing dataset with the declared
Dimensions and NumberType, the connectivities index their geometry, every mesh field of every output is
there, one grid per output with the output's time. Also hfdem-post xdmf (written elsewhere, old results
without /xdmf through a sidecar, bad input). With --paraview, opens the companions in pvpython's XDMF
readers and compares field ranges at the last time with h5py (exit 77, skipped, without pvpython).
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

try:
    import h5py
    import numpy as np
except ImportError as e:  # CTest reads 77 as skipped
    print(f"skipped: {e}")
    sys.exit(77)

FLOW = """title = "xdmf flow"
[domain]
rectangle = [0.0, 0.0, 2.0, 2.0]
[mesh]
size = 0.5
[physics]
pore_flow = true
fracture_flow = true
[fluid]
bulk_modulus = 1e4
[[fracture]]
from = [0.5, 0.5]
to = [1.5, 1.5]
aperture = 1e-4
[[injection]]
at = [1.0, 1.0]
rate = 1e-5
[[boundary]]
side = "left"
pore_pressure = 1000.0
[[boundary]]
side = "right"
pore_pressure = 0.0
[time]
end = 1.0
output_interval = 0.25
"""

MECH = """title = "xdmf coupled"
[domain]
rectangle = [-2.0, -2.0, 2.0, 2.0]
[mesh]
size = 0.5
fracture_size = 0.2
[physics]
pore_flow = true
fracture_flow = true
mechanics = true
fracturing = true
[rock]
young_modulus = 10e9
tensile_strength = 1e6
permeability = 1e-20
[in_situ_stress]
x = 1e6
y = 1e6
[[fracture]]
from = [0.5, -1.5]
to = [1.5, -0.5]
aperture = 1e-4
[[fracture_path]]
from = [-1.0, 0.0]
to = [1.0, 0.0]
[[injection]]
at = [0.0, 0.0]
rate = 1e-3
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
end = 2e-3
output_interval = 1e-3
"""

# Field -> mesh of the companion; the rest (joint_slip, joint_shift, boundary_force,
# quasi_static_state) are not on a mesh.
MESH_OF = {"pore_pressure": "pore", "fracture_pressure": "fractures", "fracture_fluid": "fractures",
           "aperture": "fractures", "displacement_x": "solid", "displacement_y": "solid", "velocity_x": "solid",
           "velocity_y": "solid", "stress_xx": "solid", "stress_yy": "solid", "stress_xy": "solid",
           "damage": "joints", "break_time": "joints", "break_mode": "joints", "joint_work": "joints"}
DTYPE = {("Float", "8"): np.float64, ("Int", "4"): np.int32, ("Char", "1"): np.int8}


class Bad(Exception):
    pass


def need(cond, msg):
    if not cond:
        raise Bad(msg)


def run(args, ok=True):
    p = subprocess.run(args, capture_output=True, text=True)
    if ok and p.returncode != 0:
        sys.exit(f"FAIL: {' '.join(args)}: rc {p.returncode}\n{p.stderr}")
    return p


def solve(bin_dir, out, name, scene, *extra):
    with open(os.path.join(out, name + ".toml"), "w") as f:
        f.write(scene)
    model, res = os.path.join(out, name + "_model.h5"), os.path.join(out, name + ".h5")
    run([os.path.join(bin_dir, "hfdem-mesh"), os.path.join(out, name + ".toml"), "-o", model, "--quiet"])
    p = run([os.path.join(bin_dir, "hfdem-solve"), model, "-o", res, "--threads", "1", "--quiet", *extra], ok=False)
    if p.returncode not in (0, 130) or "warning" in p.stderr:  # 130: --max-steps stops as if interrupted
        sys.exit(f"FAIL: hfdem-solve {res}: rc {p.returncode}\n{p.stderr}")
    return res


def items(node):
    """The HDF DataItem leaves under `node`: (element, file, path, dims)."""
    out = []
    for d in node.iter("DataItem"):
        if d.get("ItemType") == "Function":
            kids = d.findall("DataItem")
            dims = tuple(int(v) for v in d.get("Dimensions").split())
            nargs = len(set(t for t in d.get("Function").replace(",", " ").replace("(", " ").replace(")", " ").split()
                            if t.startswith("$")))
            need(len(kids) == nargs, f"function {d.get('Function')}: {len(kids)} arguments")
            need(dims == (int(kids[0].get("Dimensions")), len(kids)), f"function dims {dims}")
            continue
        need(d.get("Format") == "HDF", f"DataItem format {d.get('Format')}")
        file, path = d.text.strip().split(":", 1)
        out.append((d, file, path, tuple(int(v) for v in d.get("Dimensions").split())))
    return out


def read(base, file, path, dims, elem, files):
    fn = os.path.normpath(os.path.join(base, file))
    need(os.path.isfile(fn), f"{file}: no such file")
    f = files.setdefault(fn, h5py.File(fn, "r"))
    need(path in f, f"{file}:{path}: no such dataset")
    ds = f[path]
    need(ds.shape == dims, f"{file}:{path}: shape {ds.shape}, declared {dims}")
    want = DTYPE.get((elem.get("NumberType"), elem.get("Precision")))
    need(want is not None and ds.dtype == want, f"{file}:{path}: {ds.dtype}, declared {elem.get('NumberType')}")
    return ds[()]


def check(xdmf, results, meshes, written=None):
    """Checks `xdmf` against `results`; raises Bad naming the first mismatch. Returns the referenced files.
    /xdmf must hold exactly what the meshes need, or those of `written` (by physics, under --fields)."""
    base = os.path.dirname(os.path.abspath(xdmf))
    files = {}
    r = h5py.File(results, "r")
    count = int(r["series"].attrs["count"])
    groups = [f"{i:06d}" for i in range(count)]
    times = [float(r["series"][g].attrs["time"]) for g in groups]
    dom = ET.parse(xdmf).getroot().find("Domain")
    cols = dom.findall("Grid")
    need([c.get("Name") for c in cols] == meshes, f"meshes {[c.get('Name') for c in cols]}, expected {meshes}")
    m = r["model"]
    for col in cols:
        name = col.get("Name")
        need(col.get("GridType") == "Collection" and col.get("CollectionType") == "Temporal", f"{name}: not temporal")
        grids = col.findall("Grid")
        need(len(grids) == count, f"{name}: {len(grids)} grids, /series@count = {count}")
        for g, grp, t in zip(grids, groups, times):
            need(float(g.find("Time").get("Value")) == t, f"{name}: time {g.find('Time').get('Value')} != {t}")
            topo, geo = g.find("Topology"), g.find("Geometry")
            need(geo.get("GeometryType") == "XY", f"{name}: geometry {geo.get('GeometryType')}")
            [(ge, gf, gp, gd)] = items(geo)
            xy = read(base, gf, gp, gd, ge, files)
            need(xy.ndim == 2 and xy.shape[1] == 2, f"{name}: geometry shape {xy.shape}")
            npts = xy.shape[0]
            [(te, tf, tp, td)] = items(topo)
            conn = read(base, tf, tp, td, te, files)
            per = {"Triangle": 3, "Polyline": int(topo.get("NodesPerElement", "0"))}[topo.get("TopologyType")]
            nel = int(topo.get("NumberOfElements"))
            need(per > 0 and conn.size == per * nel, f"{name}: {conn.size} connectivity entries for {nel} x {per}")
            need(conn.min() >= 0 and conn.max() < npts, f"{name}: connectivity outside [0, {npts})")
            seen = set()
            for a in g.findall("Attribute"):
                n = {"Node": npts, "Cell": nel}[a.get("Center")]
                for (e, f, p, d) in items(a):
                    v = read(base, f, p, d, e, files)
                    need(v.shape[0] == n, f"{name}/{a.get('Name')}: {v.shape[0]} values for {n} {a.get('Center')}s")
                    if p.startswith("/series/"):
                        need(p.split("/")[2] == grp, f"{name}/{a.get('Name')}: {p} in the grid of output {grp}")
                        seen.add(p.split("/")[3])
            want = {k for k in r["series"][grp] if MESH_OF.get(k) == name}
            need(seen == want, f"{name} at output {grp}: fields {sorted(seen)}, the file has {sorted(want)}")
    # The static datasets hold what their names say.
    geo_files = {fn for fn, f in files.items() if "xdmf" in f}
    need(len(geo_files) == 1, f"static datasets in {sorted(geo_files)}")
    x = files[geo_files.pop()]["xdmf"]
    needs = {"pore": {"pore_xy"}, "fractures": {"fracture_node_xy"}, "solid": {"corner_xy", "corner_id"},
             "joints": {"corner_xy", "joint_corner"}}
    want = set().union(*(needs[n] for n in (written or meshes)))
    need(set(x) == want, f"/xdmf holds {sorted(x)}, the meshes need {sorted(want)}")
    vx, vy = m["vertices/x"][()], m["vertices/y"][()]
    for ds, vertex in (("pore_xy", "pore_nodes/vertex"), ("corner_xy", "triangles/vertex"),
                       ("fracture_node_xy", "fracture_nodes/vertex")):
        v = m[vertex][()]
        need(ds not in x or np.array_equal(x[ds][()], np.stack([vx[v], vy[v]], 1)), f"xdmf/{ds} != vertices[{vertex}]")
    if "corner_id" in x:
        need(np.array_equal(x["corner_id"][()], np.arange(m["triangles/vertex"].shape[0])), "xdmf/corner_id")
    if "joint_corner" in x:
        jt, je = m["joints/triangle"][()][0::2], m["joints/edge"][()][0::2].astype(np.int64)
        jc = np.stack([3 * jt + je, 3 * jt + (je + 1) % 3], 1).ravel()
        need(np.array_equal(x["joint_corner"][()], jc), "xdmf/joint_corner")
    return sorted(files)


def expect_check_fails(xdmf, results, meshes, old, new, what):
    """A companion edited from `old` to `new` must fail the check (the check can fail)."""
    text = open(xdmf).read()
    assert old in text, f"{old!r} not in {xdmf}"
    bad = xdmf + ".bad.xdmf"
    with open(bad, "w") as f:
        f.write(text.replace(old, new, 1))
    try:
        check(bad, results, meshes)
    except Bad as e:
        print(f"  broken companion ({what}) fails as it should: {e}")
        return
    finally:
        os.remove(bad)
    sys.exit(f"FAIL: the check passed a companion with {what}")


def one_line_error(p, needle):
    err = p.stderr.strip().splitlines()
    assert p.returncode != 0, f"rc 0 for bad input ({needle})"
    assert len(err) == 1 and err[0].startswith("hfdem-post: error: ") and needle in err[0], p.stderr


def structure(bin_dir, out):
    post = os.path.join(bin_dir, "hfdem-post")
    flow, mech = solve(bin_dir, out, "flow", FLOW), solve(bin_dir, out, "mech", MECH)
    for res, meshes in ((flow, ["pore", "fractures"]), (mech, ["pore", "solid", "fractures", "joints"])):
        xdmf = res[:-3] + ".xdmf"
        assert os.path.isfile(xdmf), f"hfdem-solve wrote no {xdmf}"
        files = check(xdmf, res, meshes)
        assert files == [res], f"{xdmf} names {files}, expected only {res}"
        with h5py.File(res, "r") as r:
            assert "xdmf" in r, f"{res}: no /xdmf group"
            print(f"{os.path.basename(xdmf)}: {r['series'].attrs['count']} outputs, meshes {meshes}: ok")
        # hfdem-post writes the same text beside the results, and a relative reference from elsewhere.
        again = res[:-3] + ".again.xdmf"
        run([post, "xdmf", res, "-o", again])
        assert open(again).read() == open(xdmf).read(), f"{again} differs from the solver's {xdmf}"
        os.makedirs(os.path.join(out, "sub"), exist_ok=True)
        sub = os.path.join(out, "sub", os.path.basename(xdmf))
        run([post, "xdmf", res, "-o", sub])
        assert f'"HDF">../{os.path.basename(res)}:' in open(sub).read(), f"{sub}: no ../ reference"
        check(sub, res, meshes)
    with h5py.File(mech, "r") as r:
        nj = r["model/joints/kind"].shape[0]
    expect_check_fails(mech[:-3] + ".xdmf", mech, ["pore", "solid", "fractures", "joints"],
                       f'Dimensions="{nj}" NumberType="Float"', f'Dimensions="{nj + 1}" NumberType="Float"',
                       "a wrong Dimensions")
    expect_check_fails(mech[:-3] + ".xdmf", mech, ["pore", "solid", "fractures", "joints"],
                       'NumberType="Char" Precision="1"', 'NumberType="Int" Precision="4"', "a wrong NumberType")
    expect_check_fails(mech[:-3] + ".xdmf", mech, ["pore", "solid", "fractures", "joints"],
                       '/series/000002/damage', '/series/000001/damage', "a field of another output")
    expect_check_fails(flow[:-3] + ".xdmf", flow, ["pore", "fractures"],
                       'Time Value="0.25"', 'Time Value="0.3"', "a wrong time")

    # An interrupted run has its companion, and its restart a fresh one over the new file only.
    part = solve(bin_dir, out, "part", MECH, "--max-steps", "150")
    with h5py.File(part, "r") as r:
        n_part = int(r["series"].attrs["count"])
    with h5py.File(mech, "r") as r:
        n_full = int(r["series"].attrs["count"])
    assert 1 < n_part < n_full, (n_part, n_full)
    check(part[:-3] + ".xdmf", part, ["pore", "solid", "fractures", "joints"])
    again = os.path.join(out, "again.h5")
    run([os.path.join(bin_dir, "hfdem-solve"), "--restart", part, "-o", again, "--threads", "1", "--quiet"])
    files = check(os.path.join(out, "again.xdmf"), again, ["pore", "solid", "fractures", "joints"])
    assert files == [again], files
    with h5py.File(again, "r") as r, h5py.File(mech, "r") as full:
        n_again = int(r["series"].attrs["count"])
        t_end = float(full["series"][f"{n_full - 1:06d}"].attrs["time"])
        assert n_again > n_part and float(r["series"][f"{n_again - 1:06d}"].attrs["time"]) == t_end, n_again
    print(f"interrupted after {n_part} outputs, restarted to {n_again}: companions ok")
    # --fields: only the meshes of the fields written.
    sub = solve(bin_dir, out, "some", MECH, "--fields", "damage,aperture,fracture_pressure")
    check(sub[:-3] + ".xdmf", sub, ["fractures", "joints"], written=["pore", "solid", "fractures", "joints"])
    print("--fields damage,aperture,fracture_pressure: meshes fractures, joints: ok")

    # Results from before /xdmf: hfdem-post writes the static datasets to a sidecar.
    old = os.path.join(out, "old.h5")
    shutil.copyfile(mech, old)
    with h5py.File(old, "a") as f:
        del f["xdmf"]
    run([post, "xdmf", old])
    side = os.path.join(out, "old.geometry.h5")
    files = check(os.path.join(out, "old.xdmf"), old, ["pore", "solid", "fractures", "joints"])
    assert files == sorted([old, side]), files
    with h5py.File(side, "r") as f:
        assert f.attrs["kind"] == b"hfdem-xdmf-geometry" or f.attrs["kind"] == "hfdem-xdmf-geometry"
    print("old results: sidecar old.geometry.h5: ok")

    # Bad input: one line naming the file, non-zero exit, nothing written.
    text = os.path.join(out, "notes.h5")
    with open(text, "w") as f:
        f.write("not HDF5\n")
    one_line_error(run([post, "xdmf", text], ok=False), "notes.h5")
    assert not os.path.exists(os.path.join(out, "notes.xdmf"))
    one_line_error(run([post, "xdmf", os.path.join(out, "flow_model.h5")], ok=False), "flow_model.h5")
    one_line_error(run([post, "xdmf", flow, "-o", flow], ok=False), "flow.h5")
    one_line_error(run([post, "xdmf", flow, "-o", os.path.join(out, "no", "dir", "f.xdmf")], ok=False), "f.xdmf")
    one_line_error(run([post, "xdmf", flow, "--bogus", "1"], ok=False), "--bogus")
    left = [os.path.join(d, f) for d, _, fs in os.walk(out) for f in fs if f.endswith(".tmp")]
    assert not left, f"temporary files left: {left}"
    print("bad input: one-line errors: ok")


PV_SCRIPT = r"""
import json, sys
import paraview.simple as ps
from paraview import servermanager as sm
fn, reader = sys.argv[1], sys.argv[2]
r = ps.XDMFReader(FileNames=[fn]) if reader == "XDMFReader" else getattr(ps, reader)(FileName=fn)
ts = list(r.TimestepValues)
r.UpdatePipeline(ts[-1])
d = sm.Fetch(r)
blocks = []
it = d.NewIterator()
it.InitTraversal()
while not it.IsDoneWithTraversal():
    b = it.GetCurrentDataObject()
    arrays = {}
    for data, kind in ((b.GetPointData(), "P"), (b.GetCellData(), "C")):
        for k in range(data.GetNumberOfArrays()):
            a = data.GetArray(k)
            lo, hi = a.GetRange(0 if a.GetNumberOfComponents() == 1 else -1)  # -1: magnitude
            arrays[a.GetName()] = [kind, lo, hi, a.GetNumberOfComponents()]
    blocks.append({"points": b.GetNumberOfPoints(), "cells": b.GetNumberOfCells(), "arrays": arrays})
    it.GoToNextItem()
print("JSON " + json.dumps({"times": ts, "blocks": blocks}))
"""


def paraview(bin_dir, out):
    pv = shutil.which("pvpython") or ("/usr/bin/pvpython" if os.path.exists("/usr/bin/pvpython") else None)
    if not pv:
        print("pvpython not found: skipped")
        return 77
    script = os.path.join(out, "open_xdmf.py")
    with open(script, "w") as f:
        f.write(PV_SCRIPT)
    for name, scene in (("flow", FLOW), ("mech", MECH)):
        res = solve(bin_dir, out, name, scene)
        xdmf = os.path.abspath(res[:-3] + ".xdmf")  # Xdmf3 resolves data files against a path with a folder
        meshes = [g.get("Name") for g in ET.parse(xdmf).getroot().find("Domain").findall("Grid")]
        r = h5py.File(res, "r")
        m = r["model"]
        last = r["series"][f"{int(r['series'].attrs['count']) - 1:06d}"]
        times = [float(r["series"][g].attrs["time"]) for g in sorted(r["series"])]
        npts = {"pore": m["pore_nodes/vertex"].shape[0], "solid": m["triangles/vertex"].shape[0],
                "fractures": m["fracture_nodes/vertex"].shape[0], "joints": m["triangles/vertex"].shape[0]}
        ncells = {"pore": m["triangles/vertex"].shape[0] // 3, "solid": m["triangles/vertex"].shape[0] // 3,
                  "fractures": m["fracture_segments/joint"].shape[0], "joints": m["joints/kind"].shape[0]}
        for reader in ("XDMFReader", "Xdmf3ReaderT", "Xdmf3ReaderS"):
            p = subprocess.run([pv, "--force-offscreen-rendering", script, xdmf, reader], capture_output=True,
                               text=True, timeout=300)
            lines = [l for l in p.stdout.splitlines() if l.startswith("JSON ")]
            assert p.returncode == 0 and lines, f"pvpython {reader} {xdmf}: rc {p.returncode}\n{p.stderr[-2000:]}"
            got = json.loads(lines[-1][5:])
            assert np.allclose(got["times"], times, rtol=1e-12, atol=0), (reader, got["times"], times)
            assert len(got["blocks"]) == len(meshes), (reader, len(got["blocks"]), meshes)
            compared = 0
            for mesh, b in zip(meshes, got["blocks"]):
                assert b["points"] == npts[mesh] and b["cells"] == ncells[mesh], (reader, mesh, b["points"], b["cells"])
                for field, mm in MESH_OF.items():
                    if mm != mesh or field not in last:
                        continue
                    assert field in b["arrays"], f"{reader}: {mesh} has no {field} ({sorted(b['arrays'])})"
                    v = last[field][()]
                    lo, hi = b["arrays"][field][1:3]
                    scale = max(abs(v).max(), 1e-300)
                    assert abs(lo - v.min()) <= 1e-12 * scale and abs(hi - v.max()) <= 1e-12 * scale, \
                        f"{reader}: {mesh}/{field} range [{lo}, {hi}], h5py [{v.min()}, {v.max()}]"
                    compared += 1
                # The vectors (functions, which only the XDMF Reader evaluates): magnitude |(x, y)|.
                for vec in ("displacement", "velocity"):
                    if mesh != "solid" or reader != "XDMFReader":
                        continue
                    assert b["arrays"].get(vec, [0] * 4)[3] == 3, f"{reader}: no 3-component {vec}"
                    mag = np.hypot(last[vec + "_x"][()], last[vec + "_y"][()])
                    lo, hi = b["arrays"][vec][1:3]
                    assert abs(hi - mag.max()) <= 1e-12 * mag.max() and abs(lo - mag.min()) <= 1e-12 * mag.max(), \
                        f"{reader}: |{vec}| range [{lo}, {hi}], h5py [{mag.min()}, {mag.max()}]"
                    compared += 1
            want = 2 if name == "flow" else 15 + (2 if reader == "XDMFReader" else 0)
            assert compared == want, f"{reader}: {compared} fields compared, expected {want}"
            print(f"{name}.xdmf in ParaView's {reader}: {len(got['times'])} times, {compared} field ranges at "
                  f"t = {times[-1]:g} s equal to h5py's: ok")
    return 0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--paraview", action="store_true")
    a = ap.parse_args()
    shutil.rmtree(a.out, ignore_errors=True)
    os.makedirs(a.out)
    if a.paraview:
        return paraview(a.bin, a.out)
    try:
        structure(a.bin, a.out)
    except Bad as e:
        sys.exit(f"FAIL: {e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
