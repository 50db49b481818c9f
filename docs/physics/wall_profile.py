#!/usr/bin/env python3
"""The liquid's wall-normal number density under the inner half of a drop's footprint, read from
`particles_final.csv` files, and the pair potential's mean-field adhesion integrated over that
measured profile instead of over a continuum from x1 - Dx/2 (docs/physics/layer_adhesion.py;
docs/physics.md, finding 14). Prints per file: the first layer's mean distance x1 (Dx), the
areal occupancy of the first two layers (particles per Dx^2 in x < 0.8 and 0.8 <= x < 1.8; a
bulk lattice holds 1), the factor kappa of W/2sigma = kappa s_fw/s_ff from the profile and from
the continuum at x1, and the angle Young's relation gives with each, arccos(2 kappa ratio - 1).
The fluid-wall profile is the repulsive core f(q) = c (q - q0)(1 - q)^2, q = r/h, against
LAYERS = 4 lattice layers at depths (k + 1/2)Dx below the face x = 0.

Usage: wall_profile.py DX_M H_OVER_DX Q0 RATIO FILE..."""
import math
import sys

import numpy as np
from numpy.polynomial import Polynomial as Poly

dx = float(sys.argv[1])
h = float(sys.argv[2])
q0 = float(sys.argv[3])
ratio = float(sys.argv[4])
files = sys.argv[5:]
LAYERS = 4
BIN = 0.05  # histogram bin (Dx)

c = 27.0 / (4.0 * (1.0 - q0) ** 3)
r = Poly([0.0, 1.0])
force = c * (r / h - q0) * (1.0 - r / h) ** 2  # attraction > 0, Dx = 1
phi = force.integ(lbnd=h)  # the pair energy; attraction lowers it
sheet_poly = -2.0 * math.pi * (phi * r).integ(lbnd=h)  # a point against a sheet of unit density
half_poly = -(sheet_poly.integ(lbnd=h))  # a point against a half-space of unit density


def sheet(z):
    return sheet_poly(z) if z < h else 0.0


def half(d):
    return half_poly(d) if d < h else 0.0


two_sigma = (half_poly.integ(lbnd=h))(0.0)  # the liquid's mean-field 2 sigma / s (> 0)


def wall(x):
    """a fluid point at x above the face against the wall's layers"""
    return sum(sheet(x + k + 0.5) for k in range(LAYERS))


def young(kappa):
    v = 2.0 * kappa * ratio - 1.0
    return math.degrees(math.acos(max(-1.0, min(1.0, v))))


edges = np.arange(0.0, h + 0.5 + 1e-9, BIN)
mid = 0.5 * (edges[1:] + edges[:-1])
for f in files:
    a = np.genfromtxt(f, delimiter=",", names=True, dtype=None, encoding=None)
    fl = a[a["kind"] == "fluid"]
    x = np.stack([fl["x"], fl["y"], fl["z"]], 1) / dx
    foot = x[x[:, 0] < 1.0]
    centre = 0.5 * (foot[:, 1:].min(0) + foot[:, 1:].max(0))
    radius = np.linalg.norm(foot[:, 1:] - centre, axis=1).max()
    inner = x[np.linalg.norm(x[:, 1:] - centre, axis=1) < 0.5 * radius, 0]
    area = math.pi * (0.5 * radius) ** 2
    n = np.histogram(inner, edges)[0] / (BIN * area)
    k_profile = -sum(n[i] * BIN * wall(mid[i]) for i in range(len(mid))) / two_sigma
    x1 = inner[inner < 0.8].mean()
    k_cont = -sum(half(x1 + k) for k in range(LAYERS)) / two_sigma
    occ1 = (inner < 0.8).sum() / area
    occ2 = ((inner >= 0.8) & (inner < 1.8)).sum() / area
    print(
        f"{f}: {len(inner)} particles within {0.5 * radius:.2f}Dx; x1 {x1:.3f}Dx; "
        f"occupancy {occ1:.3f} / {occ2:.3f} per Dx^2; kappa {k_profile:.3f} (profile) "
        f"{k_cont:.3f} (continuum at x1); Young {young(k_profile):.1f} / {young(k_cont):.1f} deg"
    )
