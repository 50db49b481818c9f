#!/usr/bin/env python3
"""The mean-field tension with the liquid's own pair correlation, from `dropcal simulate` result
folders of free drops (`--set wall.enabled=false --set fluid.g=0`; their `config.toml` and
`particles_final.csv`); docs/physics.md, finding 16.

`dropcal validate`'s mean-field sigma (src/validate/mean_field.rs) is the Kirkwood-Buff
(Fowler) integral with a uniform pair density, g(r) = 1: (pi n^2 / 8) int s f(r/h) r^4 dr in 3D,
(n^2 / 3) int s f(r/h) r^3 dr in 2D, n = 1/dx^D. A particle liquid has g(r) ~ 0 below about
one spacing, where the profile f is largest (the thesis's cosine) or repulsive (a core), so its
pairs weight f differently. The same integral with the measured g(r) of the drop's interior
(every particle within R/2 of the centre, R the radius of the drop's volume N dx^D) is, as a
fraction of the uniform one,
    K = <sum_j f(r_ij/h) (r_ij/h)^2> / (S_D n h^D M_{D+1}),   S_3 = 4 pi, S_2 = 2 pi,
M_k = int_0^1 q^k f(q) dq, the average over the interior particles i, the sum over all fluid
particles j within h. K = 1 on a uniform pair density; the energy route of `validate` (sigma_E)
is the tension the liquid has, so sigma_E / sigma_mf against K tests whether the pair
correlation is what separates them. Profiles: the thesis's cos(pi q / 2), Tartakovsky-Meakin's
-cos(3 pi q / 2), the core c (q - q0)(1 - q)^2 (`surface.core_ff` > 0).
Usage: pair_correlation.py RUN_DIR..."""
import math
import sys
import tomllib

import numpy as np
from scipy.spatial import cKDTree


def profile(su):
    q0 = su.get("core_ff", 0.0)
    if q0 > 0.0:
        c = 27.0 / (4.0 * (1.0 - q0) ** 3)
        return lambda q: c * (q - q0) * (1.0 - q) ** 2
    if su["profile"] == "thesis":
        return lambda q: np.cos(0.5 * math.pi * q)
    return lambda q: -np.cos(1.5 * math.pi * q)


def correlation_factor(run):
    cfg = tomllib.load(open(f"{run}/config.toml", "rb"))
    dim, h = cfg["scene"]["dim"], cfg["sph"]["h"]
    dx = cfg["scene"]["dx_m"] or h / cfg["sph"]["h_over_dx"]
    f = profile(cfg["surface"])
    a = np.genfromtxt(f"{run}/particles_final.csv", delimiter=",", names=True, dtype=None, encoding=None)
    a = a[a["kind"] == "fluid"]
    x = np.stack([a[c] for c in ("x", "y", "z")[:dim]], 1)
    n = dx**-dim
    radius = (len(x) * dx**dim / (4.0 / 3.0 * math.pi)) ** (1 / 3) if dim == 3 else math.sqrt(len(x) * dx**2 / math.pi)
    centre = x.mean(0)
    interior = np.flatnonzero(np.linalg.norm(x - centre, axis=1) < 0.5 * radius)
    tree = cKDTree(x)
    total, counts = 0.0, []
    for i in interior:
        js = [j for j in tree.query_ball_point(x[i], h) if j != i]
        q = np.linalg.norm(x[js] - x[i], axis=1) / h
        total += np.sum(f(q) * q**2)
        counts.append(len(js))
    qs = (np.arange(20000) + 0.5) / 20000
    moment = np.mean(qs ** (dim + 1) * f(qs))
    shell = 4.0 * math.pi if dim == 3 else 2.0 * math.pi
    k = total / len(interior) / (shell * n * h**dim * moment)
    # the nearest neighbour distances of the interior (where g(r) rises)
    d1, _ = tree.query(x[interior], k=2)
    print(f"{run}: {dim}D, {len(x)} particles, interior {len(interior)} (within {0.5 * radius / dx:.1f} dx), "
          f"{np.mean(counts):.1f} neighbours within h each (uniform: {n * (4 / 3 * math.pi if dim == 3 else math.pi) * h**dim - 1:.1f}), "
          f"nearest neighbour {np.mean(d1[:, 1]) / dx:.3f} dx (min {np.min(d1[:, 1]) / dx:.3f}); K = {k:.4f}")


for run in sys.argv[1:]:
    correlation_factor(run)
