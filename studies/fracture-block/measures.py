"""Outflow through the block's right side and its effective permeability (studies/fracture-block).

Darcy flux of the steady pore pressure, linear on each triangle, through the boundary edges of a
side: q = -(k/mu) grad p . n per unit thickness. The inflow on the left side is computed the same
way; their mismatch (`balance`) tells how far the P1 gradient at the wall is from the conservative
fluxes of the solve (a few per cent on this mesh).
"""
import h5py
import numpy as np

LEFT, RIGHT = 0, 1  # /boundary_edges/side (docs/formats.md)


def side_flux(model, p, side):
    x, y = model["vertices/x"][:], model["vertices/y"][:]
    tv = model["triangles/vertex"][:].reshape(-1, 3)
    tp = model["triangles/pore_node"][:].reshape(-1, 3)
    k = model["parameters"].attrs["permeability"]
    mu = model["parameters"].attrs["viscosity"]
    be = model["boundary_edges"]
    sel = be["side"][:] == side
    q = 0.0
    for t, e in zip(be["triangle"][:][sel], be["edge"][:][sel]):
        v, pn = tv[t], tp[t]
        X, Y, P = x[v], y[v], p[pn]
        # gradient of the linear interpolant
        a = np.array([[X[1] - X[0], Y[1] - Y[0]], [X[2] - X[0], Y[2] - Y[0]]])
        g = np.linalg.solve(a, [P[1] - P[0], P[2] - P[0]])
        i, j = e, (e + 1) % 3
        tx, ty = X[j] - X[i], Y[j] - Y[i]
        length = np.hypot(tx, ty)
        n = np.array([ty, -tx]) / length
        c = np.array([X.mean(), Y.mean()])
        if np.dot(n, c - [X[i], Y[i]]) > 0:
            n = -n  # outward
        q += -(k / mu) * float(np.dot(g, n)) * length
    return q


def measures(results, params):
    with h5py.File(results, "r") as f:
        m = f["model"]
        last = sorted(f["series"])[-1]
        p = f["series"][last]["pore_pressure"][:]
        out = side_flux(m, p, RIGHT)
        inflow = -side_flux(m, p, LEFT)
        x, y = m["vertices/x"][:], m["vertices/y"][:]
        width, height = x.max() - x.min(), y.max() - y.min()
        k = m["parameters"].attrs["permeability"]
        mu = m["parameters"].attrs["viscosity"]
        dp = p.max() - p.min()
    k_eff = out * mu * width / (dp * height)
    return {"outflow": out, "inflow": inflow, "balance": (inflow - out) / max(abs(out), 1e-300),
            "k_eff": k_eff, "k_eff_ratio": k_eff / k}
