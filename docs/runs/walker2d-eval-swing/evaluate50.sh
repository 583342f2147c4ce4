#!/bin/bash
# Each walker policy of the 20-seed comparisons, 50 mean-action episodes on its nominal
# model (`trpo_evaluate`, the nominal cell only, seed 0, one thread): the return a
# 5-episode evaluation estimates, and how often the policy falls. Appends
# LABEL,SEED,MEAN,STD,MIN,FALLS to evaluate50.csv here.
#   evaluate50.sh LABEL 'PATTERN'   # PATTERN: the policy file with {s} for the seed
here=$(dirname "$(readlink -f "$0")")
cd "$here/../../.." || exit 1  # the repository
label=$1; pattern=$2
for s in $(seq 0 19); do
  policy=${pattern//\{s\}/$s}
  [ -f "$policy" ] || { echo "$label s$s: no $policy" >&2; continue; }
  out=/tmp/evaluate50/$label-s$s
  ./trpo env bash -c "exec .ws/devel/lib/trpo_ros/trpo_evaluate --policy $policy \
    --sweep mass_scale=1:1:1 --episodes 50 --threads 1 --out $out --no-plot" > /dev/null 2>&1 || {
    echo "$label s$s: trpo_evaluate failed" >&2; continue; }
  awk -F, -v l="$label" -v s="$s" 'NR == 2 {print l "," s "," $10 "," $11 "," $12 "," $13}' \
    "$out/robustness.csv" >> "$here/evaluate50.csv"
done
