#!/usr/bin/env python3
"""Hard-physics stability suite (make stability; CTest label `stability`, a short subset in CI).

Every scene runs at real densities with the defaults, meshed and solved by the real tools. A scene
passes when the run either
  - completes with every summary number finite and no joint broken where the scene says none may break, or
  - stops with one error line that names where (a position) and when (t = ...) it failed.
It fails when a tool crashes, hangs past its time limit, writes NaN into its summary, or stops with a
message that does not say where and when. A completed scene whose balance is checked (BALANCED below,
all but one; docs/robustness.md) also fails when its energy balance error exceeds 1 %; the other
reports its own. The table goes to stdout and OUT/stability.csv.
"""
import argparse, csv, math, os, random, re, subprocess, sys, time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))

ROCK = """[rock]
density = 2700.0
young_modulus = 17.0e9
poisson_ratio = 0.2
tensile_strength = 5.0e6
cohesion = 2.0e7
fracture_energy_I = 1000.0
fracture_energy_II = 1.0e4
"""
SOFT_ROCK = ROCK.replace("young_modulus = 17.0e9", "young_modulus = 1.0e8").replace(
    "tensile_strength = 5.0e6", "tensile_strength = 1.0e6").replace("cohesion = 2.0e7", "cohesion = 2.0e6")
FLUID = "[fluid]\ndensity = 1000.0\nviscosity = 1.0e-3\nbulk_modulus = 2.2e9\n"
BOX = lambda w, h: f"[domain]\nrectangle = [{-w/2}, {-h/2}, {w/2}, {h/2}]\n"
FIXED = ('[[boundary]]\nside = "left"\nfix_x = true\n[[boundary]]\nside = "right"\nfix_x = true\n'
         '[[boundary]]\nside = "top"\nfix_y = true\n[[boundary]]\nside = "bottom"\nfix_y = true\n')
ROLLERS = '[[boundary]]\nside = "bottom"\nfix_y = true\n[[boundary]]\nbox = [-10.0, -10.0, 10.0, -0.999]\nfix_x = true\n'


def injection_scene(at=(0.0, 0.0), rate=1e-3, path=((-2.0, 0.0), (2.0, 0.0)), extra="", stress=5e6, box=(12.0, 12.0),
                    end=0.05):
    (x0, y0), (x1, y1) = path
    return (BOX(*box) + "[mesh]\nsize = 1.0\nfracture_size = 0.1\n[physics]\nfracture_flow = true\nmechanics = true\n"
            "fracturing = true\n" + FLUID + ROCK + f"[in_situ_stress]\nx = {stress}\ny = {stress}\n" +
            f"[[fracture_path]]\nfrom = [{x0}, {y0}]\nto = [{x1}, {y1}]\ntensile_strength = 0.5e6\nfracture_energy_I = 1.0\n" +
            extra + f"[[injection]]\nat = [{at[0]}, {at[1]}]\nrate = {rate}\n" + FIXED +
            f'[time]\nfracture_flow = "implicit"\nend = {end}\noutput_interval = {end / 5}\n')


def block_scene(mechanics="", load=5e6, extra="", physics="", end=0.01, size=0.1, boundaries=None):
    b = ROLLERS if boundaries is None else boundaries
    return (BOX(1.0, 2.0) + f"[mesh]\nsize = {size}\n[physics]\nmechanics = true\n" + physics + ROCK +
            "[mechanics]\n" + mechanics + extra + b + f'[[boundary]]\nside = "top"\ntraction = [0.0, {-load}]\n' +
            f"[time]\nend = {end}\noutput_interval = {end / 4}\n")


def random_fractures(n, seed=7, half=4.0):
    rnd = random.Random(seed)
    out = ""
    for _ in range(n):
        cx, cy = rnd.uniform(-half, half), rnd.uniform(-half, half)
        a, l = rnd.uniform(0, math.pi), rnd.uniform(0.4, 1.5)
        dx, dy = 0.5 * l * math.cos(a), 0.5 * l * math.sin(a)
        out += (f"[[fracture]]\nfrom = [{cx - dx:.4f}, {cy - dy:.4f}]\nto = [{cx + dx:.4f}, {cy + dy:.4f}]\n"
                'flow = "impervious"\n')
    return out


# name, scene, may any joint break (None: not checked), solver time limit [s], in the CI subset
SCENES = [
    ("water-filled-crack-1um", injection_scene(rate=1e-6, extra="", end=0.02).replace(
        "fracture_energy_I = 1.0\n", "fracture_energy_I = 1.0\naperture = 1e-6\n"), None, 300, True),
    ("injection-rate-x100", injection_scene(rate=1e-1, end=0.01), None, 300, False),
    ("injection-next-to-boundary", injection_scene(at=(5.5, 0.0), path=((4.0, 0.0), (6.0, 0.0)), end=0.02), None, 300,
     False),
    ("injection-at-a-crossing", injection_scene(
        extra='[[fracture]]\nfrom = [0.0, -2.0]\nto = [0.0, 2.0]\nflow = "conductive"\n', end=0.02), None, 300, False),
    ("joint-penalty-1e4", block_scene(mechanics="joint_penalty = 1.0e4\n", end=0.004), False, 300, True),
    ("in-situ-stress-50MPa", block_scene(extra="[in_situ_stress]\nx = 5.0e7\ny = 5.0e7\n", load=5e7, end=0.005), False,
     300, True),
    ("slivers-5-degrees", block_scene(extra='[[fracture]]\nfrom = [-0.5, -0.2]\nto = [0.5, 0.2]\nflow = "impervious"\n'
                                            '[[fracture]]\nfrom = [-0.5, -0.2]\nto = [0.5, 0.1125]\nflow = "impervious"\n',
                                      load=1e6, end=0.005), None, 300, True),
    ("50-random-natural-fractures", (BOX(10.0, 10.0) + "[mesh]\nsize = 0.5\n[physics]\nmechanics = true\n" + ROCK +
                                     "[in_situ_stress]\nx = 1.0e7\ny = 5.0e6\n[mechanics]\n" + random_fractures(50) +
                                     FIXED + "[time]\nend = 0.01\noutput_interval = 0.0025\n"), None, 600, False),
    ("frictionless-fractures-in-shear", block_scene(
        extra='[[fracture]]\nfrom = [-0.5, -0.5]\nto = [0.5, 0.3]\nflow = "impervious"\nfriction_angle = 0.0\n',
        load=1e6, end=0.005), None, 300, True),
    # A soft rock (1e8 Pa, f_t 1 MPa) on a stiff one (1e11 Pa, [[rock_zone]]), breakable, under a sudden 1 MPa top load.
    ("e-contrast-layer-1e8-1e11", block_scene(load=1e6, end=0.05, physics="fracturing = true\n",
                                               extra='[[rock_zone]]\nbox = [-1.0, -1.0, 1.0, 0.0]\nyoung_modulus = 1.0e11\n')
     .replace(ROCK, SOFT_ROCK), False, 300, True),
    ("sudden-load-on-a-free-body", block_scene(load=1e6, end=0.002, boundaries=""), False, 300, True),
    ("dynamic-regime-sudden-load", block_scene(mechanics='regime = "dynamic"\n', load=5e6, end=0.005), False, 300, True),
    # Undamped (dynamic, damping 0): a drifting integrator would pump energy in over 1e7 steps.
    ("long-run-1e7-steps-undamped", block_scene(mechanics='regime = "dynamic"\ndamping = 0.0\n', load=1e6, end=250.0,
                                                size=0.5), False, 900, False),
]

# Scenes whose balance is checked: all but one (docs/robustness.md). Not the water-filled crack: its fluid
# does 3.5 mJ/m of work, and the step-start rule on the wall pressure scatters it by about 1 % with the
# step (1.33 % at the default dt_safety). It reports its error.
BALANCED = {"injection-rate-x100", "injection-next-to-boundary", "injection-at-a-crossing", "joint-penalty-1e4",
            "in-situ-stress-50MPa", "slivers-5-degrees", "50-random-natural-fractures", "e-contrast-layer-1e8-1e11",
            "frictionless-fractures-in-shear", "sudden-load-on-a-free-body", "dynamic-regime-sudden-load",
            "long-run-1e7-steps-undamped"}
BALANCE_TOLERANCE = 0.01

WHERE = re.compile(r"\(\s*-?[\d.e+-]+,\s*-?[\d.e+-]+\)")
WHEN = re.compile(r"t = -?[\d.e+-]+ s")


def summary(path):
    import h5py
    with h5py.File(path, "r") as f:
        s = f["summary"].attrs
        return {k: (s[k].decode() if isinstance(s[k], bytes) else s[k]) for k in s}


def run_one(name, scene, may_break, limit, out, bindir):
    d = os.path.join(out, name)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, "scene.toml"), "w") as f:
        f.write(scene)
    model, results = os.path.join(d, "model.h5"), os.path.join(d, "results.h5")
    m = subprocess.run([os.path.join(bindir, "hfdem-mesh"), os.path.join(d, "scene.toml"), "-o", model, "--quiet"],
                       capture_output=True, text=True)
    if m.returncode != 0:
        return "FAIL", "hfdem-mesh: " + m.stderr.strip(), 0.0, None
    t0 = time.time()
    try:
        r = subprocess.run([os.path.join(bindir, "hfdem-solve"), model, "-o", results, "--no-progress", "--quiet"],
                           capture_output=True, text=True, timeout=limit)
    except subprocess.TimeoutExpired:
        return "FAIL", f"hfdem-solve ran past {limit} s", time.time() - t0, None
    wall = time.time() - t0
    err = r.stderr.strip().splitlines()
    if r.returncode == 0:
        s = summary(results)
        bad = [k for k, v in s.items() if isinstance(v, float) and not math.isfinite(v)]
        balance = s.get("energy_balance_error")
        if bad:
            return "FAIL", "completed with non-finite " + ", ".join(bad), wall, balance
        if may_break is False and s.get("broken_joints", 0) > 0:
            return "FAIL", f"completed, but {int(s['broken_joints'])} joints broke", wall, balance
        ke = s.get("kinetic_energy_ratio", -1)
        what = f"{int(s['steps'])} steps, kinetic/strain energy {ke:.2g}, broken joints " \
               f"{int(s.get('broken_joints', 0))}, energy balance error " + \
               ("n/a" if balance is None else f"{100 * balance:.3g} %") + \
               ("" if name in BALANCED else " (not checked)")
        if name in BALANCED and (balance is None or not balance <= BALANCE_TOLERANCE):
            return "FAIL", what + f" above {100 * BALANCE_TOLERANCE:g} %", wall, balance
        return "completed", what, wall, balance
    if r.returncode == 1 and len(err) == 1 and WHERE.search(err[0]) and WHEN.search(err[0]):
        return "stopped", err[0].replace("hfdem-solve: error: ", ""), wall, None
    return "FAIL", f"exit {r.returncode}: " + " | ".join(err[-3:]), wall, None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "bin"))
    ap.add_argument("--out", default=os.path.join(ROOT, "build", "stability"))
    ap.add_argument("--quick", action="store_true", help="the CI subset")
    ap.add_argument("--only", default="", help="comma-separated scene names")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rows, failed = [], 0
    for name, scene, may_break, limit, quick in SCENES:
        if a.quick and not quick:
            continue
        if a.only and name not in a.only.split(","):
            continue
        verdict, what, wall, balance = run_one(name, scene, may_break, limit, a.out, a.bin)
        failed += verdict == "FAIL"
        rows.append((name, verdict, f"{wall:.1f}", "" if balance is None else f"{balance:.3g}",
                     "yes" if name in BALANCED else "no", what))
        print(f"{'FAIL' if verdict == 'FAIL' else 'PASS'} stability {name}: {verdict} in {wall:.1f} s: {what}",
              flush=True)
    with open(os.path.join(a.out, "stability.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["scene", "verdict", "wall_s", "energy_balance_error", "balance_checked", "detail"])
        w.writerows(rows)
    print(f"stability: {len(rows) - failed} of {len(rows)} scenes passed (table in {a.out}/stability.csv)")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
