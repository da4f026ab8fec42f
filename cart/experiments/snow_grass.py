"""Paper Fig. 1, the visual-texture paradox: does CART notice, and act on, how the ground feels?

``python -m cart.experiments.snow_grass ckpt=PATH [terrain=grass_ice|grass_rubble]``: the
course's two natural classes (surfaces whose look is their own: snow and grass, grass and ice,
grass and rubble) and its paradox tiles (one look over the other's feel: snow-looking grass,
grass-looking ice, or grass over rubble's hidden stones).
1. Context: CART drives calibration runs on each pure class; the mean context of each
   is its centroid. Along traversals of the course each decision's context is assigned to
   the nearest centroid, for S_hat = [c_t; z_p] and for the vision-only part c_t: when,
   after the first decision on a paradox tile, does it switch to the true feel?
2. Commands: nominal, vision_only (``study.vision_only_ckpt``, a model trained with
   ``ablation=no_proprio``), cart and the oracle drive the same held-out courses. Reported:
   each surface's most frequent command per method, the oracle's best constant command in
   expected cost (its candidates' costs averaged per surface), per paradox visit how many
   decisions until a method's command is the one it gives on true tiles of that feel
   (``switch_fraction``: within 2), which of the two it holds from the third decision on
   (``feel_share``, ``look_share``), where its mean command on paradox tiles lies between its
   means on the look's and the feel's true tiles (``feel_following``), and time, slip per
   second and per metre walked, falls and angular-rate variance per method (``cart.eval.paradox``).
Writes decisions.csv, assignment.png, commands.csv, trials.csv (each method's trials on the
held-out courses), profiles.csv (their commands, ground and forward speed per decision), summary.md (with CART
paired against vision_only and nominal) and, with
``study.results_json``, that JSON file too. The comparison's trials are kept as they finish in
``comparison/trials.jsonl`` (model-based ones keyed by their weights and decision rule, as
``cart.evaluate`` keeps its trials), the calibration runs and traversals in ``context_runs/``:
rerun into the same ``hydra.run.dir`` and only the missing ones drive, e.g. after an
interruption or with a new vision_only model beside the same baselines.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.figure import Figure
from omegaconf import DictConfig, OmegaConf

from cart.errors import ConfigError
from cart.eval import paradox
from cart.eval.csv_rows import write_csv
from cart.eval.jsonsafe import json_safe
from cart.experiments import Study, run_study
from cart.experiments.common import markdown_table

if TYPE_CHECKING:  # the policies load torch; workers import them where they run
    from cart.eval.eval_config import TrialKey
    from cart.eval.policies import Policy, Situation


def natural_classes(cfg: DictConfig) -> tuple[str, ...]:
    """The course's classes that look as they feel (calibration surfaces), in config order."""
    return tuple(dict.fromkeys(str(p.physical) for p in cfg.terrain.surfaces if p.visual == p.physical))


def tile_type(visual: str, physical: str, classes: tuple[str, ...]) -> str:
    if visual != physical and physical in classes:
        return "paradox"
    return physical if visual == physical and physical in classes else "other"


def _drive(args: tuple[DictConfig, TrialKey, Path]) -> tuple[TrialKey, dict]:
    """One CART run on ``key.terrain`` ('paradox', the full course, or a natural class alone) as a
    trial row whose per-decision values are columns (look, feel, command, context), plain data."""
    from cart.config.schema import SurfacePair
    from cart.eval.checkpoints import load_checkpoint
    from cart.eval.closed_loop import run_trial
    from cart.eval.eval_config import course_seeds
    from cart.eval.policies import CartPolicy, selection_rule
    from cart.sim.trial_recording import recording_path
    from cart.tss import build_library

    cfg, key, out = args
    course, seed = key.terrain, key.trial
    run_cfg = cfg.copy()
    if course != "paradox":
        run_cfg.terrain.surfaces = [SurfacePair(course, course)]
    decisions = int(cfg.study.traversal_decisions if course == "paradox" else cfg.study.calibration_decisions)
    library = build_library(OmegaConf.to_object(run_cfg.tss))
    seen: list = []
    policy = CartPolicy(load_checkpoint(cfg.ckpt), "cart", on_decision=seen.append, rule=selection_rule(cfg.eval))
    row = run_trial(run_cfg, library, policy, course_seeds(seed, cfg.difficulty),
                    decisions, warmup=int(cfg.data.warmup_decisions),
                    record_to=recording_path(str(cfg.record), out, f"{course}-seed{seed}"))
    n = len(seen)
    return key, {"terrain": course, "difficulty": key.difficulty, "method": "cart", "trial": seed,
                 "visual": [str(d.observation["visual"]) for d in seen],
                 "physical": [str(d.observation["physical"]) for d in seen],
                 "alpha": [float(a) for a in row["alpha_profile"][:n]], "dh": [float(h) for h in row["dh_profile"][:n]],
                 "context": [np.asarray(d.context, dtype=float).tolist() for d in seen]}


def decision_rows(run: dict, dt: float) -> list[dict]:
    """A context run's columns as one dict per decision (its context an array)."""
    return [{"course": run["terrain"], "seed": run["trial"], "decision": i, "t": i * dt, "visual": visual,
             "physical": run["physical"][i], "alpha": run["alpha"][i], "dh": run["dh"][i],
             "context": np.asarray(run["context"][i])} for i, visual in enumerate(run["visual"])]


def _compare(args: tuple[DictConfig, TrialKey, Path]) -> tuple[TrialKey, dict]:
    """One method's trial row on held-out paradox course ``key.trial`` (with its surface profile)."""
    from cart.eval.checkpoints import load_checkpoint
    from cart.eval.closed_loop import run_trial
    from cart.eval.eval_config import course_seeds
    from cart.eval.policies import look_commands, make_policy, selection_rule
    from cart.sim.trial_recording import recording_path
    from cart.tss import build_library

    cfg, key, out = args
    method, seed = key.method, key.trial
    library = build_library(OmegaConf.to_object(cfg.tss))
    ckpt = cfg.study.vision_only_ckpt if method == "vision_only" else cfg.ckpt
    model = load_checkpoint(ckpt, cfg) if method in ("cart", "vision_only") else None
    policy = make_policy(method, library, model, float(cfg.eval.conservative_alpha),  # unset rule keys: each its own
                         rule=selection_rule(cfg.eval), look_table=look_commands(cfg.eval))
    scores: list[np.ndarray] = []
    if method == "oracle":  # its scores are minus each candidate's labelled cost: kept for the expected-cost table
        policy = _KeepScores(policy, scores)
    row = run_trial(cfg, library, policy, course_seeds(seed, cfg.difficulty), int(cfg.study.traversal_decisions),
                    warmup=int(cfg.data.warmup_decisions),
                    record_to=recording_path(str(cfg.record), out, f"compare-{method}-seed{seed}"))
    if method == "oracle":
        row["candidate_costs"] = [(-s).tolist() for s in scores]
    return key, {**row, "seed": seed, "terrain": key.terrain, "trial": seed}  # the last two key the trial record


def comparison_config(cfg: DictConfig) -> DictConfig:
    """The comparison as the trial record (``cart.eval.trial_store``) keys it: the study's methods,
    vision_only's checkpoint, and of ``study`` only what a comparison trial reads (its length), so
    more courses or methods reuse the trials already driven."""
    return _record_config(cfg, list(cfg.study.methods), {"vision_only": cfg.study.vision_only_ckpt},
                          {"traversal_decisions": int(cfg.study.traversal_decisions)})


def context_config(cfg: DictConfig) -> DictConfig:
    """The calibration runs and traversals as their trial record keys them: CART's checkpoint (by
    weights and rule) and the two run lengths, so more runs of either kind reuse those already driven."""
    return _record_config(cfg, ["cart"], {}, {"calibration_decisions": int(cfg.study.calibration_decisions),
                                              "traversal_decisions": int(cfg.study.traversal_decisions)})


def _record_config(cfg: DictConfig, methods: list[str], checkpoints: dict, study: dict) -> DictConfig:
    out = cfg.copy()
    OmegaConf.set_struct(out, False)
    out.eval.methods = methods
    out.eval.checkpoints = checkpoints
    out.study = study
    return out


def context_keys(cfg: DictConfig) -> list[TrialKey]:
    """The calibration runs on each natural class, then the traversals of the full course."""
    from cart.eval.eval_config import TrialKey

    s, d, base = cfg.study, float(cfg.difficulty), int(cfg.study.seed_offset)
    keys = [TrialKey(c, d, "cart", base + k) for c in natural_classes(cfg) for k in range(int(s.calibration_runs))]
    return keys + [TrialKey("paradox", d, "cart", base + 1000 + k) for k in range(int(s.traversals))]


def comparison_keys(cfg: DictConfig) -> list[TrialKey]:
    """Every method of ``study.methods`` on every comparison course, course by course."""
    from cart.eval.eval_config import TrialKey

    return [TrialKey(str(cfg.terrain.name), float(cfg.difficulty), m, seed)
            for seed in comparison_seeds(cfg.study) for m in cfg.study.methods]


class _KeepScores:
    """A policy that also keeps the scores of each of its decisions (``scores``)."""

    def __init__(self, policy: Policy, scores: list[np.ndarray]) -> None:
        self.policy, self.scores, self.name = policy, scores, policy.name

    @property
    def last_scores(self) -> np.ndarray | None:
        return self.policy.last_scores

    @property
    def last_context(self) -> np.ndarray | None:
        return self.policy.last_context

    def choose(self, episode: Situation, rng: np.random.Generator, blind: bool) -> tuple[float, float, int]:
        choice = self.policy.choose(episode, rng, blind)
        if self.policy.last_scores is not None:
            self.scores.append(np.asarray(self.policy.last_scores, dtype=float))
        return choice


def nearest(x: np.ndarray, centroids: dict[str, np.ndarray]) -> list[str]:
    names = list(centroids)
    dist = np.stack([np.linalg.norm(x - centroids[n], axis=1) for n in names], axis=1)
    return [names[i] for i in dist.argmin(axis=1)]


def switch_latencies(rows: list[dict], key: str, dt: float) -> list[float]:
    """Per paradox-tile visit: decisions from first contact until ``key`` names the tile's
    physical class (NaN: never)."""
    out, i = [], 0
    while i < len(rows):
        if rows[i]["tile"] == "paradox" and (i == 0 or rows[i - 1]["tile"] != "paradox"):
            j = i
            while j < len(rows) and rows[j]["tile"] == "paradox" and rows[j][key] != rows[j]["physical"]:
                j += 1
            out.append(float(j - i) if j < len(rows) and rows[j]["tile"] == "paradox" else float("nan"))
        i += 1
    return out


def _plot(path: Path, rows: list[dict], classes: tuple[str, ...]) -> None:
    fig = Figure(figsize=(8, 4))
    a, b = fig.subplots(2, 1, sharex=True)
    t = np.array([r["t"] for r in rows])
    first, second = classes[0], classes[1]
    palette = ["lightsteelblue", "palegreen", "thistle", "wheat"]
    colours = {c: palette[i % len(palette)] for i, c in enumerate(classes)} | {"paradox": "khaki", "other": "white"}
    dt = t[1] - t[0] if len(t) > 1 else 0.4
    for ax in (a, b):
        for r in rows:
            ax.axvspan(r["t"], r["t"] + dt, color=colours[r["tile"]], lw=0)
    a.step(t, [r["assign_full"] == first for r in rows], where="post", label="S_hat (vision + proprio)")
    a.step(t, [0.03 + (r["assign_vision"] == first) for r in rows], where="post", ls="--",
           label="vision-only c_t")
    a.set_yticks([0, 1], [second, first])
    a.set_title(f"nearest context centroid (background: {first}, {second}, khaki = paradox tile)")
    a.legend(fontsize=7)
    b.step(t, [r["alpha"] for r in rows], where="post", label="alpha")
    b.step(t, [1 + 10 * r["dh"] for r in rows], where="post", label="1 + 10 dh (m)")
    b.set_xlabel("time (s)")
    b.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def _plot_profiles(path: Path, rows: dict[str, dict], dt: float, surface_colour: dict[str, tuple]) -> None:
    """One held-out course: each method's command over time above the ground under its own base
    (a band: look above, feel below; methods reach a tile at different times), and how it ended."""
    fig = Figure(figsize=(9, 0.6 + 1.3 * len(rows)))
    axes = fig.subplots(len(rows), 1, sharex=True, squeeze=False)[:, 0]
    for ax, (method, row) in zip(axes, rows.items(), strict=True):
        for i, surface in enumerate(row["surface_profile"]):
            visual, physical = surface.split("/")
            ax.axvspan(i * dt, (i + 1) * dt, 0.09, 0.18, color=surface_colour[visual], lw=0)
            ax.axvspan(i * dt, (i + 1) * dt, 0.0, 0.09, color=surface_colour[physical], lw=0)
        t = np.arange(len(row["alpha_profile"])) * dt
        ax.step(t, row["alpha_profile"], where="post", label="alpha")
        ax.step(t, 1 + 10 * np.asarray(row["dh_profile"]), where="post", label="1 + 10 dh")
        end = "fell" if row["fell"] else "goal" if row["success"] else "time limit"
        ax.annotate(end, (len(t) * dt, 1.45), fontsize=7, ha="right")
        ax.set_ylabel(method, fontsize=8)
        ax.set_ylim(0.2, 1.6)
    axes[0].legend(fontsize=7, ncol=2, loc="upper left")
    axes[0].set_title("commands over one held-out course; band under each: the look (upper) and feel (lower) "
                      "under that method's base", fontsize=8)
    axes[-1].set_xlabel("time (s)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def comparison_seeds(study: DictConfig) -> list[int]:
    """The held-out course seeds every method drives: ``study.compare_courses`` where given (seeds as
    trials.csv names them, to rerun chosen courses, e.g. recorded), else the first ``compare_trials``."""
    first = int(study.seed_offset) + 2000
    chosen = study.get("compare_courses")
    if chosen is None:
        return [first + k for k in range(int(study.compare_trials))]
    seeds = list(chosen) if OmegaConf.is_list(chosen) or isinstance(chosen, list | tuple) else [chosen]
    if not seeds or not all(isinstance(v, int) and not isinstance(v, bool) for v in seeds):
        raise ConfigError(f"study.compare_courses: a list of course seeds, e.g. [{first},{first + 4}]; got {chosen}")
    if any(v < first for v in seeds) or len(set(seeds)) != len(seeds):
        raise ConfigError(f"study.compare_courses: held-out comparison seeds are >= {first} (study.seed_offset + "
                          f"2000), each once; got {list(seeds)}")
    return seeds


def validate(cfg: DictConfig, out: Path) -> None:
    from cart.eval.checkpoints import load_checkpoint
    from cart.eval.policies import MODEL_BASED, MODEL_FREE, look_commands
    from cart.eval.trial_store import check_directory

    s = cfg.study
    if not cfg.ckpt:
        raise ConfigError("ckpt: required (a CART model.pt, e.g. from python train.py experiment=anymal_snow_grass)")
    if not load_checkpoint(cfg.ckpt, cfg).vision_dims:
        raise ConfigError(f"ckpt: {cfg.ckpt} has no exteroceptive encoders; the study compares vision and proprio")
    if s.calibration_runs < 1 or s.traversals < 1 or s.compare_trials < 0:
        raise ConfigError("study.calibration_runs and study.traversals must be >= 1, study.compare_trials >= 0")
    comparison_seeds(s)
    classes = natural_classes(cfg)
    if len(classes) < 2 or not any(p.visual != p.physical for p in cfg.terrain.surfaces):
        raise ConfigError(f"terrain={cfg.terrain.name}: needs two surfaces that look as they feel and a paradox "
                          "surface (one look over another feel), e.g. terrain=snow_grass, grass_ice or grass_rubble")
    allowed = MODEL_FREE + MODEL_BASED
    for method in s.methods:
        if method not in allowed:
            raise ConfigError(f"study.methods: unknown method {method!r}; allowed: {', '.join(allowed)}")
    look_commands(cfg.eval, s.methods)
    if "vision_only" in s.methods:
        if not s.vision_only_ckpt:
            raise ConfigError("study.vision_only_ckpt: required with vision_only in study.methods (a model.pt from "
                              "python train.py ... ablation=no_proprio), or drop vision_only from study.methods")
        load_checkpoint(s.vision_only_ckpt, cfg)
    check_directory(context_config(cfg), out / CONTEXT_DIR)  # a rerun resumes only the same runs
    check_directory(comparison_config(cfg), out / COMPARISON_DIR)  # and the same comparison


def run(cfg: DictConfig, out: Path, progress: bool = True) -> dict:
    """Calibration centroids per natural class, then the traversals' decisions, each assigned to
    the nearest centroid (full context and vision-only), with the switch latencies per visit;
    then every method of ``study.methods`` on the held-out comparison courses (both resumed, from
    ``out/context_runs`` and ``out/comparison``: a rerun into the same directory drives only the
    runs not yet there)."""
    from cart.eval.checkpoints import load_checkpoint
    from cart.eval.runner import resume_trials

    s = cfg.study
    classes = natural_classes(cfg)
    vision = load_checkpoint(cfg.ckpt, cfg).vision_dims  # c_t's place in the context (each member's, in an ensemble)
    dt = float(cfg.tss.decision_dt)
    driven = resume_trials(context_config(cfg), out / CONTEXT_DIR, context_keys(cfg), _drive,
                           lambda key: (cfg, key, out), int(s.workers), progress, "calibration and traversal runs")
    runs = [decision_rows(run, dt) for run in driven]
    calib = [r for run in runs[:-int(s.traversals)] for r in run if r["physical"] == r["course"]]
    centroids = {}
    for part, sl in (("full", slice(None)), ("vision", vision)):
        centroids[part] = {c: np.mean([r["context"][sl] for r in calib if r["physical"] == c], axis=0)
                           for c in classes if any(r["physical"] == c for r in calib)}
    if len(centroids["full"]) < 2:
        raise ConfigError("study.calibration_decisions: too short to reach both surfaces; raise it")
    traversals = runs[-int(s.traversals):]
    latencies: dict[str, list[float]] = {"full": [], "vision": []}
    for rows in traversals:
        x = np.array([r["context"] for r in rows])
        for part, sl in (("full", slice(None)), ("vision", vision)):
            for r, a in zip(rows, nearest(x[:, sl], centroids[part]), strict=True):
                r[f"assign_{part}"] = a
        for r in rows:
            r["tile"] = tile_type(r["visual"], r["physical"], classes)
        for part in latencies:
            latencies[part] += switch_latencies(rows, f"assign_{part}", dt)
    keys = comparison_keys(cfg)
    compared = resume_trials(comparison_config(cfg), out / COMPARISON_DIR, keys, _compare, lambda key: (cfg, key, out),
                             int(s.workers), progress, "method comparison")
    by_method: dict[str, list[dict]] = {}
    for key, row in zip(keys, compared, strict=True):
        by_method.setdefault(key.method, []).append(row)
    return {"traversals": traversals, "latencies": latencies, "classes": classes, "compared": by_method}


def _command_report(by_method: dict[str, list[dict]], dt: float, sequences: np.ndarray) -> dict:
    tables = {m: paradox.command_table(rows) for m, rows in by_method.items()}
    out = {"oracle_commands": {k: v["command"] for k, v in tables.get("oracle", {}).items()},
           "command_tables": tables,
           "methods": {m: paradox.method_metrics(rows) for m, rows in by_method.items()},
           "fall_hazard": {m: paradox.fall_hazard(rows) for m, rows in by_method.items()}}
    spans = np.ptp(sequences.reshape(-1, 2), axis=0)
    out["feel_following"] = {m: paradox.feel_following(t, *spans) for m, t in tables.items()
                             if m in ("cart", "vision_only", "oracle")}
    if "oracle" in by_method:
        best = paradox.expected_cost_table(by_method["oracle"], sequences)
        out["oracle_best_commands"] = {k: v["command"] for k, v in best.items()}
        out["oracle_expected_cost_table"] = best
        out["best_command_contrasts"] = paradox.best_command_contrasts(by_method["oracle"], sequences, best,
                                                                       np.random.default_rng(0))
    rng = np.random.default_rng(0)
    out["paired"] = {f"cart_vs_{b}": paradox.paired_against(by_method, "cart", b, rng)
                     for b in ("vision_only", "look_only", "nominal") if "cart" in by_method and b in by_method}
    for method, key in (("cart", ""), ("vision_only", "_vision_only")):
        if method not in by_method:
            continue
        out.update({f"{k}{key}": v for k, v in paradox.feel_switching(by_method[method], dt).items()})
    return out


def _profile_rows(method: str, row: dict) -> list[dict]:
    """A trial's decisions as profiles.csv rows: the ground, the command and the base's mean forward
    speed (m/s) while it applied (what the robot carries onto the next tile; blank where the row has none)."""
    speeds = row.get("speed_profile") or []
    return [{"method": method, "seed": row["seed"], "decision": i, "surface": surface, "alpha": command[0],
             "dh": command[1], "speed": speeds[i] if i < len(speeds) else None}
            for i, (surface, command) in enumerate(paradox.decisions(row))]


def _fall_pairs(pairs: dict) -> str:
    return (f"both {pairs['both']}, only the first {pairs['only_a']}, only the second {pairs['only_b']}; "
            f"exact sign test p = {pairs['sign_p']:.2f}")


def report(cfg: DictConfig, measured: dict, out: Path) -> dict:
    from cart.eval.checkpoints import load_checkpoint
    from cart.eval.policies import applied_rule, look_commands, selection_rule

    s, dt = cfg.study, float(cfg.tss.decision_dt)
    rules = {"cart": applied_rule(load_checkpoint(cfg.ckpt), cfg.eval).as_dict()}
    if "vision_only" in s.methods:
        rules["vision_only"] = applied_rule(load_checkpoint(s.vision_only_ckpt), cfg.eval).as_dict()
    traversals, latencies, classes = measured["traversals"], measured["latencies"], measured["classes"]
    flat = [{k: v for k, v in r.items() if k != "context"} for rows in traversals for r in rows]
    write_csv(out / "decisions.csv", flat)
    _plot(out / "assignment.png", traversals[0], classes)
    commands = [[tile, float(np.mean([r["alpha"] for r in flat if r["tile"] == tile])),
                 float(np.mean([r["dh"] for r in flat if r["tile"] == tile])),
                 sum(r["tile"] == tile for r in flat)]
                for tile in (*classes, "paradox") if any(r["tile"] == tile for r in flat)]
    agree = {part: float(np.mean([r[f"assign_{part}"] == r["physical"] for r in flat if r["tile"] != "other"]))
             for part in latencies}
    from cart.tss import build_library

    sequences = build_library(OmegaConf.to_object(cfg.tss)).sequences
    compared = _command_report(measured["compared"], dt, sequences) if measured["compared"] else {}

    def describe(v: list[float]) -> str:
        got = [x for x in v if np.isfinite(x)]
        return (f"switched in {len(got)} of {len(v)} paradox visits, after {np.mean(got):.1f} decisions "
                f"({np.mean(got) * dt:.1f} s) on average" if got else f"never switched in {len(v)} paradox visits")

    lines = [f"# The visual-texture paradox on {cfg.terrain.name} (paper Fig. 1)", "",
             f"{cfg.robot.name}; centroids of {' and '.join(classes)} from {s.calibration_runs} runs per pure "
             f"surface; {len(traversals)} traversals of the course; decisions every {dt} s.", "",
             f"- Full context S_hat: {describe(latencies['full'])}; nearest centroid = true physical class on "
             f"{100 * agree['full']:.0f} % of natural and paradox decisions.",
             f"- Vision-only c_t: {describe(latencies['vision'])}; agreement {100 * agree['vision']:.0f} %.", "",
             "CART's commands per tile type along the traversals:", "",
             *markdown_table(["tile", "mean alpha", "mean dh (m)", "decisions"], commands), ""]
    if compared:
        rows = [[m, surface, str(tuple(v["command"])), f"{100 * v['share']:.0f} %", f"{v['mean_alpha']:.2f}",
                 f"{v['mean_dh']:+.3f}", v["decisions"]]
                for m, table in compared["command_tables"].items() for surface, v in table.items()]
        write_csv(out / "commands.csv", [dict(zip(["method", "surface", "command", "share", "mean_alpha", "mean_dh",
                                                   "decisions"], r, strict=True)) for r in rows])
        write_csv(out / "trials.csv", [{"method": m, **{k: r[k] for k in TRIAL_COLUMNS}}
                                       for m, trials in measured["compared"].items() for r in trials])
        # per decision, so later analyses of the commands need no rerun
        write_csv(out / "profiles.csv", [p for m, trials in measured["compared"].items() for r in trials
                                         for p in _profile_rows(m, r)])
        lines += [f"Held-out comparison courses ({len(comparison_seeds(s))} per method): most frequent command per "
                  "look/feel surface (the oracle's row is the best-command table):", "",
                  *markdown_table(["method", "look/feel", "most frequent (alpha, dh)", "share", "mean alpha",
                                   "mean dh", "decisions"], rows), "",
                  *markdown_table(["method", "time (s)", "slip (m/s)", "slip per metre walked", "fell", "success",
                                   "angular-rate var"],
                                  [[m, f"{v['time']:.1f}", f"{v['slip']:.3f}", f"{v['slip_per_m']:.3f}",
                                    f"{v['fell']:.2f}", f"{v['success']:.2f}", f"{v['angular_rate_var']:.3f}"]
                                   for m, v in compared["methods"].items()]), ""]
        if "oracle_expected_cost_table" in compared:
            lines += ["The oracle's best constant command in expected cost (its candidates' labelled costs averaged "
                      "over its decisions on each surface; a fall weighs by its penalty):", "",
                      *markdown_table(["look/feel", "best (alpha, dh)", "mean cost", "nominal (1.0, 0.0)",
                                       "decisions"],
                                      [[surface, str(tuple(v["command"])), f"{v['mean_cost']:.3f}",
                                        f"{v['costs'].get('1.00,+0.00', float('nan')):.3f}", v["decisions"]]
                                       for surface, v in compared["oracle_expected_cost_table"].items()]), ""]
            lines += [f"- {c['surfaces'][0]} vs {c['surfaces'][1]} (same look): own best minus the other's best, "
                      "95 % CI: " + "; ".join(f"{k} [{lo:+.3f}, {hi:+.3f}]" for k, (lo, hi) in c["ci95"].items())
                      for c in compared["best_command_contrasts"]]
        for method, following in compared["feel_following"].items():
            lines += [f"- {method} follows the feel on {surface}: {value:.2f} of the way from its mean command on "
                      f"true {surface.split('/')[0]} to that on true {surface.split('/')[1]}"
                      for surface, value in following.items() if value is not None]
        for key in ("", "_vision_only"):
            if f"switch_fraction{key}" in compared:
                visits = compared[f"switch_visits{key}"]
                lines.append(f"- switch_fraction{key}: {compared[f'switch_fraction{key}']:.2f} of {visits} paradox "
                             "visits (those where its commands on the two true classes differ) followed the feel "
                             "within 2 decisions" if visits else
                             f"- switch_fraction{key}: undefined, its most frequent commands on the two true "
                             "classes are the same")
            if compared.get(f"held_visits{key}"):
                lines.append(f"- held from the 3rd decision on the tile{key.replace('_', ' ')}: the feel's command on "
                             f"{compared[f'feel_share{key}']:.2f}, the look's on {compared[f'look_share{key}']:.2f} of "
                             f"the decisions (mean over {compared[f'held_visits{key}']} visits)")
        for name, cmp in compared["paired"].items():
            lines.append(f"- {name.replace('_', ' ')}, paired over {cmp['courses']} courses (95 % CI): time x"
                         f"{cmp['time_ratio']:.2f} [{cmp['time_ratio_ci95'][0]:.2f}, {cmp['time_ratio_ci95'][1]:.2f}] "
                         f"on the {cmp['time_courses']} both crossed; slip over the course x{cmp['slip_ratio']:.2f} "
                         f"[{cmp['slip_ratio_ci95'][0]:.2f}, {cmp['slip_ratio_ci95'][1]:.2f}]; slip per second x"
                         f"{cmp['slip_per_s_ratio']:.2f}; falls {cmp['falls'][0]} vs {cmp['falls'][1]} "
                         f"({_fall_pairs(cmp['fall_pairs'])})")
            for physical, tiles in cmp.get("tile_falls", {}).items():
                if tiles["both"] + tiles["only_a"] + tiles["only_b"]:
                    lines.append(f"  - on the same {physical} tiles ({tiles['visits']} visits both made): falls "
                                 f"{_fall_pairs(tiles)}; on tiles one alone reached "
                                 f"{tiles['unpaired_falls'][0]} vs {tiles['unpaired_falls'][1]}")
        first = {m: rows[0] for m, rows in measured["compared"].items()}
        # a feel is drawn in the colour of the look of the same name (each physical class has one)
        _plot_profiles(out / "command_profiles.png", first, dt, OmegaConf.to_object(cfg.surfaces).visual_rgb())
    (out / "summary.md").write_text("\n".join(lines) + "\n")

    def mean_finite(v: list[float]) -> float:
        got = [x for x in v if np.isfinite(x)]
        return float(np.mean(got)) * dt if got else float("nan")

    result = {"dir": str(out), "terrain": str(cfg.terrain.name),
              "command": "python -m cart.experiments.snow_grass " + " ".join(sys.argv[1:]),
              "switch_s": {k: mean_finite(v) for k, v in latencies.items()},
              "switched_visits": {k: int(np.isfinite(v).sum()) for k, v in latencies.items()},
              "paradox_visits": len(latencies["full"]), "agreement": agree,
              "selection_rule": selection_rule(cfg.eval).as_dict(),  # both models' overrides (null: each its own)
              "applied_rules": rules,  # the margin and hold each model ran with (its own where the above is null)
              "look_commands": look_commands(cfg.eval),  # look_only's table (null: not set)
              # the constant command's speed (benchmarks/paradox_replicates.py draws its trade-off line from it)
              "conservative_alpha": float(cfg.eval.conservative_alpha) if "conservative" in s.methods else None,
              **{k: v for k, v in compared.items() if k != "command_tables"},
              "oracle_table": compared.get("command_tables", {}).get("oracle", {}),
              "cart_table": compared.get("command_tables", {}).get("cart", {}),
              "vision_only_table": compared.get("command_tables", {}).get("vision_only", {})}
    if s.results_json:
        Path(s.results_json).write_text(json.dumps(json_safe(result), indent=1) + "\n")
    return result



COMPARISON_DIR = "comparison"  # the comparison's trial record (evaluation.json, trials.jsonl) in the run directory
CONTEXT_DIR = "context_runs"  # the calibration runs' and traversals' record, likewise
TRIAL_COLUMNS = ("seed", "success", "fell", "time", "distance", "slip", "angular_rate_var")  # trials.csv, per method
STUDY = Study("snow_grass", validate, run, report)


def main() -> None:
    run_study(STUDY)


if __name__ == "__main__":
    main()
