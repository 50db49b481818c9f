"""Laplace fits of a validation's free drops against 1/R and against 1/r_t (pure Python).

Reads the free drops' table of each validation.md given and prints, per file: each drop's
R - r_t in lattice spacings, where r_t = R ((D - 1) sigma_V / (R P_N(R/2)))^(1/D) is the radius
at which the drop's measured anisotropy would hold its measured P_N(R/2)
(`validate::tension_radius_ratio`); the weighted (1/se^2) line of P_mech against 1/r_t and
against 1/R (slope / (D - 1) as a multiple of the mean-field sigma, intercept in Pa, with the
errors of the weighted fit, and those errors widened by the drops' scatter about the line,
sqrt(chi2_nu), as the rows of builds from ff6cf02 on do); against 1/(R - delta), delta the drops' mean R - r_t (the row
"against the surface of tension" of builds from finding 31 on, `validate::tension_line`); and
each drop's P_mech r_t / (D - 1) over the mean field.

    python3 tension_radius_fit.py D SIGMA_KB DX FILE...
    python3 tension_radius_fit.py 2 0.0720 9.88e-5 2d-seed*/validation.md
    python3 tension_radius_fit.py 3 0.0841 1.97e-4 3d-seed1/validation.md
    python3 tension_radius_fit.py --skip 1 3 0.0841 1.97e-4 3d-seed?/validation.md

`--skip K` leaves out each table's K smallest drops (the 3D plan's 16.875 mg drop is out of
mechanical balance at every seed; finding 31), and then prints the seeds' mean and sd of each
line's slope.
"""
import sys


def drops(path):
    table = open(path).read().split("## The free drops")[1]
    out = []
    for line in table.splitlines():
        if line.endswith("| yes |"):
            c = [x.strip() for x in line.split("|")[1:-1]]
            r = float(c[2]) * 1e-3
            pm, pm_se = [float(v) for v in c[6].split("±")]
            pn = float(c[7].split("±")[0])
            sv = float(c[11].split("±")[0])
            out.append((r, pm, pm_se, pn, sv))
    return out


def weighted_line(x, y, se):
    w = [1 / s**2 for s in se]
    sw = sum(w)
    mx = sum(a * b for a, b in zip(w, x)) / sw
    my = sum(a * b for a, b in zip(w, y)) / sw
    sxx = sum(a * (b - mx) ** 2 for a, b in zip(w, x))
    slope = sum(a * (b - mx) * (c - my) for a, b, c in zip(w, x, y)) / sxx
    return slope, my - slope * mx, (1 / sxx) ** 0.5, (1 / sw + mx * mx / sxx) ** 0.5


def chi2_nu(x, y, se, slope, intercept):
    """The reduced chi-square of the line over the points (NaN with two)."""
    if len(x) < 3:
        return float("nan")
    r = sum(((b - intercept - slope * a) / s) ** 2 for a, b, s in zip(x, y, se))
    return r / (len(x) - 2)


args = sys.argv[1:]
skip = 0
if args[0] == "--skip":
    skip, args = int(args[1]), args[2:]
dim, kb, dx = int(args[0]), float(args[1]), float(args[2])
slopes = ([], [], [])
for path in args[3:]:
    d = sorted(drops(path))[skip:]
    r_t = [r * ((dim - 1) * sv / (r * pn)) ** (1 / dim) for r, _, _, pn, sv in d]
    p, se = [x[1] for x in d], [x[2] for x in d]
    k = dim - 1
    fits = []
    delta = sum(x[0] - t for x, t in zip(d, r_t)) / len(d)
    for radii in (r_t, [x[0] for x in d], [x[0] - delta for x in d]):
        x = [1 / r for r in radii]
        s, p0, s_se, p0_se = weighted_line(x, p, se)
        c = chi2_nu(x, p, se, s, p0)
        wide = max(1.0, c**0.5) if c == c else float("nan")
        slopes[len(fits)].append(s / k / kb)
        fits.append(
            "%.3f ± %.3f (± %.3f with the scatter, chi2_nu %.1f), intercept %.1f ± %.1f Pa"
            % (s / k / kb, s_se / k / kb, wide * s_se / k / kb, c, p0, p0_se)
        )
    print(path)
    print("  R - r_t (dx):", " / ".join("%.2f" % ((x[0] - t) / dx) for x, t in zip(d, r_t)))
    print("  against 1/r_t: sigma", fits[0])
    print("  against 1/R:   sigma", fits[1])
    print("  against 1/(R - delta), delta %.2f dx: sigma %s" % (delta / dx, fits[2]))
    print("  P_mech r_t / (D - 1) / mean field:", " / ".join("%.3f" % (x[1] * t / k / kb) for x, t in zip(d, r_t)))
if skip and len(args) > 4:
    for name, v in zip(("1/r_t", "1/R", "1/(R - delta)"), slopes):
        m = sum(v) / len(v)
        sd = (sum((x - m) ** 2 for x in v) / (len(v) - 1)) ** 0.5
        print("over %d tables, against %s: mean %.3f, sd %.3f, se %.3f" % (len(v), name, m, sd, sd / len(v) ** 0.5))
