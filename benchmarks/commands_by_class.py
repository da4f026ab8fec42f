"""What each method commanded on each look/feel class, from stored trials: does a rule act on the feel?

Every ``trials.jsonl`` under each given directory (a ``cart.evaluate`` run, a ``selection_rule.py``
``out=`` with one directory per grid cell, or a study's ``comparison/``) is read as data. Its trials
are grouped by the decision rule that keyed them (the part of the key after the weights digest;
null for a model-free method), the method and the course, each course's trial counted once. For
each group, per "look/feel" class: the most frequent command, its share, mean alpha and dh, and
the decisions (:func:`cart.eval.paradox.command_table`). Trials without those profiles (a study's
``context_runs/``) are counted and left out.

    python benchmarks/commands_by_class.py dirs=DIR[,DIR...] [result=STEM]

Writes benchmarks/results/STEM.json (default commands_by_class).
"""

from __future__ import annotations

from pathlib import Path

from command_line import rerun_command
from evaluation_bench import check_stem, run, split_arg, write_result

from cart.errors import ConfigError
from cart.eval.paradox import command_table
from cart.eval.trial_store import TRIALS_FILE, read_entries


def rule_of(model_key: str | None) -> str | None:
    """The decision rule part of a trial key ("margin=0:no_hold:..."); None for a model-free method
    (whose key names no weights) and for a key that carries no rule."""
    if model_key is None or ":" not in model_key:
        return None
    head, rule = model_key.split(":", 1)
    return rule if len(head) == 64 else None  # a sha256: a model-based trial's weights


def groups(directory: Path) -> tuple[list[dict], int]:
    """Each (rule, method, terrain, difficulty) of ``directory``'s trials with its class table, and
    how many trials lack the surface and command profiles (e.g. a study's context runs): left out."""
    by_group: dict[tuple, dict] = {}
    without = 0
    for model_key, row in read_entries(directory):
        if not isinstance(row.get("surface_profile"), list) or not isinstance(row.get("alpha_profile"), list):
            without += 1
            continue
        group = (rule_of(model_key), row["method"], row["terrain"], float(row["difficulty"]))
        by_group.setdefault(group, {})[int(row["trial"])] = row  # a trial driven twice counts once
    return [{"rule": rule, "method": method, "terrain": terrain, "difficulty": difficulty, "trials": len(rows),
             "classes": command_table(list(rows.values()))}
            for (rule, method, terrain, difficulty), rows in sorted(by_group.items(), key=lambda kv: str(kv[0]))], \
        without


def main(argv: list[str]) -> dict:
    dirs_arg, argv = split_arg(argv, "dirs", "")
    stem, argv = split_arg(argv, "result", "commands_by_class")
    check_stem("result=", stem)
    if argv:
        raise ConfigError(f"{argv[0]}: unknown argument; allowed: dirs=, result=")
    roots = [Path(p) for p in dirs_arg.split(",") if p]
    if not roots:
        raise ConfigError("dirs=: one or more directories holding trials.jsonl files, comma-separated")
    records = []
    for root in roots:
        files = sorted(root.rglob(TRIALS_FILE)) if root.is_dir() else []
        if not files:
            raise ConfigError(f"dirs: {root} holds no {TRIALS_FILE} (a cart.evaluate run directory or a tree of them)")
        for path in files:
            found, without = groups(path.parent)
            records.append({"dir": str(path.parent), "groups": found, "trials_without_profiles": without})
    if not any(r["groups"] for r in records):
        raise ConfigError(f"dirs={dirs_arg}: no stored trial has surface and command profiles (written by an "
                          "older version, or context runs only); rerun the evaluation")
    out = {"command": rerun_command("benchmarks/commands_by_class.py", [f"dirs={dirs_arg}", f"result={stem}"]),
           "directories": records}
    return write_result(stem, out)


if __name__ == "__main__":
    run(main)
