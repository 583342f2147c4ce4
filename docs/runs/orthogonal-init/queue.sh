#!/bin/bash
# sb3's orthogonal initialisation (orthogonal_init: true) against the default normc
# rows, in-process with 2 workers (docs/runs/walker2d-reward-norm-r11/run.sh), 1M steps,
# 5 mean-action episodes: walker2d seeds 0-19 with orthogonal_init, then the swimmer's
# seeds 0-9 as default, orthogonal_init and observation_clip 10, seed by seed.
#   queue.sh FROZEN
cd "$(dirname "$0")/../../.."  # the repository
frozen=$1
run=docs/runs/walker2d-reward-norm-r11/run.sh
export DEST=docs/runs/orthogonal-init
for s in $(seq 0 19); do
  TASK=walker2d $run $frozen ortho $s workers=2 orthogonal_init=true
done
for s in $(seq 0 9); do
  TASK=swimmer $run $frozen default $s workers=2
  TASK=swimmer $run $frozen ortho $s workers=2 orthogonal_init=true
  TASK=swimmer $run $frozen clip10 $s workers=2 policy/observation_clip=10
done
