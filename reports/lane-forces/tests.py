"""Two-sample tests of the lane-forces ensembles against the stored form's, from the per-run
lines the ensemble script leaves in its TMP folders (seeds 1-10):
    python3 reports/lane-forces/tests.py /tmp/lfe /tmp/lfp > reports/lane-forces/tests.txt
where /tmp/lfe holds the lanes' runs (ensemble.txt, ensemble-s6-10.txt) and /tmp/lfp the
round-off control's (control.txt); both hold the same stored-form lines. Needs scipy."""
import re
import sys

import numpy as np
from scipy import stats


def load(d, m, form, key):
    return np.array([float(re.search(key + r" (\S+)", open(f"{d}/line-{m}-{form}-{s}").read()).group(1))
                     for s in range(1, 11)])


lanes_dir, control_dir = sys.argv[1:3]
print("mass angle | stored mean ± se | form: mean diff, Welch p, paired p, correlation with the stored runs")
for m in (10, 30):
    for key in ("θR", "θA"):
        ex = load(lanes_dir, m, "false", key)
        se = ex.std(ddof=1) / len(ex) ** 0.5
        row = [f"{m} mg {key} | {ex.mean():.2f} ± {se:.2f}"]
        for name, d in (("lanes", lanes_dir), ("round-off control", control_dir)):
            b = load(d, m, "true", key)
            w = stats.ttest_ind(b, ex, equal_var=False)
            p = stats.ttest_rel(b, ex)
            row.append(f"{name}: {b.mean() - ex.mean():+.2f}°, p {w.pvalue:.3f}, paired p {p.pvalue:.3f}, "
                       f"r {np.corrcoef(b, ex)[0, 1]:+.2f}")
        print(" | ".join(row))
