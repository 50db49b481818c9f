"""Where a free drop's centre pressure comes from (pure Python; docs/physics.md, finding 34).

An anisotropy of sigma_V * S(R) acting at the radius r_t holds the normal pressure
P_N(R/2) = (D - 1) sigma_V R^(D-1) / r_t^D inside it (`validate::tension_radius_ratio`), so each
drop's centre reading splits exactly into three factors:

    P_mech R / (D - 1) = sigma_V * (R / r_t)^D * P_mech / P_N(R/2)

the tension its surface carries, the radius at which it acts, and the drop's mechanical
imbalance. This prints, per drop mass, the mean and sd over the given records of each factor
(the first and second as multiples of the mean-field sigma) and of R - r_t in lattice spacings.

    python3 centre_decomposition.py DIR[:MASS,MASS...] ...
    python3 centre_decomposition.py 2d-seeds10
    python3 centre_decomposition.py 3d-seed1:33.75,67.5,135 3d270-seed1:270 3d-seed2:33.75,67.5,135 3d270-seed2:270

Each DIR is a `validate --laplace` folder (its config.toml's scene.dx_m and its validation.json: the first seed's drops, or every
seed's of a `--seeds N` job); MASS,... keeps only those drops (mg, to 1e-6).
"""
import json
import statistics
import sys
import tomllib


def records(arg):
    path, _, masses = arg.partition(":")
    want = [float(m) for m in masses.split(",")] if masses else None
    v = json.load(open(f"{path}/validation.json"))
    scene = tomllib.load(open(f"{path}/config.toml", "rb"))["scene"]
    dx = scene["dx_m"]
    runs = v["laplace_seeds"]["runs"] if v.get("laplace_seeds") else [v["laplace"]]
    for run in runs:
        for d in run["drops"]:
            if want is None or any(abs(d["mass_mg"] - m) < 1e-6 for m in want):
                yield v["dim"], run["sigma_kb"], dx, d


def factors(dim, kb, dx, d):
    r, p, pn, sv = d["radius_m"], d["p_mech_pa"], d["p_normal_pa"], d["sigma_virial"]
    rt = r * ((dim - 1) * sv / (r * pn)) ** (1.0 / dim)
    return (p * r / (dim - 1) / kb, sv / kb, (r / rt) ** dim, p / pn, (r - rt) / dx)


def main(args):
    if not args:
        sys.exit(__doc__)
    by_mass = {}
    for arg in args:
        for dim, kb, dx, d in records(arg):
            if d["stable"]:
                by_mass.setdefault(round(d["mass_mg"], 6), []).append(factors(dim, kb, dx, d))
    names = ["P_mech R/(D-1)", "sigma_V", "(R/r_t)^D", "P_mech/P_N(R/2)", "R - r_t (dx)"]
    print("| mass (mg) | drops | " + " | ".join(names) + " |")
    print("|---" * (len(names) + 2) + "|")
    for m in sorted(by_mass):
        rows = by_mass[m]
        cells = []
        for k in range(len(names)):
            x = [r[k] for r in rows]
            sd = statistics.stdev(x) if len(x) > 1 else float("nan")
            cells.append(f"{statistics.mean(x):.3f} ± {sd:.3f}")
        print(f"| {m:g} | {len(rows)} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main(sys.argv[1:])
