"""Branch rollouts: from one state, try every candidate sequence and measure its cost.

The labeller copies the live physics into K branch ``MjData``s and the controller state
into a batch of K, then steps all candidates together for their whole horizon (seq_len
decisions of 20 control ticks): one batched controller call per tick, K ``mj_step``
calls. It records J, its terms and whether each candidate fell. The episode's own
``MjData`` and controller state are never touched, so the main trajectory is unchanged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from cart.config.schema import CostConfig, TaskConfig
from cart.data.cost import CostAccumulator
from cart.sim.observations import reference_velocity_batch
from cart.sim import measurements as meas
from cart.sim.control.base import LowLevelController
from cart.sim.robot import RobotLayout
from cart.sim.state_noise import StateNoise, perturb
from cart.sim.terrain.course import TerrainCourse
from cart.tss import SequenceLibrary, applied_commands


@dataclass(frozen=True)
class Labels:
    costs: np.ndarray  # [K] float32
    terms: np.ndarray  # [K, 3] float32 (dq, track, effort), unweighted, normalised
    fell: np.ndarray  # [K] bool


class Brancher:
    """Rolls candidate sequences out from the current state of an episode."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, layout: RobotLayout,
                 controller: LowLevelController, course: TerrainCourse, task: TaskConfig, h0: float,
                 cost: CostConfig, substeps: int, ticks_per_decision: int) -> None:
        self.model, self.data, self.layout = model, data, layout
        self.controller, self.course, self.task, self.h0 = controller, course, task, h0
        self.cost_cfg = cost
        self.substeps, self.ticks_per_decision = substeps, ticks_per_decision
        self._min_height = task.fall_height_fraction * h0
        self._tilt_cos = math.cos(math.radians(task.fall_tilt_deg))
        self._pool: list[mujoco.MjData] = []
        self.physics_steps = 0  # counted for throughput benchmarks

    def _branches(self, k: int) -> list[mujoco.MjData]:
        while len(self._pool) < k:
            self._pool.append(mujoco.MjData(self.model))
        for d in self._pool[:k]:
            mujoco.mj_copyData(d, self.model, self.data)
        return self._pool[:k]

    def rollout(self, sequences: np.ndarray, noise: StateNoise | None = None, copies: int = 1,
                rng: np.random.Generator | None = None) -> Labels:
        """Run every sequence of ``sequences`` [K, seq_len, 2] from the current state.

        With ``noise``, from ``copies`` perturbed copies of it instead (all K candidates of one
        copy share its draw, so they are compared under the same state), and the labels are
        each candidate's mean cost and terms over the copies; ``fell`` where most copies fell.
        """
        if noise is not None and copies >= 1 and not noise.is_zero:
            if rng is None:
                raise ValueError("rollout: noisy copies need an explicit random generator")
            n = sequences.shape[0]
            seeds = rng.integers(0, 2**63 - 1, size=copies)
            labels = self._rollout(np.tile(sequences, (copies, 1, 1)),
                                   [(slice(c * n, (c + 1) * n), int(seeds[c])) for c in range(copies)], noise)
            return Labels(labels.costs.reshape(copies, n).mean(0), labels.terms.reshape(copies, n, -1).mean(0),
                          labels.fell.reshape(copies, n).mean(0) > 0.5)
        return self._rollout(sequences)

    def _rollout(self, sequences: np.ndarray, blocks: list[tuple[slice, int]] | None = None,
                 noise: StateNoise | None = None) -> Labels:
        m, lay, t, q = self.model, self.layout, self.task, self.layout.free_qpos
        k, seq_len = sequences.shape[:2]
        datas = self._branches(k)
        for block, seed in blocks or []:
            draw = np.random.default_rng(seed)
            state = draw.bit_generator.state
            for d in datas[block]:
                draw.bit_generator.state = state  # the same perturbation for every candidate of the copy
                perturb(d, lay, noise, draw)
        state = self.controller.get_state().repeat(k)
        acc = CostAccumulator(self.cost_cfg, lay, k)
        alive = np.ones(k, dtype=bool)
        rot, vel = meas.trunk_motion_batch(datas, lay)
        for j in range(seq_len):
            alpha, dh = applied_commands(sequences[:, j, 0]), applied_commands(sequences[:, j, 1])
            for _ in range(self.ticks_per_decision):
                y = np.array([d.qpos[q + 1] for d in datas])
                v_ref = reference_velocity_batch(y, rot, t.speed, t.heading_gain, t.lateral_gain)
                commands = np.stack([alpha * v_ref[:, 0], alpha * v_ref[:, 1], v_ref[:, 2], self.h0 + dh], axis=1)
                self.controller.compute_batch(state, datas, commands)
                for i in np.flatnonzero(alive):
                    mujoco.mj_step(m, datas[i], self.substeps)
                self.physics_steps += self.substeps * int(alive.sum())
                rot, vel = meas.trunk_motion_batch(datas, lay)
                acc.add_tick(datas, rot, vel, v_ref, alpha, alive)
                xy = np.array([d.qpos[q:q + 3] for d in datas])
                height = xy[:, 2] - self.course.ground_at(xy[:, 0], xy[:, 1])
                alive &= ~meas.fell_batch(datas, lay, rot, height, self._min_height, self._tilt_cos)
                if not alive.any():
                    break
        fell = ~alive
        costs, terms = acc.result(seq_len * self.ticks_per_decision, fell)
        return Labels(costs.astype(np.float32), terms.astype(np.float32), fell)

    def label(self, library: SequenceLibrary, noise: StateNoise | None = None, copies: int = 1,
              rng: np.random.Generator | None = None) -> Labels:
        return self.rollout(library.sequences, noise, copies, rng)
