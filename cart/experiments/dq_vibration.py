"""Paper Fig. 3: does a lateral stance-foot disturbance dq make the base vibrate more?

``python -m cart.experiments.dq_vibration``: for every commanded speed x offset dq x
seed, a fixed-command walk (alpha 1, dh 0) with ``dq * sin(2 pi s)`` added to each stance
foot's lateral IK target (s: stance progress); base roll/pitch/yaw angle and rate
variance and stance slip are measured. Writes runs.csv, vibration_vs_dq.png, summary.md.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from omegaconf import DictConfig, open_dict

from cart.errors import ConfigError
from cart.eval.csv_rows import write_csv
from cart.experiments import Study, run_study
from cart.experiments.common import markdown_table, parallel_map, pearson, require_list

AXES = ("roll", "pitch", "yaw")


def _walk(args: tuple[DictConfig, float, float, int, Path]) -> dict:
    from cart.sim.fixed_walk import walk

    cfg, speed, dq, seed, out = args
    run_cfg = cfg.copy()
    with open_dict(run_cfg):
        run_cfg.update(duration=float(cfg.study.duration), speed=speed, alpha=1.0, dh=0.0, video=False, seed=seed)
    m = walk(run_cfg, out, foot_offset_y=dq, name=f"v{speed:g}-dq{1000 * dq:g}mm-seed{seed}")
    keep = ["fell", "distance", "slip", "angular_rate_var", *(f"{a}_var" for a in AXES),
            *(f"{a}_rate_var" for a in AXES)]
    return {"speed": speed, "dq": dq, "seed": seed, **{k: m[k] for k in keep}}


def _plot(path: Path, rows: list[dict], speeds: list[float], offsets: list[float]) -> None:
    fig = Figure(figsize=(14, 3.2))
    axes = fig.subplots(1, 4)
    for ax, key, label in zip(axes, ["angular_rate_var", *(f"{a}_rate_var" for a in AXES)],
                              ["mean rpy rate", *(f"{a} rate" for a in AXES)], strict=True):
        for v in speeds:
            ys = [np.mean([r[key] for r in rows if r["speed"] == v and r["dq"] == dq]) for dq in offsets]
            ax.plot([1000 * dq for dq in offsets], ys, marker="o", label=f"{v:g} m/s")
        ax.set_xlabel("dq (mm)")
        ax.set_title(f"{label} variance")
    axes[0].set_ylabel("(rad/s)^2")
    axes[-1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def validate(cfg: DictConfig, out: Path) -> None:
    s = cfg.study
    require_list(s.speeds, "study.speeds", 0.0)
    require_list(s.offsets, "study.offsets", 0.0)
    if s.seeds < 1 or s.duration <= 0:
        raise ConfigError(f"study.seeds={s.seeds}, study.duration={s.duration}: must be >= 1 and > 0")


def run(cfg: DictConfig, out: Path, progress: bool = True) -> list[dict]:
    """One row per (speed, dq, seed) walk."""
    s = cfg.study
    jobs = [(cfg, float(v), float(dq), int(cfg.seed) + k, out) for v in s.speeds for dq in s.offsets
            for k in range(s.seeds)]
    return parallel_map(_walk, jobs, int(s.workers), "dq x speed walks", progress)


def report(cfg: DictConfig, rows: list[dict], out: Path) -> dict:
    s = cfg.study
    speeds, offsets = [float(v) for v in s.speeds], [float(dq) for dq in s.offsets]
    write_csv(out / "runs.csv", rows)
    _plot(out / "vibration_vs_dq.png", rows, speeds, offsets)
    overall = pearson([r["dq"] for r in rows], [r["angular_rate_var"] for r in rows])
    per_speed = {v: pearson([r["dq"] for r in rows if r["speed"] == v],
                            [r["angular_rate_var"] for r in rows if r["speed"] == v]) for v in speeds}
    slip_r = pearson([r["slip"] for r in rows], [r["angular_rate_var"] for r in rows])
    table = [[v, dq, float(np.mean([r["angular_rate_var"] for r in rows if r["speed"] == v and r["dq"] == dq])),
              float(np.mean([r["slip"] for r in rows if r["speed"] == v and r["dq"] == dq])),
              sum(r["fell"] for r in rows if r["speed"] == v and r["dq"] == dq)] for v in speeds for dq in offsets]
    lines = ["# Lateral stance-foot offset dq against base vibration (paper Fig. 3)", "",
             f"{cfg.robot.name} on {cfg.terrain.name} (difficulty {cfg.difficulty}), {s.seeds} seeds x "
             f"{s.duration} s per cell.", "",
             f"Pearson r(dq, angular-rate variance) = {overall:.3f} over all runs; per speed: "
             + ", ".join(f"{v:g} m/s {r:.3f}" for v, r in per_speed.items())
             + f". r(stance slip, angular-rate variance) = {slip_r:.3f}.", "",
             *markdown_table(["speed (m/s)", "dq (m)", "angular-rate var", "slip (m)", "falls"], table), ""]
    (out / "summary.md").write_text("\n".join(lines))
    return {"dir": str(out), "runs": len(rows), "r_dq_vibration": overall,
            "r_dq_vibration_per_speed": {str(k): v for k, v in per_speed.items()}, "r_slip_vibration": slip_r}


STUDY = Study("dq_vibration", validate, run, report)


def main() -> None:
    run_study(STUDY)


if __name__ == "__main__":
    main()
