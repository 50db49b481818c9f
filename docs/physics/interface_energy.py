#!/usr/bin/env python3
"""The liquid's interfacial energies from `dropcal simulate` result folders (their
`config.toml` and `particles_final.csv`), by the energy route of `dropcal validate`
(src/validate/surface_energy.rs; docs/physics.md, finding 15). Each fluid particle's share of
the potential energy is m e(rho) (the Tait internal energy at its summation density) plus half
of each fluid pair's potential U(r) = -s h int_{r/h}^1 f, plus, on a wall, the whole of each
fluid-wall pair's potential (strength s_fw) and the boundary force's potential.

- A free drop (`--set wall.enabled=false --set fluid.g=0`): sigma_lv = (E - N eps) / (4 pi R^2),
  eps the mean share within R/2 of the centre, R the equimolar radius of that interior's density.
- A drop on the wall (g = 0, s_fn = s_fw): sigma_sl = sum over the column under the footprint's
  inner half, below X_CUT, of (share - eps) per column area, eps the mean share in the column
  between X_CUT and X_CUT + 2 Dx; printed for X_CUT = 4, 5, 6 Dx (the drop must be taller than
  8 Dx: 60 mg at ratios 0.3-0.7). With --sigma-lv S it also prints Young's angle with the
  liquid's own tensions, arccos(-sigma_sl / S) (the bare wall has no energy: sigma_sv = 0), and
  the fluid-wall pair energy per area (the mean-field work of adhesion at the measured layers).
Every line ends with the whole drop's potential energy E (the sum of the shares) and its kinetic
energy.

The core profile f(q) = c (q - q0)(1 - q)^2 only (`surface.core_ff`, `surface.core_fw` > 0), 3D.
Usage: interface_energy.py [--sigma-lv S] RUN_DIR..."""
import math
import sys
import tomllib

import numpy as np
from scipy.spatial import cKDTree


def potential(s, h, q0):
    c = 27.0 / (4.0 * (1.0 - q0) ** 3)

    def prim(q):
        return c * (q**4 / 4 - (2 + q0) * q**3 / 3 + (1 + 2 * q0) * q**2 / 2 - q0 * q)

    return lambda r: -s * h * (prim(1.0) - prim(np.minimum(r / h, 1.0)))


def shares(run):
    cfg = tomllib.load(open(f"{run}/config.toml", "rb"))
    sc, fl, sph, su, wl = cfg["scene"], cfg["fluid"], cfg["sph"], cfg["surface"], cfg["wall"]
    unit = {"mm-mg-ms": 1e-3, "si": 1.0}[su["s_unit"]]
    m, h, dx = sc["particle_mass_kg"], sph["h"], sc["dx_m"]
    rho0, g = fl["rho0"], fl["gamma"]
    b = fl["c"] ** 2 * rho0 / g
    a = np.genfromtxt(f"{run}/particles_final.csv", delimiter=",", names=True, dtype=None, encoding=None)
    f = a[a["kind"] == "fluid"]
    x = np.stack([f["x"], f["y"], f["z"]], 1)
    v = np.stack([f["vx"], f["vy"], f["vz"]], 1)
    rho = f["rho"]

    def prim(r):
        return (r / rho0) ** (g - 1) / ((g - 1) * rho0) + 1.0 / r

    share = m * b * (prim(rho) - prim(rho0))
    tree = cKDTree(x)
    pairs = tree.query_pairs(h, output_type="ndarray")
    u = potential(unit * su["s_ff"], h, su["core_ff"])(np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1))
    np.add.at(share, pairs[:, 0], 0.5 * u)
    np.add.at(share, pairs[:, 1], 0.5 * u)
    w = a[a["kind"] == "wall"]
    fw = 0.0
    if wl["enabled"] and len(w):
        wx = np.stack([w["x"], w["y"], w["z"]], 1)
        sp = tree.sparse_distance_matrix(cKDTree(wx), h, output_type="ndarray")
        ufw = potential(unit * su["s_fw"], h, su["core_fw"])(sp["v"])
        np.add.at(share, sp["i"], ufw)
        fw = np.zeros(len(x))
        np.add.at(fw, sp["i"], ufw)
        d, r0 = wl["boundary_d"], wl["boundary_r0_dx"] * dx
        if d > 0:
            q = r0 / np.maximum(x[:, 0], 0.01 * r0)
            share += np.where(x[:, 0] < r0, m * d * (q**12 / 12 - q**4 / 4 + 1 / 6), 0.0)
    kinetic = 0.5 * m * (v * v).sum()
    return x, rho, share, fw, m, dx, wl["enabled"], kinetic


args = sys.argv[1:]
sigma_lv = None
if args and args[0] == "--sigma-lv":
    sigma_lv = float(args[1])
    args = args[2:]
for run in args:
    x, rho, share, fw, m, dx, wall, kinetic = shares(run)
    energy = f"E {share.sum():.6e} J, kinetic {kinetic:.2e} J"

    if not wall:
        c = x.mean(0)
        r_eq = (3 * len(x) * m / (4 * math.pi * 1000.0)) ** (1 / 3)
        inner = np.linalg.norm(x - c, axis=1) < 0.5 * r_eq
        eps = share[inner].mean()
        radius = (3 * len(x) * m / rho[inner].mean() / (4 * math.pi)) ** (1 / 3)
        sigma = (share.sum() - len(x) * eps) / (4 * math.pi * radius**2)
        print(f"{run}: free drop, N {len(x)}, R {radius * 1e3:.3f} mm: sigma_lv {sigma:.4f} N/m; {energy}")
        continue
    foot = x[x[:, 0] < dx]
    centre = 0.5 * (foot[:, 1:].min(0) + foot[:, 1:].max(0))
    radius = np.linalg.norm(foot[:, 1:] - centre, axis=1).max()
    col = np.linalg.norm(x[:, 1:] - centre, axis=1) < 0.5 * radius
    area = math.pi * (0.5 * radius) ** 2
    depth = x[:, 0] / dx
    out = []
    for cut in (4, 5, 6):
        ref = col & (depth >= cut) & (depth < cut + 2)
        eps = share[ref].mean()
        out.append((share[col & (depth < cut)] - eps).sum() / area)
    line = (
        f"{run}: column {0.5 * radius / dx:.2f} Dx; sigma_sl {' / '.join(f'{s:.4f}' for s in out)} J/m^2 "
        f"(x_cut 4 / 5 / 6 Dx); fluid-wall pair energy {fw[col].sum() / area:.4f} J/m^2; {energy}"
    )
    if sigma_lv:
        s = float(np.mean(out))
        line += f"; Young with sigma_lv {sigma_lv}: {math.degrees(math.acos(max(-1, min(1, -s / sigma_lv)))):.1f} deg"
    print(line)
