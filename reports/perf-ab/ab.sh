#!/usr/bin/env bash
# A/B of two builds, alternating: OLD=path/to/old/dropcal TMP=/tmp bash reports/perf-ab/ab.sh
# (run from the repository root; the new build is ./target/release/dropcal). The committed ab.txt
# compares 4c42ea4 (before the pair-loop work) with 4dc2a4a.
set -u
run() { # bin label dim mass tend extra
  out=$TMP/ab-$2-$3d-$4
  $1 simulate --dim $3 --mass $4 $6 --set run.t_end=$5 --out $out >/dev/null 2>&1
  sps=$(grep -o '"steps_per_s": *[0-9.]*' $out/summary.json | grep -o '[0-9.]*$')
  echo "$2 $3D ${4}mg t_end=$5 steps/s=$sps"
}
for rep in 1 2 3; do
  run $OLD old 3 10 0.15 "--config data/hand-3d.toml"
  run ./target/release/dropcal new 3 10 0.15 "--config data/hand-3d.toml"
done
for rep in 1 2; do
  run $OLD old 3 30 0.05 "--config data/hand-3d.toml"
  run ./target/release/dropcal new 3 30 0.05 "--config data/hand-3d.toml"
  run $OLD old 2 10 0.05 ""
  run ./target/release/dropcal new 2 10 0.05 ""
done
for s in 3d-10 3d-30 2d-10; do cmp $TMP/ab-old-$s/particles_final.csv $TMP/ab-new-$s/particles_final.csv && echo "final state $s identical"; done
