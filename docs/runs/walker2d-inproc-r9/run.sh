#!/bin/bash
# In-process walker2d (trpo_experiment) with every knob of config/walker2d.yaml, 1M steps,
# 5 mean-action evaluation episodes at the end: run.sh LABEL SEED [KEY=VALUE ...]
# (2026-12-18, commit 5a5f5f4: run.sh base 0 ... run.sh base 9)
cd "$(dirname "$0")/../../.."  # the repository
label=$1; seed=$2; shift 2
params=$(/usr/bin/python3 scripts/experiment_params.py config/walker2d.yaml "$@") || exit 1
mkdir -p runs
out=runs/walker2d-inproc-$label-s$seed
./trpo env .ws/devel/lib/trpo_ros/trpo_experiment --task walker2d --algorithm single_path --seed $seed \
  --out $out --steps 1000000 --eval-episodes 5 --eval-every 1000000 --save-policy $out/policy.trpo $params > $out.log 2>&1
echo "$(date +%T) $label s$seed $(tail -1 $out.log)"
