"""One paradox course's held-out comparison pooled over replicates (models trained with other seeds).

Each study directory is the output of one ``python -m cart.experiments.snow_grass`` run (what
``benchmarks/paradox.py`` drives) on the same course and the same held-out courses, with one
replicate's models. ``method``'s rows in a directory are that replicate's; so are a baseline's
where every directory holds it (a learned twin trained with the same seed). A baseline only one
directory holds is taken as the same for every replicate: a command that does not depend on the
training seed (nominal, look_only), driven once. Per replicate and pooled, ``method`` against
each baseline as the study's ``paired`` has it (``cart.eval.paradox.paired_replicates``: courses
resampled with all their replicates' pairs; the falls tested pair by pair, ``fall_pairs``, and
course by course, ``fall_courses``, where a course whose replicates share a baseline's run counts once).

    python benchmarks/paradox_replicates.py studies=DIR,DIR[,...] [method=cart]
        [baselines=vision_only,look_only,nominal] [shared=DIR,...] [constants=DIR,DIR,...] [result=STEM]
        [figure=PNG]

Writes benchmarks/results/STEM.json (default paradox_replicates) and a chart of each method's falls
against its mean trial time, one point per replicate (docs/STEM.png unless ``figure=`` names another
file): where each model sits between caution and speed.

``shared`` names studies of such seed-independent commands alone (e.g. ``study.methods=[look_only]``
on the same held-out courses, driven after the replicates' studies): their methods join the
baselines, one run for every replicate; with ``shared``, one study in ``studies`` is enough (one
model pair against commands driven apart). A learned method (cart, vision_only, blind) or a method a
replicate's study holds too is refused there: which rows would count is then ambiguous.

``constants`` names studies of one constant command each (``study.methods=[conservative]`` with
``eval.conservative_alpha=A``) on the same courses. With nominal (the constant 1.0) they draw the
constant-command line (``cart.eval.paradox.constant_line``), and every method gets its falls above
that line at its own mean time, per replicate and pooled, with the main method's difference to each
baseline (the file's ``falls_above_line``): does a model buy more safety for its time than a command
that never looks or feels could?
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
from command_line import rerun_command
from evaluation_bench import ROOT, check_stem, run, split_arg, write_result
from matplotlib.figure import Figure

from cart.errors import ConfigError
from cart.eval import paradox
from cart.experiments.snow_grass import TRIAL_COLUMNS

BASELINES = "vision_only,look_only,nominal"
LEARNED = ("cart", "vision_only", "blind")  # methods whose rows depend on a training seed


def study_rows(study: Path) -> tuple[dict, dict[str, list[dict]]]:
    """A study directory's result.json and its trials.csv rows per method (typed)."""
    for name in ("result.json", "trials.csv"):
        if not (study / name).is_file():
            raise ConfigError(f"studies: {study} has no {name} (the output directory of python -m "
                              f"cart.experiments.snow_grass)")
    try:
        result = json.loads((study / "result.json").read_text())
        str(result["terrain"])
    except (ValueError, KeyError, TypeError) as err:
        raise ConfigError(f"studies: {study}/result.json is not a study's result (no course name: {err})") from None
    by_method: dict[str, list[dict]] = {}
    with open(study / "trials.csv", newline="") as f:
        for line, r in enumerate(csv.DictReader(f), start=2):
            try:
                row = {"seed": int(r["seed"]), "success": r["success"] == "True", "fell": r["fell"] == "True",
                       **{k: float(r[k]) for k in ("time", "distance", "slip", "angular_rate_var")}}
            except (KeyError, TypeError, ValueError) as err:
                raise ConfigError(f"studies: {study}/trials.csv line {line}: not a trial row of "
                                  f"method, {', '.join(TRIAL_COLUMNS)} ({err})") from None
            by_method.setdefault(r["method"], []).append(row)
    attach_profiles(study, by_method)
    return result, by_method


def attach_profiles(study: Path, by_method: dict[str, list[dict]]) -> None:
    """Each trial row's ground and command per decision (``surface_profile``, ``alpha_profile``,
    ``dh_profile``, and ``speed_profile`` where the file has speeds) from the study's profiles.csv, so
    the pooled comparison pairs falls tile by tile too (``tile_falls``); a study without one (or a
    trial it lacks) leaves the rows as they are and the pooled comparison goes by course alone."""
    path = study / "profiles.csv"
    if not path.is_file():
        return
    profiles: dict[tuple[str, int], list[tuple]] = {}
    with open(path, newline="") as f:
        for line, r in enumerate(csv.DictReader(f), start=2):
            try:
                speed = float(r["speed"]) if r.get("speed") else None  # blank: a row recorded without speeds
                profiles.setdefault((r["method"], int(r["seed"])), []).append(
                    (int(r["decision"]), str(r["surface"]), float(r["alpha"]), float(r["dh"]), speed))
            except (KeyError, TypeError, ValueError) as err:
                raise ConfigError(f"studies: {path} line {line}: not a profile row of method, seed, decision, "
                                  f"surface, alpha, dh ({err})") from None
    for method, rows in by_method.items():
        for row in rows:
            got = sorted(profiles.get((method, row["seed"]), []))
            if not got:
                continue
            for i, key in enumerate(("surface_profile", "alpha_profile", "dh_profile", "speed_profile"), start=1):
                row[key] = [g[i] for g in got]
            if None in row["speed_profile"]:
                del row["speed_profile"]


def baseline_rows(studies: list[dict[str, list[dict]]], baseline: str, paths: list[Path],
                  driven_apart: set[str]) -> tuple[list[list[dict]], bool]:
    """The baseline's rows to pair with each replicate (its own, or the one directory's that holds
    them), and whether they are that one directory's, shared by every replicate (always so for a
    ``shared`` study's method, in ``driven_apart``, even where one study is all there is)."""
    holders = [rows[baseline] for rows in studies if baseline in rows]
    if baseline in driven_apart:
        return holders * len(studies), True
    if len(holders) == len(studies):
        return holders, False
    if len(holders) == 1:
        return holders * len(studies), True
    held = ", ".join(str(p) for p, rows in zip(paths, studies, strict=True) if baseline in rows)
    raise ConfigError(f"baselines: {baseline} is in {len(holders)} of {len(studies)} studies ({held or 'none'}); "
                      f"allowed: in every study (one per replicate) or in exactly one (the same for all)")


def add_shared(shared_arg: str, terrain: str, courses: list[int], rows: list[dict[str, list[dict]]],
               method: str) -> tuple[list[str], set[str]]:
    """The ``shared`` studies' methods, added to the first replicate's rows (so each is a baseline
    exactly one directory holds, the same for every replicate); the studies and the methods added."""
    added, names = [], set()
    for path in [Path(p) for p in shared_arg.split(",") if p]:
        result, by_method = study_rows(path)
        if result["terrain"] != terrain:
            raise ConfigError(f"shared: {path} drove {result['terrain']}, the studies {terrain}; "
                              f"one course per pooling")
        for name, trials in by_method.items():
            if name == method or name in LEARNED:
                raise ConfigError(f"shared: {path} holds {name}, a learned method whose rows depend on the training "
                                  f"seed; allowed there: seed-independent commands (nominal, look_only, conservative, "
                                  f"oracle), a learned model's rows go in studies=")
            if any(name in by for by in rows):
                raise ConfigError(f"shared: {path} holds {name}, which a study in studies= (or another shared study) "
                                  f"holds too; give each method's rows once")
            if sorted(r["seed"] for r in trials) != courses:
                raise ConfigError(f"shared: {path} drove other courses than the studies ({name}); use the same "
                                  f"study.compare_trials and eval split")
            rows[0][name] = trials
            names.add(name)
        added.append(str(path))
    return added, names


def plot(path: Path, rows: list[dict[str, list[dict]]], methods: list[str], shared: list[str], title: str,
         line: dict | None = None) -> None:
    """Falls (of the courses) against mean trial time per method, one marker per replicate, and the
    constant-command line where there is one."""
    fig = Figure(figsize=(6.4, 4.2))
    ax = fig.add_subplot()
    if line:
        vertices = np.array(line["line"])
        ax.plot(vertices[:, 0], vertices[:, 1], color="0.6", lw=1, zorder=0, label="constant-command line")
        for alpha, (t, falls) in line["points"].items():
            ax.scatter(t, falls, marker="x", color="0.4", zorder=1)
            ax.annotate(f"alpha {alpha}", (t, falls), textcoords="offset points", xytext=(4, 4), fontsize=7)
    markers = "os^Dv<>p"
    for colour, method in enumerate(methods):
        holders = [(i, by[method]) for i, by in enumerate(rows) if method in by]
        for i, trials in holders:
            label = method if method in shared else f"{method}, replicate {i}"
            ax.scatter(np.mean([r["time"] for r in trials]), sum(r["fell"] for r in trials), s=60,
                       color=f"C{colour}", marker="o" if method in shared else markers[i % len(markers)], label=label)
    ax.set_xlabel("mean trial time (s)")
    ax.set_ylabel(f"falls (of {len(rows[0][methods[0]])} courses)")
    ax.set_title(f"{title}: replicate i is the i-th study directory", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight")


def constant_line_block(constants_arg: str, terrain: str, courses: list[int], rows: list[dict[str, list[dict]]],
                        method: str, baselines: list[str], shared: list[str]) -> dict:
    """The constant-command line from the ``constants`` studies (and nominal, the constant 1.0, where a
    study holds it) and each method's falls above it (:func:`cart.eval.paradox.falls_above_line`)."""
    constants: dict[str, list[dict]] = {}
    for path in [Path(p) for p in constants_arg.split(",") if p]:
        result, by_method = study_rows(path)
        alpha = result.get("conservative_alpha")
        if "conservative" not in by_method or not isinstance(alpha, (int, float)):
            raise ConfigError(f"constants: {path} is not a constant-command study (its trials.csv needs conservative "
                              f"rows and its result.json conservative_alpha: study.methods=[conservative])")
        if result["terrain"] != terrain or sorted(r["seed"] for r in by_method["conservative"]) != courses:
            raise ConfigError(f"constants: {path} drove other courses than the studies ({result['terrain']}); "
                              f"use the same terrain, study.compare_trials and eval split")
        if f"{alpha:g}" in constants:
            raise ConfigError(f"constants: two studies of alpha {alpha:g}; one per constant command")
        constants[f"{alpha:g}"] = by_method["conservative"]
    nominal = [by["nominal"] for by in rows if "nominal" in by]
    if nominal and "1" not in constants:
        constants["1"] = nominal[0]
    if len(constants) < 2:
        raise ConfigError(f"constants={constants_arg}: the line needs two constant commands (with nominal's, if a "
                          f"study holds it); found {', '.join(constants) or 'none'}")
    scored = {m: [by[m] for by in rows if m in by][:1 if m in shared else None] for m in [method, *baselines]}
    alphas = sorted(constants, key=float)
    line = paradox.falls_above_line(scored, [constants[a] for a in alphas], np.random.default_rng(0),
                                    tuple((method, b) for b in baselines))
    line["points"] = dict(zip(alphas, line.pop("constants"), strict=True))  # each constant's point, by its alpha
    return line


def main(argv: list[str]) -> dict:
    studies_arg, argv = split_arg(argv, "studies", "")
    method, argv = split_arg(argv, "method", "cart")
    baselines_arg, argv = split_arg(argv, "baselines", BASELINES)
    shared_arg, argv = split_arg(argv, "shared", "")
    constants_arg, argv = split_arg(argv, "constants", "")
    stem, argv = split_arg(argv, "result", "paradox_replicates")
    check_stem("result=", stem)
    figure_text, argv = split_arg(argv, "figure", "")
    figure = Path(figure_text) if figure_text else ROOT / "docs" / f"{stem}.png"
    if argv:
        raise ConfigError(f"{argv[0]}: unknown argument; allowed: studies=, method=, baselines=, shared=, constants=, "
                          "result=, figure=")
    paths = [Path(p) for p in studies_arg.split(",") if p]
    least = 1 if shared_arg else 2  # one replicate is worth pooling only against studies driven apart
    if len(paths) < least or len({p.resolve() for p in paths}) != len(paths):
        raise ConfigError(f"studies={studies_arg!r}: two or more different study directories, comma-separated "
                          f"(one with shared=)")
    loaded = [study_rows(p) for p in paths]
    results, rows = [r for r, _ in loaded], [m for _, m in loaded]
    terrains = {r["terrain"] for r in results}
    if len(terrains) != 1:
        raise ConfigError(f"studies: they drove different courses ({', '.join(sorted(terrains))}); "
                          f"one course per pooling")
    for path, by_method in zip(paths, rows, strict=True):
        if method not in by_method:
            raise ConfigError(f"method={method}: {path}/trials.csv has no rows of it "
                              f"(has {', '.join(sorted(by_method))})")
    courses = [sorted(r["seed"] for r in by_method[method]) for by_method in rows]
    if any(c != courses[0] for c in courses):
        raise ConfigError("studies: their held-out courses differ (trials.csv seeds); pool studies of the same "
                          "study.compare_trials and eval split")
    terrain = next(iter(terrains))
    shared_studies, shared_methods = add_shared(shared_arg, terrain, courses[0], rows, method)
    baselines = [b for b in baselines_arg.split(",") if b and any(b in by_method for by_method in rows)]
    if not baselines:
        raise ConfigError(f"baselines={baselines_arg}: none is in any study's trials.csv")
    found = {b: baseline_rows(rows, b, paths, shared_methods) for b in baselines}
    against, shared = {b: r for b, (r, _) in found.items()}, [b for b, (_, one) in found.items() if one]
    per_replicate = []
    for i, (path, by_method) in enumerate(zip(paths, rows, strict=True)):
        rng = np.random.default_rng(0)  # as the study's own draws: a replicate's line repeats its study's paired
        per_replicate.append({"study": str(path), "command": results[i].get("command"),
                              "paired": {f"{method}_vs_{b}": paradox.paired_replicates(
                                  [(by_method[method], against[b][i])], rng) for b in baselines}})
    rng, pooled = np.random.default_rng(0), {}
    for b in baselines:
        pooled[f"{method}_vs_{b}"] = paradox.paired_replicates(
            [(by_method[method], theirs) for by_method, theirs in zip(rows, against[b], strict=True)], rng)
    line = constant_line_block(constants_arg, terrain, courses[0], rows, method, baselines, shared) \
        if constants_arg else None
    plot(figure, rows, [method, *baselines], shared, terrain, line)
    out = {"command": rerun_command(__file__, [f"studies={studies_arg}",
                                  f"method={method}", f"baselines={baselines_arg}",
                                  *([f"shared={shared_arg}"] if shared_arg else []),
                                  *([f"constants={constants_arg}"] if constants_arg else []), f"result={stem}",
                                  *([f"figure={figure_text}"] if figure_text else [])]),
           "terrain": terrain, "method": method, "replicates": len(paths), "courses": len(courses[0]),
           "shared_baselines": shared, "shared_studies": shared_studies, "pooled": pooled,
           "per_replicate": per_replicate,
           **({"falls_above_line": line} if line else {}),
           "figure": str(figure.relative_to(ROOT)) if figure.is_relative_to(ROOT) else str(figure)}
    return write_result(stem, out)


if __name__ == "__main__":
    run(main)
