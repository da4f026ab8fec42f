"""``python -m cart.replay log=PATH.mcap ckpt=PATH [topics=MAP.yaml] [scan_from_depth=true]``:
CART's runtime over a recorded log, no simulator involved (``cart.eval.replay``).

Writes decisions.csv (time, choice, command, the live run's choice where the log holds
it, surface classes and nearest context centroid), contexts.npy and scores.npy, and
result.json; prints one JSON line with ``decisions`` and, for a log of a live CART run,
``matches_live`` (share of its decisions replay chose the same candidate for) and
``max_score_difference``. Where the log names the surface under the robot, the
snow-grass analysis runs on it: each physical class's context centroid, the share of
decisions nearest their own class's centroid (full context and vision only), and the
switch latency on snow-looking grass.
"""

from __future__ import annotations

import json
from pathlib import Path

import hydra
import numpy as np
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

import cart.config.store  # noqa: F401  (registers the config schemas)
from cart.cli import run_cli
from cart.config.paths import CONF_DIR
from cart.config.run_record import record_run
from cart.config.validate import validate_labelling
from cart.errors import ConfigError, report_errors
from cart.eval.checkpoints import load_checkpoint
from cart.eval.csv_rows import write_csv
from cart.eval.jsonsafe import json_safe
from cart.eval.replay import ReplayDecision, ScanGeometry, matches_live, replay
from cart.experiments.snow_grass import nearest, switch_latencies, tile_type
from cart.logs.mcap_log import log_topics
from cart.logs.topic_map import TopicMap


def centroid_analysis(decisions: list[ReplayDecision], vision_dim: int | None, dt: float) -> dict | None:
    """Nearest-centroid assignment of every decision's context, centroids per physical class
    from the log itself (None: the log names fewer than two physical classes)."""
    labelled = [d for d in decisions if d.physical]
    classes = sorted({d.physical for d in labelled})
    if len(classes) < 2:
        return None
    parts = {"full": slice(None)} | ({"vision": slice(0, vision_dim)} if vision_dim else {})
    rows = [{"tile": tile_type(d.visual, d.physical), "physical": d.physical} for d in labelled]
    out: dict = {"classes": classes, "agreement": {}, "switch_latency_s": {}}
    for part, sl in parts.items():
        x = np.array([d.context[sl] for d in labelled])
        centroids = {c: x[[d.physical == c for d in labelled]].mean(axis=0) for c in classes}
        for r, a in zip(rows, nearest(x, centroids), strict=True):
            r[f"assign_{part}"] = a
        out["agreement"][part] = float(np.mean([r[f"assign_{part}"] == r["physical"] for r in rows]))
        lat = [v * dt for v in switch_latencies(rows, f"assign_{part}", dt)]
        out["switch_latency_s"][part] = lat
    out["rows"] = rows
    return out


@hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="replay")
@report_errors
def main(cfg: DictConfig) -> None:
    out = Path(HydraConfig.get().runtime.output_dir)
    validate_labelling(cfg)
    if not cfg.log:
        raise ConfigError("log: required (an MCAP file, e.g. <run dir>/recordings/*.mcap from record=mcap)")
    if not cfg.ckpt:
        raise ConfigError("ckpt: required (a CART model.pt from train.py)")
    if cfg.margin is not None and float(cfg.margin) < 0:
        raise ConfigError(f"margin={cfg.margin}: must be >= 0 (J units) or null (the checkpoint's)")
    topics = TopicMap.from_file(cfg.topics)
    log_topics(Path(cfg.log))  # a missing or corrupt file is refused before the run directory gets a file
    model = load_checkpoint(str(cfg.ckpt), cfg)
    t = cfg.task
    geometry = ScanGeometry.from_config(t, cfg.robot)
    dt = float(cfg.tss.decision_dt)
    decisions = replay(Path(cfg.log), model, topics, geometry, dt, (int(t.image_height), int(t.image_width)),
                       int(t.proprio_window), bool(cfg.scan_from_depth),
                       None if cfg.margin is None else float(cfg.margin))
    record_run(cfg, out)
    same, diff = matches_live(decisions)
    vision_dim = model.fusion.out_dim if model.fusion is not None else None
    analysis = centroid_analysis(decisions, vision_dim, dt)
    assigned = iter(analysis["rows"]) if analysis else None
    rows = []
    for d in decisions:
        row = {"t": d.t_ns * 1e-9, "chosen": d.chosen, "alpha": d.alpha, "dh": d.dh, "blind": d.blind,
               "live_chosen": "" if d.live_chosen is None else d.live_chosen, "visual": d.visual,
               "physical": d.physical}
        if assigned is not None and d.physical:
            a = next(assigned)
            row.update({k: v for k, v in a.items() if k.startswith("assign_")})
        rows.append(row)
    write_csv(out / "decisions.csv", rows)
    if decisions:
        np.save(out / "contexts.npy", np.stack([d.context for d in decisions]))
        np.save(out / "scores.npy", np.stack([d.scores for d in decisions]))
    result = {"dir": str(out), "log": str(cfg.log), "decisions": len(decisions), "matches_live": same,
              "max_score_difference": diff, "scan_from_depth": bool(cfg.scan_from_depth),
              "centroids": None if analysis is None else {k: v for k, v in analysis.items() if k != "rows"}}
    result = json_safe(result)
    (out / "result.json").write_text(json.dumps(result, indent=2) + "\n")
    print(json.dumps(result))


if __name__ == "__main__":
    run_cli(main)
