#!/bin/bash
# The held-out robustness grid of docs/results.md ("Robustness to the real robot") for one
# trained policy: evaluate.sh RUN_FOLDER [--task-file FILE]. Writes RUN_FOLDER/robustness.csv
# and .png; 10 episodes per cell, seed 0, both cores (results do not depend on the count).
#   mass x0.8-1.2, friction x0.6-1.4, motor strength x0.9-1.1, action delay 0-20 ms,
#   observation noise level 0-1 (level 1: joint positions U(+-0.01), joint velocities
#   U(+-0.75) for a clip of 10: legged_gym's noise_scales, robustness_evaluation.h),
#   pushes 0-1 m/s.
cd "$(dirname "$0")/../../.."  # the repository
run=$1; shift
nice -n 19 .ws/devel/lib/trpo_ros/trpo_evaluate --policy "$run/policy.trpo" --out "$run" \
  --episodes 10 --seed 0 --threads 2 "$@" \
  --sweep mass_scale=0.8:1.2:5 --sweep friction_scale=0.6:1.4:5 \
  --sweep motor_strength=0.9:1.1:3 --sweep action_delay=0:0.02:5 \
  --sweep observation_noise=0:1:3 --sweep push=0:1:3 > "$run/robustness.log" 2>&1
tail -2 "$run/robustness.log"
