"""The constant-command line on validation courses, as a criterion for choosing CART's rule.

Courses crossed in the time limit reward speed: a rule that falls as often as the fast constant
command but crosses sooner wins. The question of the paradox courses is whether a rule buys more
safety for its time than a feel-blind constant command, so a rule can instead be scored by its
falls above the line through constant commands driven on the same validation courses
(:func:`cart.eval.paradox.falls_above_line`): negative is fewer falls than any mix of constant
commands as slow.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from omegaconf import DictConfig

from cart.errors import ConfigError
from cart.eval.eval_config import scenarios, split_offset
from cart.eval.paradox import falls_above_line
from cart.eval.trial_store import read_rows

CONSTANT_METHODS = ("conservative", "nominal")  # the methods that hold one command for a whole course
Course = tuple[str, float, int, int]  # terrain, difficulty, trial, terrain seed


def course_of(row: dict) -> Course:
    return str(row["terrain"]), round(float(row["difficulty"]), 6), int(row["trial"]), int(row["terrain_seed"])


def courses_of(cfg: DictConfig, trials: int) -> list[Course]:
    """The courses ``trials`` trials per scenario of ``cfg``'s evaluation split drive."""
    first = split_offset(cfg)
    return [(t, round(d, 6), i, first + i) for t, d in scenarios(cfg) for i in range(trials)]


def constant_rows(directories: list[Path], courses: list[Course]) -> list[list[dict]]:
    """Each directory's constant-command trials on ``courses`` (a ``cart.evaluate`` run of one of
    CONSTANT_METHODS that drove at least those courses); refused in one line otherwise."""
    if len(directories) < 2:
        raise ConfigError(f"line={','.join(map(str, directories))}: the line needs two constant-command "
                          "evaluations (cart.evaluate eval.methods=[conservative] eval.conservative_alpha=A)")
    out = []
    for directory in directories:
        rows = read_rows(directory)
        methods = {r["method"] for r in rows}
        if not rows or len(methods) != 1 or not methods <= set(CONSTANT_METHODS):
            raise ConfigError(f"line: {directory} holds no trials of one constant command (found "
                              f"{sorted(methods) or 'none'}; allowed: one of {', '.join(CONSTANT_METHODS)})")
        by_course = {course_of(r): r for r in rows}
        missing = [c for c in courses if c not in by_course]
        if missing:
            raise ConfigError(f"line: {directory} did not drive {len(missing)} of the {len(courses)} courses scored "
                              f"(first: {missing[0][0]} difficulty {missing[0][1]} trial {missing[0][2]}); run it "
                              "with the same experiment, eval.split and at least as many eval.trials")
        out.append([by_course[c] for c in courses])
    return out


def points(constants: list[list[dict]]) -> list[list[float]]:
    """Each constant command's (mean time, falls) over its courses: the points the line goes under."""
    return [[float(np.mean([r["time"] for r in rows])), int(sum(bool(r["fell"]) for r in rows))] for rows in constants]


def line_score(rows: list[dict], constants: list[list[dict]], courses: list[Course], n_boot: int = 200) -> dict:
    """``rows``' falls above the line through ``constants`` over ``courses`` (value and 95 % CI
    over courses), with their fall count and mean time; each course is one seed of the resampling."""
    index = {c: i for i, c in enumerate(courses)}

    def numbered(trials: list[dict]) -> list[dict]:
        return [{**r, "seed": index[course_of(r)]} for r in trials if course_of(r) in index]

    scored = falls_above_line({"rule": [numbered(rows)]}, [numbered(c) for c in constants],
                              np.random.default_rng(0), n_boot=n_boot)
    mine = scored["methods"]["rule"]
    return {"falls_above_line": mine["value"], "falls_above_line_ci95": mine["ci95"],
            "falls": mine["falls"][0], "time": mine["time"][0],
            "beyond_line": mine["beyond_line"][0], "line": scored["line"]}
