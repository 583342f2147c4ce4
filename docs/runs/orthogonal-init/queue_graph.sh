#!/bin/bash
# walker2d with orthogonal_init through `./trpo train` (the issue's metric: 488
# iterations, 5 mean-action episodes in the simulator node), seeds 0-19, from a clone of
# the repository at the commit to measure, whose config/walker2d.yaml is CONFIG:
#   queue_graph.sh CLONE CONFIG      (CONFIG: config/walker2d.yaml with orthogonal_init: true)
# Writes each run's output to /tmp/walker_ortho_sS and its log to graph/sS.log here.
here=$(dirname "$(readlink -f "$0")")
clone=$1; config=$(readlink -f "$2")
mkdir -p "$here/graph"
cd "$clone" || exit 1
for s in $(seq 0 19); do
  ./trpo train --task walker2d --seed $s --config "$config" --output /tmp/walker_ortho_s$s \
    > "$here/graph/s$s.log" 2>&1
  echo "$(date +%T) s$s $(tail -1 "$here/graph/s$s.log")"
done
