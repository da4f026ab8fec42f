"""What labelled samples say per surface class, and what a model decides on them (pure numpy).

Per "visual/physical" class and constant command: its mean labelled cost (with a 95 % normal
interval), how often it falls within the horizon, and how often it is the cheapest constant
(``best_share``). The expected best (lowest mean, which weighs a fall by its penalty) and the
typical best (most often cheapest, which a ranking loss learns) can differ: that is the first
thing to read when a learned selector ignores a feel on which the oracle acts.

Per first command instead (:func:`first_command_table`): each sample's cheapest candidate that
starts with it. TSS applies only a plan's first command before it re-plans, so this is what
the labels say a command is worth now when the best continuation the library holds follows it
(a brake plan, say), where the constant's row also prices holding it the whole horizon.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from cart.tss.library import Command, command_key


def command_name(command: Command) -> str:
    return f"{command[0]:.2f},{command[1]:+.2f}"


def _shares(picks: np.ndarray, names: list[str]) -> dict[str, float]:
    return {names[i]: float(np.mean(picks == i)) for i in range(len(names)) if np.any(picks == i)}


def label_table(costs: np.ndarray, fell: np.ndarray, surfaces: Sequence[str],
                constants: Mapping[Command, int]) -> dict[str, dict]:
    """``costs``/``fell`` [N, K] labels of N samples, ``surfaces`` their "visual/physical" class,
    ``constants`` {(alpha, dh): library index} of the candidates that hold one command."""
    costs, fell, surfaces = np.asarray(costs, float), np.asarray(fell, bool), np.asarray(surfaces)
    names = [command_name(c) for c in constants]
    columns = list(constants.values())
    table = {}
    for surface in sorted(set(surfaces.tolist())):
        mine = surfaces == surface
        c, f = costs[mine][:, columns], fell[mine][:, columns]
        n = len(c)
        half = 1.96 * c.std(axis=0, ddof=1) / np.sqrt(n) if n > 1 else np.full(len(columns), np.nan)
        mean = c.mean(axis=0)
        best = c.argmin(axis=1)
        table[surface] = {
            "samples": int(n),
            "commands": {name: {"mean_cost": float(mean[i]),
                                "ci95": [float(mean[i] - half[i]), float(mean[i] + half[i])],
                                "fell": float(f[:, i].mean()), "best_share": float(np.mean(best == i))}
                         for i, name in enumerate(names)},
            "expected_best": names[int(mean.argmin())],
            "typical_best": names[int(np.bincount(best, minlength=len(names)).argmax())],
        }
    return table


def first_commands(sequences: np.ndarray) -> dict[Command, list[int]]:
    """(alpha, dh) -> library indices of every candidate whose first decision commands it."""
    out: dict[Command, list[int]] = {}
    for k, s in enumerate(np.asarray(sequences)):
        out.setdefault(command_key(s[0, 0], s[0, 1]), []).append(k)
    return dict(sorted(out.items()))


def first_command_table(costs: np.ndarray, fell: np.ndarray, surfaces: Sequence[str],
                        starts: Mapping[Command, Sequence[int]]) -> dict[str, dict]:
    """:func:`label_table` with each first command of ``starts`` ({command: candidate indices},
    :func:`first_commands`) standing for, per sample, the cheapest candidate starting with it;
    its ``fell`` is whether that candidate fell."""
    costs, fell = np.asarray(costs, float), np.asarray(fell, bool)
    rows = np.arange(len(costs))
    best_costs, best_fell = [], []
    for indices in starts.values():
        columns = np.asarray(indices)
        pick = columns[costs[:, columns].argmin(axis=1)]
        best_costs.append(costs[rows, pick])
        best_fell.append(fell[rows, pick])
    return label_table(np.stack(best_costs, axis=1), np.stack(best_fell, axis=1), surfaces,
                       {c: i for i, c in enumerate(starts)})


def decision_table(first_commands: Sequence[Command], surfaces: Sequence[str],
                   fall_prob: np.ndarray | None = None,
                   constants: Mapping[Command, int] | None = None,
                   advantage: np.ndarray | None = None,
                   expected_difference: np.ndarray | None = None) -> dict[str, dict]:
    """Per class, the share of samples on which a model's decision starts with each command
    (``first_commands``: the first command of the chosen sequence per sample) and, with
    ``constants``, per constant the class means of the model's per-candidate outputs [N, K]:
    ``fall_prob``; ``advantage`` (predicted J_k - J_nominal); ``expected_difference`` (the d_k its
    decision rule minimises, :func:`cart.modules.selection.expected_difference`) and, with the
    advantage, ``fall_term`` = d_k - advantage_k, the priced fall risk. Reading the two terms side
    by side says whether the cost head or the priced fall head decides."""
    surfaces = np.asarray(surfaces)
    names = sorted({command_name(c) for c in first_commands} | {command_name(c) for c in constants or {}})
    picks = np.array([names.index(command_name(c)) for c in first_commands])
    columns: dict[str, np.ndarray] = {}
    if fall_prob is not None:
        columns["fall_prob"] = np.asarray(fall_prob, float)
    if advantage is not None:
        columns["advantage"] = np.asarray(advantage, float)
    if expected_difference is not None:
        columns["expected_difference"] = np.asarray(expected_difference, float)
        if advantage is not None:
            columns["fall_term"] = columns["expected_difference"] - columns["advantage"]
    table = {}
    for surface in sorted(set(surfaces.tolist())):
        mine = surfaces == surface
        row: dict = {"samples": int(mine.sum()), "chosen": _shares(picks[mine], names)}
        for key, values in columns.items() if constants else ():
            row[key] = {command_name(c): float(values[mine][:, k].mean()) for c, k in constants.items()}
        table[surface] = row
    return table
