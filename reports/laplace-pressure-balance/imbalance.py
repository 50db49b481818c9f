#!/usr/bin/env python3
"""The free drops' mechanical imbalance P_mech - P_N(R/2) per mass, over the seeds of folders.

    python3 imbalance.py [--seeds S1,S2,...] FOLDER...
    python3 imbalance.py --paired A[,A2...] B[,B2...]
    python3 imbalance.py --contour [--seeds S1,S2,...] FOLDER...

Each FOLDER holds a `validation.json` of `validate --laplace` (one seed, or several with
`--seeds`: every seed's drops under `laplace_seeds.runs`). Prints, per drop mass, the number of
seeds read and mean +- standard error (sd/sqrt(n)) of P_mech - P_N(R/2), P_mech, P_N(R/2) and the
kinetic part P_kin (Pa). With `--seeds`, only the runs of those jitter seeds are read (a folder
of one seed: the `seed` of its config.toml); a seed's drop found in two folders is read once,
from the first. Masses are matched to 1e-6 mg (older plans wrote
33.749999999999986 for 33.75). With `--paired A B`: per mass, each seed's difference A - B of
the imbalance (the same seed's start run two ways, e.g. at two time steps) and their mean +-
standard error, over the seeds both sides hold (a side is a folder or comma-separated
folders). With `--contour` (records of a build that reads the tensor on the Irving-Kirkwood
contour too): per mass, the imbalance with P_N(R/2) at the pairs' ends and on the contour, the
contour's P_N(R/2)/P_mech, and sigma_V at the ends and on the contour against sigma_E (N/m).
Pure Python, on the committed records.
"""
import json
import math
import re
import sys


def seeded_runs(folder):
    v = json.load(open(f"{folder}/validation.json"))
    seeds = v.get("laplace_seeds")
    if seeds:
        pairs = list(zip(seeds["seeds"], seeds["runs"]))
    else:
        toml = open(f"{folder}/config.toml").read()
        seed = int(re.search(r"^seed = (\d+)$", toml, re.M).group(1))
        pairs = [(seed, v["laplace"])]
    return pairs


def runs_of(folder, only):
    return [(s, r) for s, r in seeded_runs(folder) if only is None or s in only]


def mean_se(xs):
    n = len(xs)
    mu = sum(xs) / n
    if n < 2:
        return mu, float("nan")
    sd = math.sqrt(sum((x - mu) ** 2 for x in xs) / (n - 1))
    return mu, sd / math.sqrt(n)


def imbalances(run):
    """{mass: P_mech - P_N(R/2)} of one run's stable drops that have a normal pressure"""
    return {
        round(d["mass_mg"], 6): d["p_mech_pa"] - d["p_normal_pa"]
        for d in run["drops"]
        if d.get("p_normal_pa") is not None and d.get("stable", True)
    }


def paired(a, b):
    runs_b = dict(p for f in b.split(",") for p in seeded_runs(f))
    diffs = {}
    for seed, run in (p for f in a.split(",") for p in seeded_runs(f)):
        if seed not in runs_b:
            continue
        ia, ib = imbalances(run), imbalances(runs_b[seed])
        for m in ia.keys() & ib.keys():
            diffs.setdefault(m, []).append((seed, ia[m] - ib[m]))
    print(f"| mass (mg) | seeds | each seed's (A − B) (Pa) | mean ± se (Pa) |")
    print("|---|---|---|---|")
    for m, xs in sorted(diffs.items()):
        mu, se = mean_se([x for _, x in xs])
        each = " / ".join(f"{s}: {x:+.2f}" for s, x in sorted(xs))
        print(f"| {m:g} | {len(xs)} | {each} | {mu:+.2f} ± {se:.2f} |")


def contour(by):
    print(
        "| mass (mg) | seeds | P_mech − P_N(R/2), ends (Pa) | on the contour (Pa) "
        "| contour P_N(R/2) / P_mech | σ_V, ends (N/m) | σ_V on the contour (N/m) | σ_E (N/m) |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for m, ds in sorted(by.items()):
        ds = [d for d in ds if d.get("p_normal_contour_pa") is not None]
        if not ds:
            continue
        cols = [
            mean_se([d["p_mech_pa"] - d["p_normal_pa"] for d in ds]),
            mean_se([d["p_mech_pa"] - d["p_normal_contour_pa"] for d in ds]),
            mean_se([d["p_normal_contour_pa"] / d["p_mech_pa"] for d in ds]),
            mean_se([d["sigma_virial"] for d in ds]),
            mean_se([d["sigma_virial_contour"] for d in ds]),
            mean_se([d["sigma_energy"] for d in ds]),
        ]
        fmt = [".2f", ".2f", ".3f", ".4f", ".4f", ".4f"]
        cells = " | ".join(f"{mu:{f}} ± {se:{f}}" for (mu, se), f in zip(cols, fmt))
        print(f"| {m:g} | {len(ds)} | {cells} |")


def main(argv):
    if argv[:1] == ["--paired"]:
        return paired(argv[1], argv[2])
    with_contour = argv[:1] == ["--contour"]
    if with_contour:
        argv = argv[1:]
    only = None
    if argv[:1] == ["--seeds"]:
        only, argv = {int(x) for x in argv[1].split(",")}, argv[2:]
    by, seen = {}, set()
    for folder in argv:
        for seed, run in runs_of(folder, only):
            for d in run["drops"]:
                if d.get("p_normal_pa") is None or not d.get("stable", True):
                    continue
                m = round(d["mass_mg"], 6)
                if (seed, m) in seen:
                    continue  # the same seed's drop in a second folder: read once
                seen.add((seed, m))
                by.setdefault(m, []).append(d)
    if with_contour:
        return contour(by)
    print("| mass (mg) | seeds | P_mech − P_N(R/2) (Pa) | P_mech (Pa) | P_N(R/2) (Pa) | P_kin (Pa) |")
    print("|---|---|---|---|---|---|")
    for m, ds in sorted(by.items()):
        cols = [
            mean_se([d["p_mech_pa"] - d["p_normal_pa"] for d in ds]),
            mean_se([d["p_mech_pa"] for d in ds]),
            mean_se([d["p_normal_pa"] for d in ds]),
            mean_se([d["p_kin_pa"] for d in ds]),
        ]
        cells = " | ".join(f"{mu:.2f} ± {se:.2f}" for mu, se in cols)
        print(f"| {m:g} | {len(ds)} | {cells} |")


if __name__ == "__main__":
    main(sys.argv[1:])
