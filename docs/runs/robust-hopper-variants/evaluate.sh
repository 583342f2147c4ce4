#!/bin/bash
# The held-out robustness grid of docs/results.md ("Robustness to the real robot"), the
# same as docs/runs/robust-r11/evaluate.sh, for one trained policy:
#   evaluate.sh RUN_FOLDER --task-file FILE
# Writes RUN_FOLDER/robustness.csv and .png; 10 episodes per cell, seed 0, both cores.
# TRPO_BIN: the folder of trpo_evaluate and its libraries (default the workspace's).
cd "$(dirname "$0")/../../.."  # the repository
run=$1; shift
bin=${TRPO_BIN:-.ws/devel/lib/trpo_ros}
LD_LIBRARY_PATH="$(realpath "$bin")${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" \
  nice -n 19 "$bin/trpo_evaluate" --policy "$run/policy.trpo" --out "$run" \
  --episodes 10 --seed 0 --threads 2 "$@" \
  --sweep mass_scale=0.8:1.2:5 --sweep friction_scale=0.6:1.4:5 \
  --sweep motor_strength=0.9:1.1:3 --sweep action_delay=0:0.02:5 \
  --sweep observation_noise=0:1:3 --sweep push=0:1:3 > "$run/robustness.log" 2>&1
tail -2 "$run/robustness.log"
