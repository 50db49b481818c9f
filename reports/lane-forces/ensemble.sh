#!/usr/bin/env bash
# Seed ensembles of the stored (exact) and the lane form of the fluid forces, as the lane sums of
# the density were judged (docs/performance.md): 3D 10 and 30 mg of the main calibration's best
# point, seeds 1-5, each run on one thread, two runs at a time. From the repository root:
#   TMP=/tmp/lfe bash reports/lane-forces/ensemble.sh > reports/lane-forces/ensemble.txt
# SEEDS="6 7 8 9 10" runs other seeds (default 1-5); SUMMARY_SEEDS names the seeds the closing
# summary reads from $TMP (default: SEEDS), so a second batch can be summarised with the first.
# Each line: mass, form, seed, θR, θA, status, the summary's wall_time_s and fluid-particle-steps/s.
# FORM="scene.jitter=0.050000000001" LABEL=perturbed compares the stored form with itself from
# starts moved by a round-off's size (a control: what rounding alone does to an ensemble);
# REUSE_STORED=1 with TMP holding a finished run's lines re-uses its stored-form lines.
set -u
FORM=${FORM:-sph.lane_forces=true}
LABEL=${LABEL:-lanes}
SEEDS=${SEEDS:-1 2 3 4 5}
SUMMARY_SEEDS=${SUMMARY_SEEDS:-$SEEDS}
BIN=./target/release/dropcal
CFG=reports/calibrate-3d-main/best.toml
mkdir -p "$TMP"
run() { # mass lanes seed
  local out=$TMP/m$1-$2-s$3
  local form=""; [ "$2" = true ] && form="--set $FORM"
  $BIN simulate --dim 3 --mass $1 --config $CFG --set scene.seed=$3 $form \
    --threads 1 --out $out >/dev/null 2>&1
  LABEL=$LABEL python3 - "$out/summary.json" "$1" "$2" "$3" <<'PY'
import json, os, sys
d = json.load(open(sys.argv[1]))
form = os.environ["LABEL"] if sys.argv[3] == "true" else "exact"
print(f"{sys.argv[2]:>3} mg {form:5} seed {sys.argv[4]}: θR {d['receding_deg']:.2f} θA {d['advancing_deg']:.2f} "
      f"{d['status']} wall {d['wall_time_s']:.1f} s {d['fluid_particle_steps_per_s']/1e6:.3f} M")
PY
}
if [ -n "${REUSE_STORED:-}" ]; then
  # the stored form's lines are already in $TMP (a run of this script with the same seeds):
  # only the other form runs, two seeds at a time
  for m in 10 30; do
    set -- $SEEDS
    while [ $# -gt 0 ]; do
      run $m true $1 > $TMP/line-$m-true-$1 &
      [ $# -gt 1 ] && run $m true $2 > $TMP/line-$m-true-$2 &
      wait
      cat $TMP/line-$m-false-$1 $TMP/line-$m-true-$1
      [ $# -gt 1 ] && cat $TMP/line-$m-false-$2 $TMP/line-$m-true-$2 && shift
      shift
    done
  done
else
  for m in 10 30; do
    for s in $SEEDS; do
      run $m false $s > $TMP/line-$m-false-$s &
      run $m true $s > $TMP/line-$m-true-$s &
      wait
      cat $TMP/line-$m-false-$s $TMP/line-$m-true-$s
    done
  done
fi
LABEL=$LABEL python3 - "$TMP" $SUMMARY_SEEDS <<'PY'
import os, re, statistics as st, sys
seeds = [int(x) for x in sys.argv[2:]]
for m in (10, 30):
    for form in ("false", "true"):
        r, a = [], []
        for s in seeds:
            t = open(f"{sys.argv[1]}/line-{m}-{form}-{s}").read()
            r.append(float(re.search(r"θR (\S+)", t).group(1))); a.append(float(re.search(r"θA (\S+)", t).group(1)))
        se = lambda x: st.stdev(x) / len(x) ** 0.5
        name = os.environ["LABEL"] if form == "true" else "exact"
        print(f"{m} mg {name}: θR {st.mean(r):.2f} ± {se(r):.2f}° (sd {st.stdev(r):.2f}), θA {st.mean(a):.2f} ± {se(a):.2f}° (sd {st.stdev(a):.2f}) (mean ± standard error of {len(seeds)} seeds)")
PY
