#!/bin/bash
# One in-process training run of a robustness variant (any TASK; docs/results.md, "Robustness
# to the real robot"): trpo_experiment with every knob of config/TASK.yaml and 2 workers
# (the default ./trpo train's settings), STEPS environment steps (default 3M), 5
# mean-action evaluation episodes at the end, the policy saved:
#   run.sh TASK LABEL SEED [--task-file FILE] [KEY=VALUE ...]
# Output: runs/robust-variants/TASK-LABEL-sSEED/ (progress.csv, policy.trpo) and its .log.
# TRPO_BIN: a folder holding trpo_experiment with the libtrpo_*.so it was built with
# (a frozen copy, so a rebuild during a series changes nothing); default the workspace's.
cd "$(dirname "$0")/../../.."  # the repository
task=$1; label=$2; seed=$3; shift 3
steps=${STEPS:-3000000}
task_args=(--task "$task")
if [ "${1:-}" = --task-file ]; then task_args=(--task-file "$2"); shift 2; fi
params=$(/usr/bin/python3 scripts/experiment_params.py "config/$task.yaml" --default workers=2 \
  total_steps="$steps" "$@") || exit 1
bin=${TRPO_BIN:-.ws/devel/lib/trpo_ros}
mkdir -p runs/robust-variants
out=runs/robust-variants/$task-$label-s$seed
LD_LIBRARY_PATH="$(realpath "$bin")${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" \
  nice -n 19 "$bin/trpo_experiment" "${task_args[@]}" --algorithm single_path --seed "$seed" \
  --out "$out" --steps "$steps" --eval-episodes 5 --eval-every 1000000 \
  --save-policy "$out/policy.trpo" $params > "$out.log" 2>&1
echo "$(date -u +%T) $task $label s$seed $(tail -1 "$out.log")"
