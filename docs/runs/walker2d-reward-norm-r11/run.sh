#!/bin/bash
# In-process walker2d with 2 workers (trpo_experiment --param workers=2: the default
# ./trpo train bit for bit), every knob of config/walker2d.yaml but those given, 1M steps,
# 5 mean-action evaluation episodes at the end; the command of
# docs/runs/walker2d-inproc-r9/run.sh, from a frozen binary and config:
#   run.sh FROZEN LABEL SEED [KEY=VALUE ...]
# FROZEN: a folder with trpo_experiment, its libtrpo_*.so and the task's config yaml
# (TASK=hopper|swimmer|walker2d, default walker2d). Writes runs/<task>-r11-LABEL-sSEED/
# and copies its progress.csv and evaluation to DEST (default docs/runs/walker2d-reward-norm-r11).
cd "$(dirname "$0")/../../.."  # the repository
frozen=$(readlink -f "$1"); label=$2; seed=$3; shift 3
task=${TASK:-walker2d}
params=$(/usr/bin/python3 scripts/experiment_params.py "$frozen/$task.yaml" "$@") || exit 1
mkdir -p runs
out=runs/$task-r11-$label-s$seed
./trpo env bash -c "LD_LIBRARY_PATH=$frozen:\$LD_LIBRARY_PATH exec $frozen/trpo_experiment \
  --task $task --algorithm single_path --seed $seed --out $out --steps 1000000 \
  --eval-episodes 5 --eval-every 1000000 --save-policy $out/policy.trpo $params" > $out.log 2>&1
dest=${DEST:-docs/runs/walker2d-reward-norm-r11}/$task-$label-s$seed
mkdir -p $dest
cp $out/progress.csv $dest/
tail -1 $out.log > $dest/evaluation.txt
echo "$(date +%T) $task $label s$seed $(tail -1 $out.log)"
