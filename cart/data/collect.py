"""Data-collection episodes: at every decision, observe, label every candidate, act.

One episode is a fresh course (its own terrain seed and difficulty) traversed by the
composer :class:`~cart.sim.task.TraversalTask`, stepped here with raw ``mj_step`` so
the main trajectory and the branch rollouts step physics the same way.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import mujoco
import numpy as np
from omegaconf import DictConfig, OmegaConf

from cart.config.schema import CostConfig, DataConfig
from cart.data.rollout import Brancher, Labels
from cart.sim.task import TraversalTask
from cart.sim.setup import controller_factory, task_config, world_from_config
from cart.sim.state_noise import StateNoise
from cart.tss import SequenceLibrary, applied_command

# (labels, behaviour random stream, K, the decision's observation) -> executed library index
Chooser = Callable[[Labels | None, np.random.Generator, int, dict], int]


@dataclass(frozen=True)
class EpisodeSeeds:
    terrain: int
    difficulty: float
    behaviour: np.random.Generator


def episode_seeds(data: DataConfig, shard: int, episode: int, stream: int = 0) -> EpisodeSeeds:
    """Everything random about an episode, from (seed, shard, episode) alone; ``stream`` > 0
    gives another set of courses for the same indices (each aggregation round has its own)."""
    seq = np.random.SeedSequence([data.seed, shard, episode, stream] if stream else [data.seed, shard, episode])
    terrain_seq, difficulty_seq, behaviour_seq = seq.spawn(3)
    lo, hi = data.difficulty_range
    difficulty = float(np.random.default_rng(difficulty_seq).uniform(lo, hi))
    return EpisodeSeeds(int(terrain_seq.generate_state(1)[0]), difficulty, np.random.default_rng(behaviour_seq))


def behaviour_chooser(p_best: float) -> Chooser:
    """Execute the best-labelled candidate with probability ``p_best``, else a random one."""

    def choose(labels: Labels | None, rng: np.random.Generator, k: int, observation: dict | None = None) -> int:
        explore = rng.random() >= p_best  # drawn every decision, so the stream never depends on labels
        pick = int(rng.integers(k))
        if labels is None or explore:
            return pick
        return int(np.argmin(labels.costs))

    return choose


def nominal_chooser(nominal: int) -> Chooser:
    """Always the nominal candidate: the low-level controller alone (the behaviour whose falls
    fall-window data is mined from). It needs no observation, so none is rendered for it."""

    def choose(labels: Labels | None, rng: np.random.Generator, k: int, observation: dict | None = None) -> int:
        return nominal

    choose.observes = False  # type: ignore[attr-defined]
    return choose


class Episode:
    """A traversal task on a compiled world, stepped one 0.4 s decision at a time."""

    def __init__(self, cfg: DictConfig, library: SequenceLibrary, seeds: EpisodeSeeds) -> None:
        world = world_from_config(cfg, seed=seeds.terrain, difficulty=seeds.difficulty)
        self.world, self.library, self.seeds = world, library, seeds
        self.task = TraversalTask(world, controller_factory(cfg, world.robot), task_config(cfg),
                                  control_substeps=cfg.physics.control_substeps)
        self.physics, _ = world.compile()
        self.task.after_compile(self.physics, None)
        self.task.initialize_episode(self.physics, None)
        m, d = self.physics.model.ptr, self.physics.data.ptr
        self.model, self.data = m, d
        self.substeps = int(cfg.physics.control_substeps)
        self.ticks = int(round(library.decision_dt / (m.opt.timestep * self.substeps)))
        cost: CostConfig = OmegaConf.to_object(cfg.cost)
        self.brancher = Brancher(m, d, self.task.layout, self.task.controller, world.course, self.task.cfg,
                                 world.robot.h0, cost, self.substeps, self.ticks)
        self.on_tick: Callable[[], None] | None = None  # e.g. a trial recorder, after every tick
        self._observed: tuple[float, dict] | None = None

    @property
    def done(self) -> bool:
        return self.task.fell or self.task.success

    def act(self, alpha: float, dh: float) -> None:
        """Execute one decision's command on the main trajectory."""
        for _ in range(self.ticks):
            self.act_tick(alpha, dh)
            if self.done:
                return

    def act_tick(self, alpha: float, dh: float) -> None:
        """One control tick (20 ms) of the main trajectory under (alpha, dh)."""
        self.task.before_step(self.physics, (alpha, dh), None)
        mujoco.mj_step(self.model, self.data, self.substeps)
        self.task.after_step(self.physics, None)
        if self.on_tick is not None:
            self.on_tick()

    def surface(self) -> tuple[str, str]:
        """(visual, physical) class of the ground under the base now (no render)."""
        return self.task.surfaces(self.physics)

    def observe(self) -> dict:
        """The decision's observation, rendered once per state (a policy and a recorder share it)."""
        if self._observed is None or self._observed[0] != self.data.time:
            self._observed = (self.data.time, self.task.observation(self.physics))
        return dict(self._observed[1])  # a copy: data collection adds its labels to it


# The robust labels' noise levels (the robust oracle's defaults: cart.sim.state_noise).
LABEL_NOISE = StateNoise()


def _label(ep: Episode, library: SequenceLibrary, data: DataConfig, seeds: EpisodeSeeds, step: int) -> Labels:
    """Exact-state labels, or with ``data.label_copies`` > 1 the mean over noisy copies (expected
    cost under sensor noise), drawn from a stream of (terrain seed, step) alone."""
    if data.label_copies <= 1:
        return ep.brancher.label(library)
    rng = np.random.default_rng([seeds.terrain, step, 7])
    return ep.brancher.label(library, LABEL_NOISE.scaled(data.label_noise_scale), data.label_copies, rng)


class EpisodeRun(NamedTuple):
    samples: list[dict]
    qpos: np.ndarray  # the final state's
    fell: bool  # the executed trajectory fell (during the last decision it executed)
    decisions: int  # decisions executed after the warm-up


def run_episode(cfg: DictConfig, library: SequenceLibrary, seeds: EpisodeSeeds, max_samples: int,
                choose: Chooser, label: bool = True, observe: bool = True,
                keep: Callable[[int], bool] | None = None) -> EpisodeRun:
    """Samples of one episode (at most ``max_samples``). With ``keep``, only the decisions it
    accepts (by index) are observed, labelled and kept; every decision is still executed."""
    data: DataConfig = OmegaConf.to_object(cfg.data)
    ep = Episode(cfg, library, seeds)
    for _ in range(data.warmup_decisions):
        ep.act(1.0, 0.0)
    samples: list[dict] = []
    decisions = 0
    for step in range(data.max_decisions):
        if ep.done or len(samples) >= max_samples:
            break
        kept = keep is None or keep(step)
        sample = ep.observe() if observe and kept else {}
        labels = _label(ep, library, data, seeds, step) if label and kept else None
        k = choose(labels, seeds.behaviour, library.size, sample)
        if labels is not None:
            sample.update(costs=labels.costs, cost_terms=labels.terms, fell=labels.fell)
        if kept:
            sample.update(executed=k, step=step, difficulty=seeds.difficulty, terrain_seed=seeds.terrain)
            samples.append(sample)
        ep.act(*applied_command(*library.sequences[k, 0]))
        decisions += 1
    ep.task.close()
    return EpisodeRun(samples, ep.data.qpos.copy(), bool(ep.task.fell), decisions)


def run_fall_window(cfg: DictConfig, library: SequenceLibrary, seeds_of: Callable[[], EpisodeSeeds], window: int,
                    max_samples: int, choose: Chooser) -> list[dict]:
    """The labelled samples of the last ``window`` decisions before the behaviour falls, ending
    with the decision during which it falls; none if it does not fall within ``data.max_decisions``.

    Falls are rare in data labelled along whole episodes, yet they are what a closed-loop
    selector must prevent: here the episode is driven once unlabelled to find the fall, then
    again with the same executed candidates, labelling only the states just before it (where
    the choice decides whether the robot stays up). ``seeds_of`` makes the same seeds twice.
    """
    data: DataConfig = OmegaConf.to_object(cfg.data)
    first = run_episode(cfg, library, seeds_of(), data.max_decisions, choose, label=False,
                        observe=getattr(choose, "observes", True))
    if not first.fell or not first.samples:
        return []
    executed = [s["executed"] for s in first.samples]
    start = max(0, len(executed) - min(window, max_samples))
    replay = iter(executed)
    again = run_episode(cfg, library, seeds_of(), max_samples, lambda labels, rng, k, obs: next(replay),
                        keep=lambda step: step >= start)
    if not again.fell or again.decisions != first.decisions:  # labelling must leave the trajectory alone
        raise RuntimeError(f"fall window: the replayed episode (terrain seed {first.samples[0]['terrain_seed']}) "
                           "did not fall where the first drive did")
    return again.samples
