#!/bin/bash
# A task with one config changed through `./trpo train` (the issue's metric: 488
# iterations, 5 mean-action episodes in the simulator node), from a clone of the
# repository at the commit to measure:
#   queue_graph.sh CLONE CONFIG [TASK [SEEDS [DEST]]]
# TASK: walker2d (default) or swimmer; SEEDS: how many from 0 (default 20); CONFIG: the
# task's config/TASK.yaml with the change (walker2d_orthogonal.yaml, swimmer_clip10.yaml
# here). Writes each run's output to /tmp/TASK_graph_sS and its log to DEST/sS.log
# (default graph/ beside this script).
here=$(dirname "$(readlink -f "$0")")
clone=$1; config=$(readlink -f "$2"); task=${3:-walker2d}; seeds=${4:-20}
dest=$(readlink -f "${5:-$here/graph}")
mkdir -p "$dest"
cd "$clone" || exit 1
for s in $(seq 0 $((seeds - 1))); do
  ./trpo train --task $task --seed $s --config "$config" --output /tmp/${task}_graph_s$s \
    > "$dest/s$s.log" 2>&1
  echo "$(date +%T) $task s$s $(tail -1 "$dest/s$s.log")"
done
