"""Pure analysis of the visual-texture paradox from closed-loop trial rows (numpy only; the
paired bootstrap is cart.eval.paired's).

A trial row (``cart.eval.closed_loop.run_trial``) carries, per decision, the command
(``alpha_profile``, ``dh_profile``) and the ground under the base (``surface_profile``,
"visual/physical"). A tile is a paradox tile when its look is another class's
(visual != physical: the surface libraries name each natural pair after itself).
"""

from __future__ import annotations

from collections import Counter
from math import comb

import numpy as np

from cart.eval.paired import clustered_bootstrap, mean_ratio
from cart.tss.library import Command, command_key


def is_paradox(surface: str) -> bool:
    visual, physical = surface.split("/")
    return visual != physical


def decisions(row: dict) -> list[tuple[str, Command]]:
    """(surface, (alpha, dh)) per decision, commands rounded to the library's 0.01 grid."""
    return [(s, command_key(a, d))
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


def paradox_visits(rows: list[dict], reference: dict[str, Command]):
    """Each visit to a paradox tile (consecutive decisions on one look/feel surface) as (its
    commands, the feel's command ``reference[physical]``, the look's ``reference[visual]``).
    Only visits whose feel's command is known and differs from the look's: where a method
    commands the same on both classes, following the feel cannot be told from following the look."""
    for row in rows:
        seq = decisions(row)
        i = 0
        while i < len(seq):
            j = i
            while j < len(seq) and seq[j][0] == seq[i][0]:
                j += 1
            visual, physical = seq[i][0].split("/")
            feel, look = reference.get(physical), reference.get(visual)
            if visual != physical and feel is not None and feel != look:
                yield [c for _, c in seq[i:j]], feel, look
            i = j


def follow_latencies(rows: list[dict], reference: dict[str, Command]) -> list[float]:
    """Per paradox-tile visit (``paradox_visits``): decisions from the first one on the tile until
    the command is ``reference[physical]`` (the method's own command on true tiles of that feel);
    NaN if it never is while on the tile."""
    return [float(commands.index(feel)) if feel in commands else float("nan")
            for commands, feel, _ in paradox_visits(rows, reference)]


def held_shares(rows: list[dict], reference: dict[str, Command], settle: int = 2) -> list[tuple[float, float]]:
    """Per paradox-tile visit (``paradox_visits``): the shares of its decisions from the
    ``settle``-th on (contact has had time to tell) whose command is the feel's own command and
    the look's. The latency counts the first hit only, so a method that flickers between the two
    commands reaches it by chance; these say which one it holds. Visits of at most ``settle``
    decisions are left out."""
    return [(float(np.mean([c == feel for c in commands[settle:]])),
             float(np.mean([c == look for c in commands[settle:]])))
            for commands, feel, look in paradox_visits(rows, reference) if len(commands) > settle]


def natural_commands(table: dict[str, dict]) -> dict[str, Command]:
    """Physical class -> the most frequent command on its true (non-paradox) tiles."""
    return {s.split("/")[1]: tuple(v["command"]) for s, v in table.items() if not is_paradox(s)}


def switch_fraction(latencies: list[float], within: int = 2) -> float:
    """Share of paradox visits whose command followed the physical class within ``within`` decisions."""
    return float(np.mean([np.isfinite(x) and x <= within for x in latencies])) if latencies else float("nan")


def feel_switching(rows: list[dict], dt: float) -> dict:
    """How one method's trials follow the feel on paradox tiles, against its own commands on true
    tiles (``natural_commands``): ``switch_fraction`` (NaN where no visit can tell, as where its
    commands on the two true classes agree), the latency in seconds over the visits that followed,
    the visit counts, and the shares held from the third decision (``held_shares``)."""
    natural = natural_commands(command_table(rows))
    lat = follow_latencies(rows, natural)
    held = held_shares(rows, natural)
    got = [x for x in lat if np.isfinite(x)]
    return {"switch_fraction": switch_fraction(lat), "held_visits": len(held),
            "feel_share": float(np.mean([h[0] for h in held])) if held else None,
            "look_share": float(np.mean([h[1] for h in held])) if held else None,
            "switch_latency_s": float(np.mean(got)) * dt if got else None,
            "followed_visits": len(got),  # visits whose command followed the feel at all
            "switch_visits": len(lat),  # visits where its commands on the two true classes differ
            "natural_commands": {k: list(v) for k, v in natural.items()}}


def fall_hazard(rows: list[dict], within: int = 2) -> dict[str, dict[str, dict]]:
    """Per physical class under the base, per change of alpha from one decision to the next
    ("0.6->0.8"; "0.6->0.6" holds it): how many decisions made it and on how many of them the
    trial fell within ``within`` decisions (that decision and the next; a fall ends a trial, so
    these are its last ``within``), and the rate. Which commands and which changes of command
    precede falls on each feel, over whatever states the method's own choices led to (observed,
    not controlled: a method that slows where it already struggles also makes slowing look risky)."""
    counts: dict[str, Counter] = {}
    falls: dict[str, Counter] = {}
    for row in rows:
        alpha = [round(float(a), 2) for a in row["alpha_profile"]]
        n, fell = len(alpha), bool(row["fell"])
        for i in range(1, n):
            physical = row["surface_profile"][i].split("/")[1]
            change = f"{alpha[i - 1]:g}->{alpha[i]:g}"
            counts.setdefault(physical, Counter())[change] += 1
            falls.setdefault(physical, Counter())[change] += int(fell and i >= n - within)
    return {physical: {change: {"decisions": c, "falls": falls[physical][change], "rate": falls[physical][change] / c}
                       for change, c in sorted(changes.items())}
            for physical, changes in sorted(counts.items())}


def method_metrics(rows: list[dict]) -> dict[str, float]:
    """Time, slip per second and per metre walked, fall rate and angular-rate variance over a
    method's trials. Per second a slower command on a slippery tile spends a larger share of the
    trial there and so can slip more per second while it slips less over the course; per metre
    walked (all trials' slip over all their distance) counts the slip it takes to cover ground."""
    time = np.array([float(r["time"]) for r in rows])
    slip = np.array([float(r["slip"]) for r in rows])  # metres over the trial
    distance = np.array([float(r["distance"]) for r in rows])
    return {"time": float(time.mean()), "slip": float(np.mean(slip / np.maximum(time, 1e-9))),
            # pooled, not a mean of ratios: a trial that stalls in place would weigh without bound
            "slip_per_m": float(slip.sum() / max(float(distance.sum()), 1e-9)),
            "fell": float(np.mean([bool(r["fell"]) for r in rows])),
            "success": float(np.mean([bool(r["success"]) for r in rows])),
            "angular_rate_var": float(np.mean([float(r["angular_rate_var"]) for r in rows]))}


def paired_against(by_method: dict[str, list[dict]], method: str, baseline: str, rng: np.random.Generator,
                   n_boot: int = 1000) -> dict:
    """``method`` against ``baseline`` course by course (rows paired by ``seed``: the same course):
    time ratio on the courses both crossed, slip ratio (metres slid over the course, all courses)
    and slip-per-second ratio, each with a paired 95 % bootstrap CI, the falls of each, and the
    falls course by course (:func:`fall_discordance`)."""
    return paired_replicates([(by_method[method], by_method[baseline])], rng, n_boot)


def paired_replicates(replicates: list[tuple[list[dict], list[dict]]], rng: np.random.Generator,
                      n_boot: int = 1000) -> dict:
    """:func:`paired_against` pooled over replicates: each a (method rows, baseline rows) pair on the
    same courses, e.g. a method trained with another seed (a baseline that does not depend on the seed
    may be the same rows in every replicate). ``courses`` counts the (replicate, course) pairs; the
    bootstrap resamples courses with all their replicates' pairs (:func:`clustered_bootstrap`).
    ``fall_pairs``' sign test takes the pairs as independent, which pairs sharing a course (or a shared
    baseline's one run) are not; ``fall_courses`` tests course by course instead
    (:func:`course_fall_signs`), and ``fall_ratio`` (falls over the baseline's) has a CI resampling courses."""
    per = [({int(r["seed"]): r for r in mine}, {int(r["seed"]): r for r in theirs}) for mine, theirs in replicates]
    courses = sorted(set().union(*(set(mine) & set(theirs) for mine, theirs in per)))
    both = [(mine[c], theirs[c]) if c in mine and c in theirs else None for c in courses for mine, theirs in per]
    pairs = [p for p in both if p is not None]

    def grid(key, only_crossed: bool) -> tuple[np.ndarray, np.ndarray]:  # [course, replicate], NaN: no pair
        a, b = np.full(len(both), np.nan), np.full(len(both), np.nan)
        for i, p in enumerate(both):
            if p is not None and (not only_crossed or (p[0]["success"] and p[1]["success"])):
                a[i], b[i] = key(p[0]), key(p[1])
        return a.reshape(len(courses), len(per)), b.reshape(len(courses), len(per))

    crossed = sum(bool(m["success"] and t["success"]) for m, t in pairs)
    out: dict = {"replicates": len(per), "courses": len(pairs), "time_courses": crossed}
    measures = {"time_ratio": (lambda r: float(r["time"]), True),
                "slip_ratio": (lambda r: float(r["slip"]), False),
                "slip_per_s_ratio": (lambda r: float(r["slip"]) / max(float(r["time"]), 1e-9), False)}
    for name, (key, only_crossed) in measures.items():
        a, b = grid(key, only_crossed)
        value, lo, hi = clustered_bootstrap(a, b, mean_ratio, rng, n_boot)
        out[name], out[f"{name}_ci95"] = value, [lo, hi]
    mine_fell, theirs_fell = [bool(m["fell"]) for m, _ in pairs], [bool(t["fell"]) for _, t in pairs]
    out["falls"] = [sum(mine_fell), sum(theirs_fell)]
    out["fall_pairs"] = fall_discordance(mine_fell, theirs_fell)
    a, b = grid(lambda r: float(bool(r["fell"])), False)
    # a child generator: the draws above, and the next baseline's from ``rng``, stay as they were
    value, lo, hi = clustered_bootstrap(a, b, mean_ratio, rng.spawn(1)[0], n_boot)
    out["fall_ratio"], out["fall_ratio_ci95"] = value, [lo, hi]
    out["fall_courses"] = course_fall_signs(a, b)
    if pairs and all("surface_profile" in r for p in pairs for r in p):
        out["tile_falls"] = tile_fall_pairs(pairs)
    return out


def surface_runs(surfaces: list[str]) -> list[tuple[str, int, int, int]]:
    """Runs of decisions on one "visual/physical" surface, in order, each as (surface, k: how many
    runs on that surface came before it, first decision, one past the last)."""
    seen, out, i = Counter(), [], 0
    while i < len(surfaces):
        j = i
        while j < len(surfaces) and surfaces[j] == surfaces[i]:
            j += 1
        out.append((surfaces[i], seen[surfaces[i]], i, j))
        seen[surfaces[i]] += 1
        i = j
    return out


def surface_visits(row: dict) -> list[tuple[str, int, bool]]:
    """One trial's visits, in order (:func:`surface_runs`), each as (surface, k, whether the trial
    fell on it: a fall ends the trial, so only its last visit can)."""
    n = len(row["surface_profile"])
    return [(s, k, bool(row["fell"]) and j == n) for s, k, _, j in surface_runs(row["surface_profile"])]


def fall_anatomy(row: dict, before: int = 5) -> dict | None:
    """Where and how a trial fell (None if it did not): the "visual/physical" surface and k of its
    last visit (as :func:`surface_visits` counts them), how many decisions into that visit the fall
    came (1: on the first), alpha at the fall, the highest alpha over the visit, and the highest
    over the ``before`` decisions before it (what the trial carried onto the tile; None at the start)."""
    if not row["fell"] or not row.get("surface_profile"):
        return None
    alphas = [float(a) for a in row["alpha_profile"]]
    surface, k, start, end = surface_runs(row["surface_profile"])[-1]
    carried = alphas[max(0, start - before):start]
    return {"surface": surface, "visit": k, "into": end - start, "alpha": alphas[-1],
            "visit_max_alpha": max(alphas[start:]), "carried_max_alpha": max(carried) if carried else None}


def common_prefix(a: dict, b: dict) -> int:
    """How many decisions two trials share from the start: the same surface and command (and
    speed, where both carry speeds) at each."""
    keys = ["surface_profile", "alpha_profile", "dh_profile"]
    keys += ["speed_profile"] if "speed_profile" in a and "speed_profile" in b else []
    n = 0
    for steps in zip(*(a[k] for k in keys), *(b[k] for k in keys), strict=False):
        if steps[:len(keys)] != steps[len(keys):]:
            break
        n += 1
    return n


def same_run(a: dict, b: dict) -> bool:
    """Whether two trials are one run: every decision shared (:func:`common_prefix`) and the same
    ending. Two courses of one seed that differ only in their paradox tiles (the two directions of
    a paradox) replay one run until the first paradox tile, so a fall before it is one event that
    both directions count."""
    n = len(a["surface_profile"])
    return bool(a["fell"]) == bool(b["fell"]) and len(b["surface_profile"]) == n == common_prefix(a, b)


def tile_fall_pairs(pairs: list[tuple[dict, dict]]) -> dict[str, dict]:
    """Falls of two methods' trials on the same course (``pairs``) visit by visit, per physical
    class: the k-th visit to one "visual/physical" surface of a course is the same stretch of
    ground for both where both reach it, so falls on the same tiles say the course is the hazard
    and falls on different tiles say the state each method brought there is. Per class, over the
    visits both made, :func:`fall_discordance` (``visits`` counts them), and the falls on visits
    only one method reached (``unpaired_falls``, each method's own: the other fell earlier or ran
    out of time)."""
    shared: dict[str, tuple[list[bool], list[bool]]] = {}
    unpaired: dict[str, list[int]] = {}
    for mine, theirs in pairs:
        a = {(s, k): f for s, k, f in surface_visits(mine)}
        b = {(s, k): f for s, k, f in surface_visits(theirs)}
        for key in a.keys() | b.keys():
            physical = key[0].split("/")[1]
            if key in a and key in b:
                got = shared.setdefault(physical, ([], []))
                got[0].append(a[key])
                got[1].append(b[key])
            else:
                lone = unpaired.setdefault(physical, [0, 0])
                lone[0] += int(a.get(key, False))
                lone[1] += int(b.get(key, False))
    out = {}
    for physical in sorted(shared.keys() | unpaired.keys()):
        fa, fb = shared.get(physical, ([], []))
        out[physical] = {"visits": len(fa), **fall_discordance(fa, fb),
                         "unpaired_falls": unpaired.get(physical, [0, 0])}
    return out


def constant_line(points: list[tuple[float, float]]) -> np.ndarray:
    """The lower convex hull, by time, of constant commands' (mean trial time, fall rate) points:
    what drawing one of those commands at random per course reaches in expectation, so the lowest
    fall rate a feel-blind constant command buys at each mean time. [vertex, (time, rate)]."""
    lowest: dict[float, float] = {}
    for t, rate in points:  # of equal times only the lowest rate can be on the hull
        lowest[t] = min(rate, lowest.get(t, rate))
    hull: list[tuple[float, float]] = []
    for p in sorted(lowest.items()):
        while len(hull) >= 2 and ((hull[-1][0] - hull[-2][0]) * (p[1] - hull[-2][1])
                                  - (hull[-1][1] - hull[-2][1]) * (p[0] - hull[-2][0])) <= 0:
            hull.pop()  # hull[-1] lies on or above the chord from hull[-2] to p
        hull.append(p)
    return np.array(hull, dtype=float)


def falls_above_line(methods: dict[str, list[list[dict]]], constants: list[list[dict]], rng: np.random.Generator,
                     contrasts: tuple[tuple[str, str], ...] = (), n_boot: int = 1000, q: float = 0.95) -> dict:
    """How many falls (of the courses) each method has above the constant-command line
    (:func:`constant_line` through ``constants``, each one command's rows) at its own mean trial
    time: negative is below the line, fewer falls than any mix of constant commands as slow. A
    method's value is the mean over its replicates (``methods[name]``: one row list per model);
    beyond the line's ends the nearest end's rate holds (a method slower than the slowest constant
    is held to that constant's falls). Courses (rows paired by ``seed``: those every list drove)
    are resampled with all their rows, the constants' included, for 95 % CIs of each method's value
    and of each (a, b) of ``contrasts``: a's value minus b's, both over the same draws, and replicate
    by replicate where both have as many. The CIs are over courses for these models: how much the
    value moves from one training seed to the next is what ``per_replicate`` shows."""
    lists = [rows for reps in methods.values() for rows in reps] + list(constants)
    courses = sorted(set.intersection(*({int(r["seed"]) for r in rows} for rows in lists)))

    def grid(rows: list[dict]) -> np.ndarray:  # [course, (time, fell)]
        by_seed = {int(r["seed"]): r for r in rows}
        return np.array([(float(by_seed[c]["time"]), float(bool(by_seed[c]["fell"]))) for c in courses])

    const = [grid(rows) for rows in constants]
    mine = {name: [grid(rows) for rows in reps] for name, reps in methods.items()}
    n = len(courses)

    def values(idx: np.ndarray) -> tuple[np.ndarray, dict[str, list[float]]]:
        line = constant_line([tuple(g[idx].mean(axis=0)) for g in const])
        return line, {name: [n * (g[idx, 1].mean() - np.interp(g[idx, 0].mean(), line[:, 0], line[:, 1]))
                             for g in reps] for name, reps in mine.items()}

    line, whole = values(np.arange(n))
    draws = [values(rng.integers(0, n, n))[1] for _ in range(n_boot)]
    lo_q, hi_q = (1 - q) / 2, (1 + q) / 2

    def summary(value: float, samples: list[float]) -> dict:
        return {"value": float(value), "ci95": [float(np.quantile(samples, lo_q)), float(np.quantile(samples, hi_q))]}

    out: dict = {"courses": n, "line": [[float(t), float(n * f)] for t, f in line],
                 "constants": [[float(g[:, 0].mean()), int(g[:, 1].sum())] for g in const],  # (time, falls) each
                 "methods": {}, "contrasts": {}}
    for name, reps in mine.items():
        times = [float(g[:, 0].mean()) for g in reps]
        out["methods"][name] = {**summary(np.mean(whole[name]), [np.mean(d[name]) for d in draws]),
                                "per_replicate": [float(v) for v in whole[name]], "time": times,
                                "falls": [int(g[:, 1].sum()) for g in reps],
                                "beyond_line": [None if np.isclose(t, line[:, 0]).any() or line[0, 0] < t < line[-1, 0]
                                                else ("slower" if t > line[-1, 0] else "faster") for t in times]}
    for a, b in contrasts:
        paired = len(whole[a]) == len(whole[b])  # replicate i of each: models of the same training seed
        out["contrasts"][f"{a}_minus_{b}"] = {
            **summary(np.mean(whole[a]) - np.mean(whole[b]), [np.mean(d[a]) - np.mean(d[b]) for d in draws]),
            "per_replicate": [float(x - y) for x, y in zip(whole[a], whole[b], strict=True)] if paired else None}
    return out


def fall_discordance(a: list[bool], b: list[bool]) -> dict:
    """Falls of two methods on the same courses: on how many both fell, only ``a``, only ``b``,
    and the exact two-sided sign test on the discordant courses (McNemar's exact test): the
    chance of a split at least this uneven if either method were as likely to be the one that fell."""
    both = sum(x and y for x, y in zip(a, b, strict=True))
    only_a = sum(x and not y for x, y in zip(a, b, strict=True))
    only_b = sum(y and not x for x, y in zip(a, b, strict=True))
    return {"both": both, "only_a": only_a, "only_b": only_b, "sign_p": sign_test(only_a, only_b)}


def sign_test(k: int, m: int) -> float:
    """Exact two-sided sign test: the chance of a k-to-m split of k + m discordant units, or a more
    uneven one, if each were as likely to go either way."""
    n = k + m
    tail = sum(comb(n, i) for i in range(min(k, m) + 1)) / 2 ** n if n else 0.5
    return min(1.0, 2 * tail)


def course_fall_signs(a: np.ndarray, b: np.ndarray) -> dict:
    """The falls test with the course as the unit: ``a`` and ``b`` are [course, replicate] falls
    (1 or 0; NaN: no pair there). A course counts as ``fewer`` where its pairs add up to fewer falls
    of ``a`` than of ``b``, ``more`` where to more, ``tied`` where to as many; the sign test weighs
    fewer against more. Pairs that share a course, or a shared baseline's one run, make one unit,
    not several. With one replicate this is :func:`fall_discordance`'s test."""
    keep = np.isfinite(a) & np.isfinite(b)
    net = np.where(keep, a, 0.0).sum(axis=1) - np.where(keep, b, 0.0).sum(axis=1)
    used = keep.any(axis=1)
    fewer, more = int(np.sum(used & (net < 0))), int(np.sum(used & (net > 0)))
    return {"fewer": fewer, "more": more, "tied": int(used.sum()) - fewer - more,
            "sign_p": sign_test(fewer, more)}


def constant_commands(sequences: np.ndarray) -> dict[Command, int]:
    """(alpha, dh) -> library index of the candidate that holds it over the whole horizon."""
    return {command_key(s[0, 0], s[0, 1]): k
            for k, s in enumerate(np.asarray(sequences)) if np.allclose(s, s[0])}


def _surface_costs(row: dict, surface: str, candidates: int) -> np.ndarray:
    """[decisions on ``surface``, K] labelled costs of the oracle's candidates in one trial."""
    costs = [c for s, c in zip(row["surface_profile"], row["candidate_costs"], strict=False) if s == surface]
    return np.asarray(costs, dtype=float).reshape(len(costs), candidates)


def expected_cost_table(rows: list[dict], sequences: np.ndarray) -> dict[str, dict]:
    """Per "visual/physical" surface, from the oracle's per-decision candidate costs
    (``candidate_costs``, [decisions][K]): the constant command with the lowest cost averaged
    over the decisions on that surface, the best command in expected cost. Unlike the most
    frequent argmin, which counts a small win as much as a saved fall, the mean weighs a
    fall by its penalty. ``costs`` lists every constant's mean."""
    constants = constant_commands(sequences)
    table = {}
    for surface in sorted({s for r in rows for s in r["surface_profile"]}):
        costs = np.concatenate([_surface_costs(r, surface, len(sequences)) for r in rows])
        if not len(costs):
            continue
        mean = {c: float(costs[:, k].mean()) for c, k in constants.items()}
        best = min(mean, key=mean.get)
        table[surface] = {"command": list(best), "mean_cost": mean[best], "decisions": len(costs),
                          "costs": {f"{a:.2f},{d:+.2f}": v for (a, d), v in mean.items()}}
    return table


def cost_difference_ci(rows: list[dict], sequences: np.ndarray, surface: str, first: Command, second: Command,
                       rng: np.random.Generator, resamples: int = 2000) -> list[float]:
    """95 % bootstrap CI (trials resampled) of mean cost(``first``) - cost(``second``) on ``surface``."""
    constants = constant_commands(sequences)
    per_trial = [c for c in (_surface_costs(r, surface, len(sequences)) for r in rows) if len(c)]
    diffs = [c[:, constants[first]] - c[:, constants[second]] for c in per_trial]
    stats = [np.concatenate([diffs[i] for i in rng.integers(len(diffs), size=len(diffs))]).mean()
             for _ in range(resamples)]
    return [float(x) for x in np.percentile(stats, [2.5, 97.5])]


def best_command_contrasts(rows: list[dict], sequences: np.ndarray, table: dict[str, dict],
                           rng: np.random.Generator) -> list[dict]:
    """For each pair of surfaces that share a look but differ in feel and whose best commands
    (``expected_cost_table``) differ: on each, the CI of its own best command's cost minus the
    other's best. A CI below zero on a surface says its best command is better there, beyond
    the trials' spread."""
    out = []
    names = sorted(table)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            (look_a, feel_a), (look_b, feel_b) = a.split("/"), b.split("/")
            best_a, best_b = tuple(table[a]["command"]), tuple(table[b]["command"])
            if look_a != look_b or feel_a == feel_b or best_a == best_b:
                continue
            out.append({"surfaces": [a, b], "commands": [list(best_a), list(best_b)],
                        "ci95": {a: cost_difference_ci(rows, sequences, a, best_a, best_b, rng),
                                 b: cost_difference_ci(rows, sequences, b, best_b, best_a, rng)}})
    return out


def feel_following(table: dict[str, dict], alpha_span: float, dh_span: float) -> dict[str, float | None]:
    """Per paradox surface "look/feel": where the method's mean command there lies on the way
    from its mean command on true tiles of the look (0) to that on true tiles of the feel (1),
    projected on that segment, each axis in units of the library's span. A mean-based reading
    of following the feel, for methods whose commands spread so that their most frequent one is
    the same everywhere; None where the two true means are too close (under 5 % of a span) to
    tell. An axis the library does not vary (span 0, e.g. ``tss.dhs=[0.0]``) counts for nothing."""
    spans = np.array([alpha_span, dh_span], dtype=float)
    scale = np.divide(1.0, spans, out=np.zeros(2), where=spans > 0)

    def mean(surface: str) -> np.ndarray | None:
        row = table.get(surface)
        return None if row is None else np.array([row["mean_alpha"], row["mean_dh"]]) * scale

    out: dict[str, float | None] = {}
    for surface in table:
        if not is_paradox(surface):
            continue
        visual, physical = surface.split("/")
        look, feel, here = mean(f"{visual}/{visual}"), mean(f"{physical}/{physical}"), mean(surface)
        if look is None or feel is None:
            continue
        gap = feel - look
        out[surface] = float(np.dot(here - look, gap) / np.dot(gap, gap)) if np.linalg.norm(gap) >= 0.05 else None
    return out
