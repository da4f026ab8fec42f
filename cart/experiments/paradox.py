"""Pure analysis of the visual-texture paradox from closed-loop trial rows (numpy only).

A trial row (``cart.eval.closed_loop.run_trial``) carries, per decision, the command
(``alpha_profile``, ``dh_profile``) and the ground under the base (``surface_profile``,
"visual/physical"). A tile is a paradox tile when its look is another class's
(visual != physical: the surface libraries name each natural pair after itself).
"""

from __future__ import annotations

from collections import Counter

import numpy as np

Command = tuple[float, float]


def is_paradox(surface: str) -> bool:
    visual, physical = surface.split("/")
    return visual != physical


def decisions(row: dict) -> list[tuple[str, Command]]:
    """(surface, (alpha, dh)) per decision, commands rounded to the library's 0.01 grid."""
    return [(s, (round(float(a), 2), round(float(d), 2)))
            for s, a, d in zip(row["surface_profile"], row["alpha_profile"], row["dh_profile"], strict=False)]


def command_table(rows: list[dict]) -> dict[str, dict]:
    """Per "visual/physical" surface: the most frequent command, its share, mean alpha and dh."""
    per: dict[str, list[Command]] = {}
    for row in rows:
        for surface, command in decisions(row):
            per.setdefault(surface, []).append(command)
    table = {}
    for surface, commands in sorted(per.items()):
        (mode, count), = Counter(commands).most_common(1)
        table[surface] = {"command": list(mode), "share": count / len(commands), "decisions": len(commands),
                          "mean_alpha": float(np.mean([c[0] for c in commands])),
                          "mean_dh": float(np.mean([c[1] for c in commands]))}
    return table


def follow_latencies(rows: list[dict], reference: dict[str, Command]) -> list[float]:
    """Per paradox-tile visit: decisions from the first one on the tile until the command is
    ``reference[physical]`` (the method's own command on true tiles of that feel); NaN if it
    never is while on the tile. Only visits where that command differs from
    ``reference[visual]`` count: where a method commands the same on both classes, following
    the feel cannot be told from following the look."""
    out = []
    for row in rows:
        seq = decisions(row)
        i = 0
        while i < len(seq):
            surface = seq[i][0]
            if not is_paradox(surface):
                i += 1
                continue
            j = i
            while j < len(seq) and seq[j][0] == surface:
                j += 1
            visual, physical = surface.split("/")
            want = reference.get(physical)
            if want is None or reference.get(visual) == want:
                i = j
                continue
            hits = [k - i for k in range(i, j) if seq[k][1] == want]
            out.append(float(hits[0]) if hits else float("nan"))
            i = j
    return out


def natural_commands(table: dict[str, dict]) -> dict[str, Command]:
    """Physical class -> the most frequent command on its true (non-paradox) tiles."""
    return {s.split("/")[1]: tuple(v["command"]) for s, v in table.items() if not is_paradox(s)}


def switch_fraction(latencies: list[float], within: int = 2) -> float:
    """Share of paradox visits whose command followed the physical class within ``within`` decisions."""
    return float(np.mean([np.isfinite(x) and x <= within for x in latencies])) if latencies else float("nan")


def method_metrics(rows: list[dict]) -> dict[str, float]:
    """Time, slip per second, fall rate and angular-rate variance over a method's trials."""
    time = np.array([float(r["time"]) for r in rows])
    slip = np.array([float(r["slip"]) for r in rows])  # metres over the trial
    return {"time": float(time.mean()), "slip": float(np.mean(slip / np.maximum(time, 1e-9))),
            "fell": float(np.mean([bool(r["fell"]) for r in rows])),
            "success": float(np.mean([bool(r["success"]) for r in rows])),
            "angular_rate_var": float(np.mean([float(r["angular_rate_var"]) for r in rows]))}
