#!/usr/bin/env bash
# End-to-end A/B of two builds for the throughput issue, alternating old and new on the same
# machine: OLD=path/to/old/dropcal TMP=/tmp bash reports/throughput/ab.sh > reports/throughput/ab.txt
# (from the repository root; the new build is ./target/release/dropcal). Each line: build,
# scene, threads, steps/s and fluid-particle-steps/s of `simulate`'s own summary (the step
# loop's wall time), then whether the two builds' final particle files are identical.
# The ensemble lines run two one-thread simulations at once (seeds 1 and 2) and divide the
# fluid-particle-steps of both by the wall time of the pair.
# Two forms of one build instead of two builds: OLD=./target/release/dropcal and
# NEW_SET="sph.lane_forces=true" (a --set added to the new side's runs; OLD_SET likewise), with
# SCENES naming the scenes to run (default all; the Wendland scenes reject the lane form).
set -u
NEW=./target/release/dropcal
SCENES=${SCENES:-3d-10mg 3d-30mg 2d-10mg 2d-10mg-w3 3d-10mg-w3}
OLD_SET=${OLD_SET:-}
NEW_SET=${NEW_SET:-}
wanted() { [[ " $SCENES " == *" $1 "* ]]; }
extra() { # label: the --set of that side, if any
  local set=$OLD_SET; [ "$1" = new ] && set=$NEW_SET
  [ -n "$set" ] && echo "--set $set"
}
one() { # bin label name dim mass t_end threads extra...
  local bin=$1 label=$2 name=$3 dim=$4 mass=$5 tend=$6 th=$7; shift 7
  wanted $name || return 0
  set -- "$@" $(extra $label)
  local out=$TMP/tp-$label-$name-$th
  $bin simulate --dim $dim --mass $mass "$@" --set run.t_end=$tend --threads $th --out $out >/dev/null 2>&1
  python3 - "$out/summary.json" "$label" "$name" "$th" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
print(f"{sys.argv[2]:3} {sys.argv[3]:14} threads={sys.argv[4]} fluid={d['n_fluid']:5} steps={d['steps']:6} "
      f"steps/s={d['steps_per_s']:9.1f} fluid-particle-steps/s={d['fluid_particle_steps_per_s']/1e6:.3f} M")
PY
}
pair() { # bin label name dim mass t_end extra...: two one-thread runs at once
  local bin=$1 label=$2 name=$3 dim=$4 mass=$5 tend=$6; shift 6
  wanted $name || return 0
  set -- "$@" $(extra $label)
  local t0=$(date +%s.%N)
  for s in 1 2; do
    $bin simulate --dim $dim --mass $mass "$@" --set run.t_end=$tend --set scene.seed=$s --threads 1 \
      --out $TMP/tp-$label-$name-ens$s >/dev/null 2>&1 &
  done
  wait
  local t1=$(date +%s.%N)
  python3 - $TMP/tp-$label-$name-ens1/summary.json $TMP/tp-$label-$name-ens2/summary.json "$label" "$name" "$t0" "$t1" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
wall = float(sys.argv[6]) - float(sys.argv[5])
fps = (a['n_fluid'] * a['steps'] + b['n_fluid'] * b['steps']) / wall
print(f"{sys.argv[3]:3} {sys.argv[4]:14} ensemble of 2 one-thread runs: wall {wall:.2f} s (process start and angle reading included), "
      f"fluid-particle-steps/s={fps/1e6:.3f} M; each run's own loop {a['fluid_particle_steps_per_s']/1e6:.3f} M and {b['fluid_particle_steps_per_s']/1e6:.3f} M")
PY
}
H3="--config data/hand-3d.toml"
W2="--config docs/physics/W3-core-pack-anneal-2d.toml"
W3="--config docs/physics/W3-con-core.toml"
for rep in 1 2; do
  for bl in "$OLD old" "$NEW new"; do
    set -- $bl; bin=$1; label=$2
    for th in 1 2; do
      one $bin $label 3d-10mg 3 10 0.05 $th $H3
      one $bin $label 3d-30mg 3 30 0.02 $th $H3
      one $bin $label 2d-10mg 2 10 0.05 $th
      one $bin $label 2d-10mg-w3 2 10 0.05 $th $W2
      one $bin $label 3d-10mg-w3 3 10 0.01 $th $W3
    done
    pair $bin $label 3d-10mg 3 10 0.05 $H3
    pair $bin $label 3d-30mg 3 30 0.02 $H3
  done
done
for s in $SCENES; do
  for th in 1 2; do
    cmp -s $TMP/tp-old-$s-$th/particles_final.csv $TMP/tp-new-$s-$th/particles_final.csv \
      && echo "final state $s, $th threads: identical" || echo "final state $s, $th threads: DIFFERENT"
  done
done
for s in 3d-10mg-ens1 3d-10mg-ens2 3d-30mg-ens1 3d-30mg-ens2; do
  wanted ${s%-ens?} || continue
  cmp -s $TMP/tp-old-$s/particles_final.csv $TMP/tp-new-$s/particles_final.csv \
    && echo "final state $s: identical" || echo "final state $s: DIFFERENT"
done
