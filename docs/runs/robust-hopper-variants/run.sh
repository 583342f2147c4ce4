#!/bin/bash
# One in-process training run of a hopper robustness variant (docs/results.md, "Robustness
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
params=$(/usr/bin/python3 - "$task" total_steps="$steps" "$@" <<'PY'
import sys, yaml
def flat(d, p=""):
    for k, v in d.items():
        if isinstance(v, dict): yield from flat(v, p + k + "/")
        else: yield p + k, v
skip = {"timeout", "max_request_steps", "iterations"}
over = dict(a.split("=", 1) for a in sys.argv[2:])
over.setdefault("workers", "2")
out = []
for k, v in flat(yaml.safe_load(open(f"config/{sys.argv[1]}.yaml"))):
    if k in skip: continue
    v = over.pop(k, v)
    if isinstance(v, bool): v = "true" if v else "false"
    if isinstance(v, list): v = "[" + ",".join(map(str, v)) + "]"
    out.append(f"--param {k}={v}")
out += [f"--param {k}={v}" for k, v in over.items()]
print(" ".join(out))
PY
)
bin=${TRPO_BIN:-.ws/devel/lib/trpo_ros}
mkdir -p runs/robust-variants
out=runs/robust-variants/$task-$label-s$seed
LD_LIBRARY_PATH="$(realpath "$bin")${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" \
  nice -n 19 "$bin/trpo_experiment" "${task_args[@]}" --algorithm single_path --seed "$seed" \
  --out "$out" --steps "$steps" --eval-episodes 5 --eval-every 1000000 \
  --save-policy "$out/policy.trpo" $params > "$out.log" 2>&1
echo "$(date -u +%T) $task $label s$seed $(tail -1 "$out.log")"
