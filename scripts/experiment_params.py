#!/usr/bin/python3
"""A training config (config/TASK.yaml, robots/*/training.yaml) as trpo_experiment's
--param options, for the experiment scripts under docs/runs/:

  experiment_params.py CONFIG [--default KEY=VALUE ...] [KEY=VALUE ...]

prints one line "--param KEY=VALUE ..." with every knob of CONFIG, nested mappings named
by their path ("trpo/max_kl"), in the file's order; a KEY=VALUE given replaces that
knob's value in place, and one the file lacks is added at the end (in the order given,
then the --default ones not given). Left out: the ROS graph's `timeout` and
`max_request_steps`, and `iterations` (the scripts set the budget with --steps).
Values print as the scripts wrote them: true/false, lists as [a,b], the rest as Python's
str().
"""
import argparse
import sys

import yaml

# Knobs trpo_experiment does not take from a config: the learner node's, and the budget.
SKIPPED = {"timeout", "max_request_steps", "iterations"}


def flatten(params, prefix=""):
    """A config's nested mapping as the learner's parameter names: {"trpo/max_kl": 0.01}."""
    flat = {}
    for key, value in params.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            flat.update(flatten(value, name + "/"))
        else:
            flat[name] = value
    return flat


def value_text(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list):
        return "[" + ",".join(map(str, value)) + "]"
    return str(value)


def key_values(items, what):
    """{KEY: VALUE} of KEY=VALUE strings, in order; raises ValueError naming a bad one."""
    pairs = {}
    for item in items:
        key, equals, value = item.partition("=")
        if not equals or not key:
            raise ValueError(f"{what} '{item}' is not KEY=VALUE")
        pairs[key] = value
    return pairs


def param_args(config, overrides, defaults=None):
    """The --param options (a list of "--param", "KEY=VALUE" strings) of `config` (a
    mapping) with `overrides` and `defaults` ({KEY: VALUE}) as the module doc says."""
    over = dict(overrides)
    for key, value in (defaults or {}).items():
        over.setdefault(key, value)
    out = []
    for key, value in flatten(config).items():
        if key in SKIPPED:
            continue
        value = over.pop(key, value)
        out += ["--param", f"{key}={value_text(value)}"]
    for key, value in over.items():
        out += ["--param", f"{key}={value}"]
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("config", help="the training config (YAML)")
    p.add_argument("overrides", nargs="*", metavar="KEY=VALUE", help="knobs to replace or add")
    p.add_argument("--default", action="append", default=[], metavar="KEY=VALUE",
                   help="a knob's value unless KEY=VALUE gives it (repeatable)")
    args = p.parse_intermixed_args()
    try:
        overrides = key_values(args.overrides, "override")
        defaults = key_values(args.default, "--default")
        with open(args.config) as f:
            config = yaml.safe_load(f) or {}
        if not isinstance(config, dict):
            raise ValueError(f"{args.config}: not a mapping of knobs")
    except (OSError, ValueError, yaml.YAMLError) as error:
        print(f"experiment_params.py: {error}", file=sys.stderr)
        return 1
    print(" ".join(param_args(config, overrides, defaults)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
