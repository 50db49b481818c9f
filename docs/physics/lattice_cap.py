#!/usr/bin/env python3
"""Spherical caps of a given angle and volume on the solver's cubic lattice (spacing Δx = 0.2 mm,
first layer Δx/2 from the wall's face x = 0, z up) at three sub-lattice offsets, as particle files
for `dropcal measure` (docs/physics.md, finding 14: the reader at the obtuse angles of ratio 0.3).
Usage: lattice_cap.py VOLUME_M3 OUTDIR THETA_DEG [THETA_DEG ...]; writes OUTDIR/cap<θ>-<offset>.csv."""
import math
import os
import sys

DX = 2e-4
OFFSETS = [(0.0, 0.0), (0.3, 0.6), (0.5, 0.5)]


def cap(theta_deg, volume, off):
    th = math.radians(theta_deg)
    r = (3 * volume / (math.pi * (2 - 3 * math.cos(th) + math.cos(th) ** 3))) ** (1 / 3)
    xc = -r * math.cos(th)  # the sphere's centre on the wall normal
    n = int(r / DX) + 3
    pts = []
    for i in range(2 * n):
        x = (i + 0.5) * DX
        for j in range(-n, n + 1):
            y = (j + off[0]) * DX
            for k in range(-n, n + 1):
                z = (k + off[1]) * DX
                if (x - xc) ** 2 + y * y + z * z < r * r:
                    pts.append((x, y, z))
    return pts, r * math.sin(th)


volume, out = float(sys.argv[1]), sys.argv[2]
os.makedirs(out, exist_ok=True)
for theta in map(float, sys.argv[3:]):
    for o, off in enumerate(OFFSETS):
        pts, a = cap(theta, volume, off)
        path = os.path.join(out, f"cap{theta:g}-{o}.csv")
        with open(path, "w") as f:
            f.write("x,y,z,kind\n")
            f.writelines(f"{x:.9e},{y:.9e},{z:.9e},fluid\n" for x, y, z in pts)
        print(f"{path}: {len(pts)} particles, contact radius {a * 1e3:.2f} mm")
