#!/usr/bin/env python3
"""The pair potential's mean-field work of adhesion of a wall of lattice layers against the
liquid whose first layer sits x1 from the wall's face, over the liquid's own cohesion 2σ: the
factor κ(x1) in W/2σ = κ·s_fw/s_ff that Young's relation takes as 1 (docs/physics.md, finding
14). The fluid–wall profile is the repulsive core f(q) = c (q − q0)(1 − q)², q = r/h; the wall
is LAYERS lattice layers at depths (k + 1/2)Δx below the face (areal density 1/Δx² each); the
liquid is a continuum of density 1/Δx³ from x1 − Δx/2, as is the cohesion's. Exact polynomial
integrals, no sampling. Usage: layer_adhesion.py [H_OVER_DX=3] [Q0=0.3333] [LAYERS=4] [X1 ...]"""
import sys
from numpy.polynomial import Polynomial as Poly

args = sys.argv[1:]
h = float(args[0]) if len(args) > 0 else 3.0
q0 = float(args[1]) if len(args) > 1 else 0.3333
layers = int(args[2]) if len(args) > 2 else 4
x1s = [float(a) for a in args[3:]] or [0.42, 0.46, 0.50, 0.55, 0.62, 0.70]

c = 27.0 / (4.0 * (1.0 - q0) ** 3)
r = Poly([0.0, 1.0])
force = c * (r / h - q0) * (1.0 - r / h) ** 2  # attraction > 0, Δx = 1
phi = force.integ(lbnd=h)  # φ(r) = ∫_h^r F = −∫_r^h F: attraction lowers the energy
sheet_poly = -2.0 * 3.141592653589793 * (phi * r).integ(lbnd=h)  # Ψ(z) = 2π∫_z^h φ s ds: a point
# against a sheet of unit areal density at distance z
half_poly = -(sheet_poly.integ(lbnd=h))  # ∫_d^h Ψ: a point against a half-space from d ≥ 0


def half(d):
    """a point against a continuum half-space of unit density beginning at distance d ≥ 0"""
    return half_poly(d) if d < h else 0.0


cohesion = -(half_poly.integ(lbnd=h))(0.0)  # two half-spaces in contact: the energy −2σ/s
print(f"h = {h}Δx, core q0 = {q0}, {layers} wall layers; mean-field 2σ/s = {-cohesion:.4f}")
for x1 in x1s:
    # each wall layer (depth k + 1/2) against the liquid beginning x1 − 1/2 above the face
    w = sum(half(x1 - 0.5 + k + 0.5) for k in range(layers))
    print(f"first layer at {x1:.3f}Δx: κ = {w / cohesion:.3f}")
