#!/bin/bash
# The selection probe: config/walker2d.yaml in-process with 2 workers, 1M steps, seeds
# 0-19, on a build of this repository with selection_probe.patch applied (CLONE: that
# clone, set up with ./trpo setup). The evaluation every 10 iterations runs on the same 5
# start states; the patch keeps the best-evaluated theta of the second half of the budget
# and at the end evaluates it and the last theta on 5 fresh start states. Training is
# unchanged bit for bit. Writes its probe line and final line to selection/sSEED.txt.
# (The runs of 2026-12-24 came from this loop typed inline, in a clone at 49ae6f7 with
# the patch; their lines were copied into selection/ the same way afterwards.)
#   select_queue.sh CLONE
here=$(dirname "$(readlink -f "$0")")
cd "$1" || exit 1
params=$(/usr/bin/python3 scripts/experiment_params.py config/walker2d.yaml workers=2) || exit 1
mkdir -p runs "$here/selection"
for s in $(seq 0 19); do
  ./trpo env bash -c "exec ./.ws/devel/lib/trpo_ros/trpo_experiment --task walker2d \
    --algorithm single_path --seed $s --out runs/select-s$s --steps 1000000 \
    --eval-episodes 5 --eval-every 10 $params" > runs/select-s$s.log 2>&1
  grep -h '^probe\|^final' runs/select-s$s.log > "$here/selection/s$s.txt"
done
