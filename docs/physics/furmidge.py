#!/usr/bin/env python3
"""Furmidge's retention factor k = m g / (σ w (cos θR − cos θA)) of 3D `dropcal simulate` folders,
taken the way `dropcal validate` takes it (src/validate/retention.rs): w the lateral (y) extent of
the fluid particles within Δx of the wall (x < Δx) plus Δx, m the fluid particles' mass, θR and
θA the summary's. σ is passed (validate uses the free drops' σ_E).
Usage: furmidge.py SIGMA_N_PER_M DIR [DIR ...]."""
import csv, json, math, sys, tomllib

sigma = float(sys.argv[1])
for d in sys.argv[2:]:
    cfg = tomllib.load(open(f"{d}/config.toml", "rb"))
    dx, m, g = cfg["scene"]["dx_m"], cfg["scene"]["particle_mass_kg"], cfg["fluid"]["g"]
    rows = [r for r in csv.DictReader(open(f"{d}/particles_final.csv")) if r["kind"] == "fluid"]
    ys = [float(r["y"]) for r in rows if float(r["x"]) < dx]
    w = max(ys) - min(ys) + dx
    s = json.load(open(f"{d}/summary.json"))
    tr, ta = s["receding_deg"], s["advancing_deg"]
    dcos = math.cos(math.radians(tr)) - math.cos(math.radians(ta))
    k = len(rows) * m * g / (sigma * w * dcos)
    print(f"{d}: {s['status']}; θR {tr:.1f}°, θA {ta:.1f}°, w {w * 1e3:.2f} mm, "
          f"cos θR − cos θA {dcos:.3f}, k {k:.2f}")
