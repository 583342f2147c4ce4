#!/bin/bash
# Ant-v4 (config/tasks/ant_v4.yaml) in-process with 2 workers (trpo_experiment --param
# workers=2, ./trpo train --task ant_v4 bit for bit), every knob of config/ant_v4.yaml,
# 1M steps, 5 mean-action evaluation episodes at the end:
#   run.sh FROZEN_DIR SEED     (FROZEN_DIR: trpo_experiment, its libraries, ant_v4.yaml)
cd "$(dirname "$0")/../../.."  # the repository
frozen=$1; seed=$2
params=$(/usr/bin/python3 scripts/experiment_params.py config/ant_v4.yaml workers=2) || exit 1
mkdir -p runs
out=runs/ant_v4-s$seed
LD_LIBRARY_PATH=$frozen $frozen/trpo_experiment --task-file $frozen/ant_v4.yaml \
  --algorithm single_path --seed $seed --out $out --steps 1000000 --eval-episodes 5 \
  --eval-every 1000000 --save-policy $out/policy.trpo $params > $out.log 2>&1
echo "$(date -u +%T) ant_v4 s$seed $(tail -1 $out.log)"
