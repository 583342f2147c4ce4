#!/bin/bash
# normalize_as_sampled: true (sb3's order: the step and the value fit on the observations
# as the behaviour policy normalised them) against the default, in-process with 2 workers
# (docs/runs/walker2d-reward-norm-r11/run.sh), 1M steps, 5 mean-action episodes:
# walker2d seeds 0-19, then swimmer seeds 0-9.
#   queue.sh FROZEN
cd "$(dirname "$0")/../../.."  # the repository
frozen=$1
run=docs/runs/walker2d-reward-norm-r11/run.sh
export DEST=docs/runs/normalize-as-sampled
for s in $(seq 0 19); do
  TASK=walker2d $run $frozen as-sampled $s workers=2 normalize_as_sampled=true
done
for s in $(seq 0 9); do
  TASK=swimmer $run $frozen as-sampled $s workers=2 normalize_as_sampled=true
done
