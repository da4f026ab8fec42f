"""Paper Fig. 4: CART under exteroceptive dropout.

``python -m cart.experiments.blind_phase ckpt=PATH``: over ``study.sequences`` courses,
alternating normal and blind intervals. The baseline is the low-level controller alone
(nominal command; our controller is blind by construction, so masking changes only its
exteroceptive features, the height scan, used for the embedding comparison).
Baseline+CART masks c_t during blind intervals and selects from S_blind = [0; z_p].
Writes runs.csv, blind_metrics.png (CART / baseline per run), velocity_profile.png
(blind intervals shaded), context_tsne.png and summary.md with the centroid-shift ratio.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from omegaconf import DictConfig, OmegaConf

from cart.errors import ConfigError
from cart.eval.csv_rows import write_csv
from cart.experiments import Study, run_study
from cart.experiments.common import markdown_table, parallel_map
from cart.experiments.embedding import centroid_shift, tsne

# per run: body vibration, stance slip per second and forward speed (runs that fall end
# early, so totals and durations would not compare)
METRICS = ("angular_rate_var", "slip_rate", "speed")


def blind_schedule(normal: int, blind: int, n: int) -> list[bool]:
    """Alternating intervals, normal first: [F]*normal + [T]*blind + ..."""
    return [(i % (normal + blind)) >= normal for i in range(n)]


def _sequence(args: tuple[DictConfig, int, Path]) -> dict:
    from cart.eval.checkpoints import load_checkpoint
    from cart.eval.closed_loop import run_trial
    from cart.eval.eval_config import course_seeds
    from cart.eval.policies import CartPolicy, FixedCommand
    from cart.sim.trial_recording import recording_path
    from cart.tss import build_library

    cfg, i, out = args
    s = cfg.study
    library = build_library(OmegaConf.to_object(cfg.tss))
    schedule = blind_schedule(int(s.normal_decisions), int(s.blind_decisions), int(s.max_decisions))
    seed = int(s.seed_offset) + i
    decisions: list = []
    runs = {}
    for method, policy in (("baseline", FixedCommand("baseline", 1.0, 0.0)),
                           ("baseline+cart", CartPolicy(load_checkpoint(cfg.ckpt), "baseline+cart",
                                                        on_decision=decisions.append))):
        row = run_trial(cfg, library, policy, course_seeds(seed, cfg.difficulty), int(s.max_decisions),
                        blind_schedule=schedule, warmup=int(cfg.data.warmup_decisions),
                        record_to=recording_path(str(cfg.record), out, f"sequence{i}-{method.replace('+', '_')}"))
        row.update(slip_rate=row["slip"] / row["time"], speed=row["distance"] / row["time"])
        runs[method] = row
    # The baseline's exteroceptive features: its height scan (zeroed when masked) and proprio.
    feats = [np.concatenate([d.observation["height_scan"], d.observation["proprio"][-1]]) for d in decisions]
    blind_feats = [np.concatenate([np.zeros_like(d.observation["height_scan"]), d.observation["proprio"][-1]])
                   for d in decisions]
    return {"sequence": i, "runs": runs, "physical": [str(d.observation["physical"]) for d in decisions],
            "cart": np.array([d.context for d in decisions]),
            "cart_blind": np.array([d.blind_context for d in decisions]),
            "baseline": np.array(feats), "baseline_blind": np.array(blind_feats)}


def _plots(out: Path, results: list[dict], dt: float, tsne_views: dict, names: list[str]) -> None:
    n = len(results)
    fig = Figure(figsize=(7, 1.6 * n + 0.6))
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)
    for ax, r in zip(axes[:, 0], results, strict=True):
        run = r["runs"]["baseline+cart"]
        t = np.arange(len(run["alpha_profile"])) * dt
        for j, blind in enumerate(run["blind_profile"]):
            if blind:
                ax.axvspan(j * dt, (j + 1) * dt, color="0.85", lw=0)
        ax.step(t, run["alpha_profile"], where="post")
        ax.set_ylabel(f"seq {r['sequence']}\nalpha")
    axes[-1, 0].set_xlabel("time (s); grey: exteroception masked")
    fig.suptitle("CART velocity scale during blind-phase runs")
    fig.tight_layout()
    fig.savefig(out / "velocity_profile.png", dpi=120)

    fig = Figure(figsize=(7, 3.2))
    ax = fig.subplots()
    width = 0.8 / len(METRICS)
    for j, key in enumerate(METRICS):
        ratios = [r["runs"]["baseline+cart"][key] / r["runs"]["baseline"][key] for r in results]
        ax.bar(np.arange(n) + (j - 1) * width, ratios, width, label=key)
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_xticks(range(n), [f"seq {r['sequence']}" for r in results])
    ax.set_ylabel("Baseline+CART / Baseline")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "blind_metrics.png", dpi=120)

    fig = Figure(figsize=(5.2 * len(tsne_views), 4.8))
    axes = fig.subplots(1, len(tsne_views), squeeze=False)
    for ax, (title, (emb, labels, blind)) in zip(axes[0], tsne_views.items(), strict=True):
        for c in np.unique(labels):
            for is_blind, marker in ((False, "o"), (True, "x")):
                sel = (labels == c) & (blind == is_blind)
                ax.scatter(emb[sel, 0], emb[sel, 1], s=12, marker=marker, color=f"C{int(c) % 10}",
                           label=f"{names[int(c)]} {'blind' if is_blind else 'normal'}")
        ax.set_title(title)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=6, fontsize=7)
    fig.tight_layout(rect=(0, 0.12, 1, 1))
    fig.savefig(out / "context_tsne.png", dpi=120)


def validate(cfg: DictConfig, out: Path) -> None:
    from cart.eval.checkpoints import load_checkpoint

    s = cfg.study
    if not cfg.ckpt:
        raise ConfigError("ckpt: required (a CART model.pt, e.g. from python train.py experiment=go2_mixed)")
    load_checkpoint(cfg.ckpt, cfg)
    if s.sequences < 1 or s.normal_decisions < 1 or s.blind_decisions < 1 or s.max_decisions < 2:
        raise ConfigError("study.sequences, normal_decisions, blind_decisions must be >= 1, max_decisions >= 2")


def run(cfg: DictConfig, out: Path, progress: bool = True) -> dict:
    """Per sequence both runs and the contexts at every decision; the embeddings of CART's
    S_hat and of the baseline's features, normal against blind, with their centroid shifts."""
    s = cfg.study
    results = parallel_map(_sequence, [(cfg, i, out) for i in range(int(s.sequences))], int(s.workers),
                           "blind-phase runs", progress)
    names, labels = np.unique(np.concatenate([r["physical"] for r in results]), return_inverse=True)
    views, shifts = {}, {}
    for key, title in (("cart", "CART context S_hat"), ("baseline", "Baseline exteroceptive features")):
        normal = np.concatenate([r[key] for r in results])
        blind = np.concatenate([r[f"{key}_blind"] for r in results])
        both = np.concatenate([normal, blind])
        flags = np.r_[np.zeros(len(normal), bool), np.ones(len(blind), bool)]
        emb = tsne(both, float(s.perplexity), int(cfg.seed))
        views[title] = (emb, np.r_[labels, labels], flags)
        shifts[key] = {"feature_space": centroid_shift(normal, blind, labels),
                       "tsne_space": centroid_shift(emb[~flags], emb[flags], labels)}
    return {"sequences": results, "names": [str(n) for n in names], "views": views, "shifts": shifts}


def report(cfg: DictConfig, measured: dict, out: Path) -> dict:
    s = cfg.study
    results, names, views, shifts = measured["sequences"], measured["names"], measured["views"], measured["shifts"]
    rows = [{"sequence": r["sequence"], "method": m, **{k: v for k, v in run.items() if not isinstance(v, list)}}
            for r in results for m, run in r["runs"].items()]
    write_csv(out / "runs.csv", rows)
    _plots(out, results, float(cfg.tss.decision_dt), views, names)
    better = {k: sum(r["runs"]["baseline+cart"][k] < r["runs"]["baseline"][k] for r in results)
              for k in ("angular_rate_var", "slip_rate")}
    falls = {m: sum(bool(r["runs"][m]["fell"]) for r in results) for m in ("baseline", "baseline+cart")}
    both = [r for r in results if r["runs"]["baseline"]["success"] and r["runs"]["baseline+cart"]["success"]]
    time_ratio = float(np.mean([r["runs"]["baseline+cart"]["completion_time"] / r["runs"]["baseline"]["completion_time"]
                                for r in both])) if both else float("nan")
    table = [[r["sequence"], *(r["runs"][m][k] for k in (*METRICS, "completion_time")
                               for m in ("baseline", "baseline+cart")),
              r["runs"]["baseline"]["fell"], r["runs"]["baseline+cart"]["fell"]] for r in results]
    lines = ["# Blind phase (paper Fig. 4)", "",
             f"{cfg.robot.name} on {cfg.terrain.name} (difficulty {cfg.difficulty}), {len(results)} sequences, "
             f"{s.normal_decisions} normal / {s.blind_decisions} blind decisions alternating.", "",
             f"Baseline+CART lowers body vibration (angular-rate variance) in {better['angular_rate_var']} of "
             f"{len(results)} runs and stance slip (per second) in {better['slip_rate']} of {len(results)} (the "
             f"paper's Fig. 4, over its 5 sequences: 4 and 3); completion-time ratio {time_ratio:.3f} over the "
             f"{len(both)} sequences both finished. Falls: baseline {falls['baseline']} of {len(results)}, "
             f"Baseline+CART {falls['baseline+cart']} of {len(results)}.", "",
             *markdown_table(["seq", *(f"{k} {m}" for k in (*METRICS, "completion_time") for m in ("base", "cart")),
                              "base fell", "cart fell"], table), "",
             "## Context embeddings: normal against blind", "",
             "Centroid shift = mean over terrains of |normal centroid - blind centroid|, divided by the mean "
             "distance between terrains' normal centroids (lower: blind samples stay with their terrain).", "",
             *markdown_table(["features", "shift ratio (feature space)", "shift ratio (t-SNE space)"],
                             [[k, v["feature_space"], v["tsne_space"]] for k, v in shifts.items()]), ""]
    (out / "summary.md").write_text("\n".join(lines))
    return {"dir": str(out), "runs": len(results), "vibration_reduced": better["angular_rate_var"],
            "slip_reduced": better["slip_rate"], "time_ratio": time_ratio, "both_finished": len(both), "falls": falls,
            "shift_ratio": {k: v["feature_space"] for k, v in shifts.items()}}



STUDY = Study("blind_phase", validate, run, report)


def main() -> None:
    run_study(STUDY)


if __name__ == "__main__":
    main()
