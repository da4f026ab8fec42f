"""Both directions of the visual-texture paradox in one file: benchmarks/results/paradox.json.

Runs ``python -m cart.experiments.snow_grass`` on ``terrain=snow_grass`` (looks dangerous,
is safe), ``terrain=grass_ice`` and ``terrain=grass_rubble`` (looks safe, is dangerous: ice, or
stones hidden under a grass look) with the same models and settings, then writes their JSON
lines under ``directions`` and, at the top, the keys pooled over them: ``oracle_commands``
(per "visual/physical" surface, the oracle's most frequent (alpha, dh); a surface several
courses share keeps the one with more decisions), ``oracle_best_commands`` (the same for its
best constant command in expected cost) with ``best_command_contrasts`` (surfaces that share a
look, differ in feel and in best command), ``switch_fraction`` / ``switch_fraction_vision_only``
and ``switch_latency_s`` (weighted by paradox visits), ``feel_share`` / ``look_share`` (and
``_vision_only``: the shares of decisions from the third on a paradox tile at the feel's and at
the look's command, weighted by visits), ``feel_following`` (per method and
paradox surface), ``methods`` (per method, the mean over the courses' results) and
``selection_rule`` (CART's and vision_only's margin, hold and fall gate: ``eval.*`` overrides).

    python benchmarks/paradox.py ckpt=CART.pt study.vision_only_ckpt=VISION.pt [result=STEM] [courses=A,B,..]
        [study overrides ...]

``result=STEM`` writes benchmarks/results/STEM.json instead (another robot's or model's study beside
the first, e.g. ``result=paradox_go2`` over the learned Go2 policy); ``courses`` picks the paradox
courses (default snow_grass,grass_ice,grass_rubble; also ice_grass, ice's look over grass, and
grass_powder, grass's look over deep powder snow for experiment=go2_powder, and powder_grass,
powder's look over grass; grass_drift and drift_grass, the same over snowdrifts for experiment=go2_drift).
``look_table=STEM`` sets look_only's ``eval.look_commands`` from an earlier result file: each
natural surface's (look = feel) best command in expected cost there (``oracle_best_commands``), e.g.
a run of the oracle on validation courses. With one course, ``hydra.run.dir=DIR`` names its study's
directory; the same command again resumes its comparison there (``comparison/trials.jsonl``).
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path

from command_line import rerun_command
from evaluation_bench import RESULTS, ROOT, check_stem, run, split_arg, write_result

from cart.errors import ConfigError

DIRECTIONS = {"snow_grass": "looks dangerous, is safe", "ice_grass": "looks dangerous, is safe (ice's look)",
              "grass_ice": "looks safe, is dangerous", "grass_rubble": "looks safe, is dangerous (hidden stones)",
              "grass_powder": "looks safe, is dangerous (deep powder, over the Go2 policy)",
              "powder_grass": "looks dangerous, is safe (deep powder's look, over the Go2 policy)",
              "grass_drift": "looks safe, is dangerous (snowdrifts, over the Go2 policy)",
              "drift_grass": "looks dangerous, is safe (a drift's look, over the Go2 policy)"}
COURSES = ("snow_grass", "grass_ice", "grass_rubble")  # the default; courses=a,b,... picks others


def _weighted(directions: dict, key: str, weight: str) -> float | None:
    pairs = [(d[key], d[weight]) for d in directions.values() if d.get(key) is not None and d.get(weight)]
    total = sum(w for _, w in pairs)
    return sum(v * w for v, w in pairs) / total if total else None


def pooled(directions: dict) -> dict:
    """The top-level keys of paradox.json from the per-direction study results."""
    def per_surface(table_key: str) -> dict[str, list]:
        """Each surface's command from the direction with the most decisions on it."""
        commands: dict[str, list] = {}
        decisions: dict[str, int] = {}
        for d in directions.values():
            for surface, row in d.get(table_key, {}).items():
                if row["decisions"] > decisions.get(surface, -1):
                    commands[surface], decisions[surface] = row["command"], row["decisions"]
        return commands

    methods: dict[str, dict] = {}
    for name in sorted({m for d in directions.values() for m in d["methods"]}):  # a set: sorted, for a stable file
        rows = [d["methods"][name] for d in directions.values() if name in d["methods"]]
        methods[name] = {k: sum(r[k] for r in rows) / len(rows) for k in rows[0]}
    return {"oracle_commands": per_surface("oracle_table"),
            "oracle_best_commands": per_surface("oracle_expected_cost_table"),
            "best_command_contrasts": [c for d in directions.values() for c in d.get("best_command_contrasts", [])],
            "switch_fraction": _weighted(directions, "switch_fraction", "switch_visits"),
            "switch_fraction_vision_only": _weighted(directions, "switch_fraction_vision_only",
                                                     "switch_visits_vision_only"),
            "switch_latency_s": _weighted(directions, "switch_latency_s", "followed_visits"),
            **{f"{which}_share{key}": _weighted(directions, f"{which}_share{key}", f"held_visits{key}")
               for which in ("feel", "look") for key in ("", "_vision_only")},
            "feel_following": {m: {s: v for d in directions.values() for s, v in d.get("feel_following", {})
                                   .get(m, {}).items()} for m in ("cart", "vision_only", "oracle")},
            "methods": methods,
            # every direction runs with the same overrides, so with the same rule
            "selection_rule": next((d["selection_rule"] for d in directions.values() if "selection_rule" in d), None),
            # each model's rule as it ran (its own stored one where the overrides leave it unset)
            "applied_rules": next((d["applied_rules"] for d in directions.values() if "applied_rules" in d), None),
            "paired": {name: d["paired"] for name, d in directions.items() if d.get("paired")},
            "fall_hazard": {name: d["fall_hazard"] for name, d in directions.items() if d.get("fall_hazard")}}


def study_command(stem: str, terrain: str, overrides: list[str], out: Path) -> list[str]:
    """The study run for one course. Its run directory names the result and the course, so two
    paradox.py runs started in the same second (Hydra's default names a directory by the second)
    never write their trials and figures into one directory; a ``hydra.run.dir=`` override wins."""
    run_dir = [] if any(o.startswith("hydra.run.dir=") for o in overrides) else \
        [f"hydra.run.dir=outputs/experiments/snow_grass/${{now:%Y-%m-%d_%H-%M-%S}}_{stem}_{terrain}"]
    return [sys.executable, "-m", "cart.experiments.snow_grass", f"terrain={terrain}", *run_dir, *overrides,
            f"study.results_json={out}"]


def look_table(stem: str) -> str:
    """The ``eval.look_commands`` override from result file ``stem``: each natural surface's best command."""
    path = RESULTS / f"{check_stem('look_table=', stem)}.json"
    if not path.is_file():
        raise ConfigError(f"look_table={stem}: no file {path}")
    best = json.loads(path.read_text()).get("oracle_best_commands") or {}
    natural = {}
    for surface, command in sorted(best.items()):
        look, feel = surface.split("/")
        if look == feel:  # a paradox surface's best is what look_only must not know
            natural[look] = command
    if not natural:
        raise ConfigError(f"look_table={stem}: {path.name} has no oracle_best_commands on a natural surface "
                          "(run the study with the oracle among study.methods)")
    return "eval.look_commands={" + ",".join(f"{look}:[{a},{dh}]" for look, (a, dh) in natural.items()) + "}"


def main(argv: list[str]) -> dict:
    stem, rest = split_arg(argv, "result", "paradox")
    courses, rest = split_arg(rest, "courses", ",".join(COURSES))
    table, overrides = split_arg(rest, "look_table", "")
    check_stem("result=", stem)
    if table:
        overrides = [*overrides, look_table(table)]
    unknown = [c for c in courses.split(",") if c not in DIRECTIONS]
    if unknown:
        raise ConfigError(f"courses: {unknown[0]!r} is not a paradox course; allowed: {', '.join(DIRECTIONS)}")
    if "," in courses and any(o.startswith("hydra.run.dir=") for o in overrides):
        # each course's study keeps its comparison trials in its run directory, and refuses another course's
        raise ConfigError(f"hydra.run.dir: one directory per course; with courses={courses} leave it out (each "
                          "course gets its own) or run one course per call")
    directions = {}
    with tempfile.TemporaryDirectory() as tmp:
        for terrain in courses.split(","):
            out = Path(tmp) / f"{terrain}.json"
            study = subprocess.run(study_command(stem, terrain, overrides, out), cwd=ROOT)
            if study.returncode != 0:
                sys.exit(study.returncode)
            directions[terrain] = {"direction": DIRECTIONS[terrain], **json.loads(out.read_text())}
    result = write_result(stem, {"command": rerun_command(__file__, argv),
                                 **pooled(directions), "directions": directions})
    return {k: result[k] for k in ("switch_fraction", "switch_fraction_vision_only", "switch_latency_s")}


if __name__ == "__main__":
    run(main)
