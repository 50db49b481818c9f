#!/usr/bin/env bash
# Seed ensembles of the stored (exact) and the lane form of the fluid forces, as the lane sums of
# the density were judged (docs/performance.md): 3D 10 and 30 mg of the main calibration's best
# point, seeds 1-5, each run on one thread, two runs at a time. From the repository root:
#   TMP=/tmp/lfe bash reports/lane-forces/ensemble.sh > reports/lane-forces/ensemble.txt
# Each line: mass, form, seed, θR, θA, status, the summary's wall_time_s and fluid-particle-steps/s.
set -u
BIN=./target/release/dropcal
CFG=reports/calibrate-3d-main/best.toml
mkdir -p "$TMP"
run() { # mass lanes seed
  local out=$TMP/m$1-$2-s$3
  $BIN simulate --dim 3 --mass $1 --config $CFG --set scene.seed=$3 --set sph.lane_forces=$2 \
    --threads 1 --out $out >/dev/null 2>&1
  python3 - "$out/summary.json" "$1" "$2" "$3" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
form = "lanes" if sys.argv[3] == "true" else "exact"
print(f"{sys.argv[2]:>3} mg {form:5} seed {sys.argv[4]}: θR {d['receding_deg']:.2f} θA {d['advancing_deg']:.2f} "
      f"{d['status']} wall {d['wall_time_s']:.1f} s {d['fluid_particle_steps_per_s']/1e6:.3f} M")
PY
}
for m in 10 30; do
  for s in 1 2 3 4 5; do
    run $m false $s > $TMP/line-$m-false-$s &
    run $m true $s > $TMP/line-$m-true-$s &
    wait
    cat $TMP/line-$m-false-$s $TMP/line-$m-true-$s
  done
done
python3 - "$TMP" <<'PY'
import glob, re, statistics as st, sys
rows = {}
for m in (10, 30):
    for form in ("false", "true"):
        r, a = [], []
        for s in range(1, 6):
            t = open(f"{sys.argv[1]}/line-{m}-{form}-{s}").read()
            r.append(float(re.search(r"θR (\S+)", t).group(1))); a.append(float(re.search(r"θA (\S+)", t).group(1)))
        se = lambda x: st.stdev(x) / len(x) ** 0.5
        name = "lanes" if form == "true" else "exact"
        print(f"{m} mg {name}: θR {st.mean(r):.2f} ± {se(r):.2f}° (sd {st.stdev(r):.2f}), θA {st.mean(a):.2f} ± {se(a):.2f}° (sd {st.stdev(a):.2f}) (mean ± standard error of 5 seeds)")
PY
