"""One closed-loop trial: a policy drives a traversal episode; the paper's per-run metrics.

Besides the motion metrics it records the realised rollout cost of every executed
decision (the same J as the labels, measured along the executed trajectory), so methods
compare on the objective they were trained for.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from omegaconf import DictConfig, OmegaConf

from cart.config.schema import CostConfig
from cart.data.collect import Episode, EpisodeSeeds
from cart.data.cost import CostAccumulator
from cart.eval.policies import Policy
from cart.sim import measurements as meas
from cart.sim.metrics import episode_metrics
from cart.sim.trial_recording import recorder_from_config
from cart.sim.video import FollowVideo
from cart.tss import SequenceLibrary, applied_command


def run_trial(cfg: DictConfig, library: SequenceLibrary, policy: Policy, seeds: EpisodeSeeds,
              max_decisions: int, blind_schedule: list[bool] | None = None, warmup: int = 1,
              distance_horizon: float = 10.0, record_to: Path | None = None,
              video_to: Path | None = None) -> dict:
    """Metrics of one trial; ``blind_schedule[i]`` masks exteroception at decision i.

    ``warmup`` nominal decisions come first for every method (as in data collection: they
    fill the proprioceptive window); decision 0 of the schedule and profiles follows them.
    ``record_to`` (``.mcap`` or ``.rrd``): the trial is also recorded there
    (``cart.sim.trial_recording``); the row then names the file under ``recording``.
    ``video_to`` (``.mp4``): filmed from a chase camera, captioned with each decision
    (``cart.sim.video``); the row names it under ``video``.
    """
    ep = Episode(cfg, library, seeds)
    recorder = None if record_to is None else recorder_from_config(cfg, record_to, ep.task, ep.physics,
                                                                   library.sequences[:, 0])
    video = None if video_to is None else FollowVideo(ep.model, ep.task.layout, course=ep.world.course,
                                                      distance=float(cfg.video_distance))
    caption = f"{policy.name}: warm-up, nominal command"
    if recorder is not None or video is not None:
        def on_tick() -> None:
            if recorder is not None:
                recorder.tick()
            if video is not None:
                video.maybe_capture(ep.data, caption)

        ep.on_tick = on_tick
    for _ in range(warmup):
        ep.act(1.0, 0.0)
    cost_cfg: CostConfig = OmegaConf.to_object(cfg.cost)
    lay = ep.task.layout
    costs, alphas, dhs, blinds, surfaces, spans = [], [], [], [], [], []
    for i in range(max_decisions):
        if ep.done:
            break
        surfaces.append("/".join(ep.surface()))  # the ground under the base as the decision is made: "look/feel"
        blind = bool(blind_schedule[i]) if blind_schedule and i < len(blind_schedule) else False
        *command, k = policy.choose(ep, seeds.behaviour, blind)
        alpha, dh = applied_command(*command)
        caption = f"{policy.name}: candidate {k}  alpha {alpha:.2f}  dh {dh:+.3f} m{'  blind' if blind else ''}"
        if recorder is not None:
            recorder.decision(ep.observe(), policy.name, k, alpha, dh, blind,
                              getattr(policy, "last_scores", None), getattr(policy, "last_context", None))
        acc = CostAccumulator(cost_cfg, lay, 1)
        first_tick = len(ep.task.log.rows["t"])  # the task logs every tick of the main trajectory
        for _ in range(ep.ticks):
            ep.act_tick(alpha, dh)
            rot, vel = meas.trunk_motion_batch([ep.data], lay)
            acc.add_tick([ep.data], rot, vel, ep.task.v_ref[None], np.array([alpha]), np.ones(1, dtype=bool))
            if ep.done:
                break
        j, terms = acc.result(ep.ticks, np.array([ep.task.fell]))
        costs.append(float(j[0]))
        if recorder is not None:
            recorder.cost(float(j[0]), terms[0], bool(ep.task.fell))
        blinds.append(blind)
        spans.append((first_tick, len(ep.task.log.rows["t"])))
        alphas.append(alpha)
        dhs.append(dh)
    ep.task.close()
    recording = None if recorder is None else str(recorder.close())
    if video is not None:
        video_path = str(video.save(Path(video_to)))
        video.close()
    log = ep.task.log.as_arrays()
    metrics = episode_metrics(log, ep.task.control_timestep, ep.task.success, ep.task.fell, distance_horizon)
    # the base's mean forward speed while each decision applied: what it carries onto the next tile
    speeds = [float(log["v_base"][a:b, 0].mean()) for a, b in spans]
    metrics.update(method=policy.name, cost=float(np.mean(costs)) if costs else float("nan"),
                   decisions=len(costs), alpha_profile=alphas, dh_profile=dhs, blind_profile=blinds,
                   surface_profile=surfaces, speed_profile=speeds,
                   difficulty=seeds.difficulty, terrain_seed=seeds.terrain)
    if recording is not None:
        metrics["recording"] = recording
    if video is not None:
        metrics["video"] = video_path
    return metrics
