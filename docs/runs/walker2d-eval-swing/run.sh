#!/bin/bash
# The walker's mean-action evaluation every 10 iterations (the same 5 start states each
# time), config/walker2d.yaml in-process with 2 workers, 1M steps: the training of
# docs/runs/walker2d-reward-norm-r11/run.sh bit for bit (the evaluations draw nothing
# from the training's streams), from a frozen build:
#   run.sh FROZEN SEED
# Writes runs/walker2d-evalcurve-sSEED/ and copies its progress.csv to sSEED/ here.
# ema_probe.txt (sSEED/) came from the same command on a build with ema_probe.patch,
# which also evaluates exponential averages of theta on the same episodes. Seeds 8 and
# 12 ran through this script; seeds 16 and 6 through the same command typed inline.
cd "$(dirname "$0")/../../.."  # the repository
frozen=$(readlink -f "$1"); seed=$2
params=$(/usr/bin/python3 scripts/experiment_params.py "$frozen/walker2d.yaml" workers=2) || exit 1
out=runs/walker2d-evalcurve-s$seed
mkdir -p runs
./trpo env bash -c "LD_LIBRARY_PATH=$frozen:\$LD_LIBRARY_PATH exec $frozen/trpo_experiment \
  --task walker2d --algorithm single_path --seed $seed --out $out --steps 1000000 \
  --eval-episodes 5 --eval-every 10 $params" > $out.log 2>&1
mkdir -p docs/runs/walker2d-eval-swing/s$seed
cp $out/progress.csv docs/runs/walker2d-eval-swing/s$seed/
