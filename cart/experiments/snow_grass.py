"""Paper Fig. 1, the visual-texture paradox: does CART notice that "snow" is grass?

``python -m cart.experiments.snow_grass ckpt=PATH``: CART drives calibration runs on
true snow and on true grass; the mean context of each physical surface is its centroid.
Then it traverses the snow / grass / snow-looking-grass course; at each 0.4 s decision
the context is assigned to the nearest centroid, for the full context S_hat = [c_t; z_p]
and for a vision-only context (c_t, the exteroceptive part). Reported: when, after the
first decision on a paradox tile, the assignment switches to grass (seconds, decisions)
and CART's commands per tile type. Writes decisions.csv, assignment.png, summary.md.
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

CLASSES = ("snow", "grass")


def tile_type(visual: str, physical: str) -> str:
    if visual == "snow" and physical == "grass":
        return "paradox"
    return physical if visual == physical and physical in CLASSES else "other"


def _drive(args: tuple[DictConfig, str, int, int, Path]) -> list[dict]:
    """Decisions of one CART run on ``course`` ('snow', 'grass' or the full 'paradox' course)."""
    from cart.config.schema import SurfacePair
    from cart.eval.checkpoints import load_checkpoint
    from cart.eval.closed_loop import run_trial
    from cart.eval.eval_config import course_seeds
    from cart.eval.policies import CartPolicy
    from cart.sim.trial_recording import recording_path
    from cart.tss import build_library

    cfg, course, seed, decisions, out = args
    run_cfg = cfg.copy()
    if course in CLASSES:
        run_cfg.terrain.surfaces = [SurfacePair(course, course)]
    library = build_library(OmegaConf.to_object(run_cfg.tss))
    seen: list = []
    policy = CartPolicy(load_checkpoint(cfg.ckpt), "cart", on_decision=seen.append)
    row = run_trial(run_cfg, library, policy, course_seeds(seed, cfg.difficulty),
                    decisions, warmup=int(cfg.data.warmup_decisions),
                    record_to=recording_path(str(cfg.record), out, f"{course}-seed{seed}"))
    dt = float(cfg.tss.decision_dt)
    return [{"course": course, "seed": seed, "decision": i, "t": i * dt, "visual": str(d.observation["visual"]),
             "physical": str(d.observation["physical"]), "alpha": row["alpha_profile"][i],
             "dh": row["dh_profile"][i], "context": d.context} for i, d in enumerate(seen)]


def nearest(x: np.ndarray, centroids: dict[str, np.ndarray]) -> list[str]:
    names = list(centroids)
    dist = np.stack([np.linalg.norm(x - centroids[n], axis=1) for n in names], axis=1)
    return [names[i] for i in dist.argmin(axis=1)]


def switch_latencies(rows: list[dict], key: str, dt: float) -> list[float]:
    """Per paradox-tile visit: decisions from first contact until ``key`` says grass (NaN: never)."""
    out, i = [], 0
    while i < len(rows):
        if rows[i]["tile"] == "paradox" and (i == 0 or rows[i - 1]["tile"] != "paradox"):
            j = i
            while j < len(rows) and rows[j]["tile"] == "paradox" and rows[j][key] != "grass":
                j += 1
            out.append(float(j - i) if j < len(rows) and rows[j]["tile"] == "paradox" else float("nan"))
        i += 1
    return out


def _plot(path: Path, rows: list[dict]) -> None:
    fig = Figure(figsize=(8, 4))
    a, b = fig.subplots(2, 1, sharex=True)
    t = np.array([r["t"] for r in rows])
    colours = {"snow": "lightsteelblue", "grass": "palegreen", "paradox": "khaki", "other": "white"}
    dt = t[1] - t[0] if len(t) > 1 else 0.4
    for ax in (a, b):
        for r in rows:
            ax.axvspan(r["t"], r["t"] + dt, color=colours[r["tile"]], lw=0)
    a.step(t, [r["assign_full"] == "snow" for r in rows], where="post", label="S_hat (vision + proprio)")
    a.step(t, [0.03 + (r["assign_vision"] == "snow") for r in rows], where="post", ls="--",
           label="vision-only c_t")
    a.set_yticks([0, 1], ["grass", "snow"])
    a.set_title("nearest context centroid (background: snow, grass, khaki = snow-looking grass)")
    a.legend(fontsize=7)
    b.step(t, [r["alpha"] for r in rows], where="post", label="alpha")
    b.step(t, [1 + 10 * r["dh"] for r in rows], where="post", label="1 + 10 dh (m)")
    b.set_xlabel("time (s)")
    b.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def validate(cfg: DictConfig, out: Path) -> None:
    from cart.eval.checkpoints import load_checkpoint

    s = cfg.study
    if not cfg.ckpt:
        raise ConfigError("ckpt: required (a CART model.pt, e.g. from python train.py experiment=anymal_snow_grass)")
    if load_checkpoint(cfg.ckpt, cfg).fusion is None:
        raise ConfigError(f"ckpt: {cfg.ckpt} has no exteroceptive encoders; the study compares vision and proprio")
    if s.calibration_runs < 1 or s.traversals < 1:
        raise ConfigError("study.calibration_runs and study.traversals must be >= 1")


def run(cfg: DictConfig, out: Path, progress: bool = True) -> dict:
    """Calibration centroids per surface, then the traversals' decisions, each assigned to the
    nearest centroid (full context and vision-only), with the switch latencies per visit."""
    from cart.eval.checkpoints import load_checkpoint

    s = cfg.study
    vis_dim = load_checkpoint(cfg.ckpt, cfg).fusion.out_dim
    base = int(s.seed_offset)
    jobs = [(cfg, c, base + k, int(s.calibration_decisions), out) for c in CLASSES for k in range(s.calibration_runs)]
    jobs += [(cfg, "paradox", base + 1000 + k, int(s.traversal_decisions), out) for k in range(s.traversals)]
    runs = parallel_map(_drive, jobs, int(s.workers), "snow/grass runs", progress)
    calib = [r for run in runs[:-int(s.traversals)] for r in run if r["physical"] == r["course"]]
    centroids = {}
    for part, sl in (("full", slice(None)), ("vision", slice(0, vis_dim))):
        centroids[part] = {c: np.mean([r["context"][sl] for r in calib if r["physical"] == c], axis=0)
                           for c in CLASSES if any(r["physical"] == c for r in calib)}
    if len(centroids["full"]) < 2:
        raise ConfigError("study.calibration_decisions: too short to reach both surfaces; raise it")
    dt = float(cfg.tss.decision_dt)
    traversals = runs[-int(s.traversals):]
    latencies: dict[str, list[float]] = {"full": [], "vision": []}
    for rows in traversals:
        x = np.array([r["context"] for r in rows])
        for part, sl in (("full", slice(None)), ("vision", slice(0, vis_dim))):
            for r, a in zip(rows, nearest(x[:, sl], centroids[part]), strict=True):
                r[f"assign_{part}"] = a
        for r in rows:
            r["tile"] = tile_type(r["visual"], r["physical"])
        for part in latencies:
            latencies[part] += switch_latencies(rows, f"assign_{part}", dt)
    return {"traversals": traversals, "latencies": latencies}


def report(cfg: DictConfig, measured: dict, out: Path) -> dict:
    s, dt = cfg.study, float(cfg.tss.decision_dt)
    traversals, latencies = measured["traversals"], measured["latencies"]
    flat = [{k: v for k, v in r.items() if k != "context"} for rows in traversals for r in rows]
    write_csv(out / "decisions.csv", flat)
    _plot(out / "assignment.png", traversals[0])
    commands = [[tile, float(np.mean([r["alpha"] for r in flat if r["tile"] == tile])),
                 float(np.mean([r["dh"] for r in flat if r["tile"] == tile])),
                 sum(r["tile"] == tile for r in flat)]
                for tile in ("snow", "grass", "paradox") if any(r["tile"] == tile for r in flat)]
    agree = {part: float(np.mean([r[f"assign_{part}"] == r["physical"] for r in flat if r["tile"] != "other"]))
             for part in latencies}

    def describe(v: list[float]) -> str:
        got = [x for x in v if np.isfinite(x)]
        return (f"switched in {len(got)} of {len(v)} paradox visits, after {np.mean(got):.1f} decisions "
                f"({np.mean(got) * dt:.1f} s) on average" if got else f"never switched in {len(v)} paradox visits")

    lines = ["# Snow over grass: the visual-texture paradox (paper Fig. 1)", "",
             f"{cfg.robot.name}; centroids from {s.calibration_runs} runs per pure surface; {len(traversals)} "
             f"traversals of the snow / grass / snow-looking-grass course; decisions every {dt} s.", "",
             f"- Full context S_hat: {describe(latencies['full'])}; nearest centroid = true physical class on "
             f"{100 * agree['full']:.0f} % of snow/grass/paradox decisions.",
             f"- Vision-only c_t: {describe(latencies['vision'])}; agreement {100 * agree['vision']:.0f} %.", "",
             "CART's commands per tile type:", "",
             *markdown_table(["tile", "mean alpha", "mean dh (m)", "decisions"], commands), ""]
    (out / "summary.md").write_text("\n".join(lines))

    def mean_finite(v: list[float]) -> float:
        got = [x for x in v if np.isfinite(x)]
        return float(np.mean(got)) * dt if got else float("nan")

    return {"dir": str(out), "switch_s": {k: mean_finite(v) for k, v in latencies.items()},
            "switched_visits": {k: int(np.isfinite(v).sum()) for k, v in latencies.items()},
            "paradox_visits": len(latencies["full"]), "agreement": agree}



STUDY = Study("snow_grass", validate, run, report)


def main() -> None:
    run_study(STUDY)


if __name__ == "__main__":
    main()
