#!/bin/bash
# Builds friction_probe.cpp against the workspace's libtrpo_sim/libtrpo_core and runs it on
# a policy: run.sh POLICY [TASK_FILE] [EPISODES]  (defaults: hopper_robust, 200 episodes).
cd "$(dirname "$0")/../../.."  # the repository
lib=${TRPO_BIN:-.ws/devel/lib}
g++ -O2 -std=gnu++17 -ffp-contract=off -march=native -DEIGEN_MAX_ALIGN_BYTES=64 -DEIGEN_MAX_STATIC_ALIGN_BYTES=16 \
  -I include -isystem /usr/include/eigen3 docs/runs/robust-friction-probe/friction_probe.cpp \
  -L "$lib" -ltrpo_sim -ltrpo_core -lmujoco -Wl,-rpath,"$(realpath "$lib")" -o /tmp/friction_probe || exit 1
nice -n 19 /tmp/friction_probe "$1" "${2:-config/tasks/hopper_robust.yaml}" "${3:-200}"
