"""Branch rollouts: from one state, try every candidate sequence and measure its cost.

The labeller snapshots physics and controller, rolls each candidate out for its whole
horizon (seq_len decisions of 20 control ticks), records J, its terms and whether it
fell, and restores; the main trajectory is left bit-identical.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from cart.config.schema import CostConfig, TaskConfig
from cart.data.cost import CostAccumulator
from cart.data.observations import high_level_command
from cart.sim import measurements as meas
from cart.sim.control.base import LowLevelController
from cart.sim.robot import RobotLayout
from cart.sim.snapshot import restore_snapshot, take_snapshot
from cart.sim.terrain.course import TerrainCourse
from cart.tss import SequenceLibrary


@dataclass(frozen=True)
class Labels:
    costs: np.ndarray  # [K] float32
    terms: np.ndarray  # [K, 3] float32 (dq, track, effort), unweighted, normalised
    fell: np.ndarray  # [K] bool


class Brancher:
    """Rolls candidates out on the live ``MjData`` of an episode and puts it back."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, layout: RobotLayout,
                 controller: LowLevelController, course: TerrainCourse, task: TaskConfig, h0: float,
                 cost: CostConfig, substeps: int, ticks_per_decision: int) -> None:
        self.model, self.data, self.layout = model, data, layout
        self.controller, self.course, self.task, self.h0 = controller, course, task, h0
        self.cost = CostAccumulator(cost, layout)
        self.commanded = cost.tracking == "commanded"
        self.substeps, self.ticks_per_decision = substeps, ticks_per_decision
        self._min_height = task.fall_height_fraction * h0
        self._tilt_cos = math.cos(math.radians(task.fall_tilt_deg))
        self.physics_steps = 0  # counted for throughput benchmarks

    def rollout(self, sequence: np.ndarray) -> tuple[float, np.ndarray, bool]:
        """Run ``sequence`` [seq_len, 2] from the current state: (J, terms, fell)."""
        m, d, lay, q = self.model, self.data, self.layout, self.layout.free_qpos
        acc, t = self.cost, self.task
        acc.reset()
        horizon = len(sequence) * self.ticks_per_decision
        fell = False
        for alpha, dh in sequence:
            alpha, dh = float(alpha), float(dh)
            for _ in range(self.ticks_per_decision):
                command, v_ref = high_level_command(d, lay, t.speed, t.heading_gain, t.lateral_gain, self.h0,
                                                    alpha, dh)
                self.controller.compute(d, command)
                mujoco.mj_step(m, d, self.substeps)
                self.physics_steps += self.substeps
                target = (command.vx, command.vy) if self.commanded else v_ref
                acc.add_tick(d, target)
                ground = self.course.height_at_point(d.qpos[q], d.qpos[q + 1])
                if meas.fell(d, lay, ground, self._min_height, self._tilt_cos):
                    fell = True
                    break
            if fell:
                break
        cost, terms = acc.result(horizon, fell)
        return cost, terms, fell

    def label(self, library: SequenceLibrary) -> Labels:
        snap = take_snapshot(self.model, self.data, self.controller)
        k = library.size
        costs, terms, fell = np.zeros(k, np.float32), np.zeros((k, 3), np.float32), np.zeros(k, bool)
        for i, seq in enumerate(library.sequences):
            restore_snapshot(self.model, self.data, self.controller, snap)
            costs[i], terms[i], fell[i] = self.rollout(seq)
        restore_snapshot(self.model, self.data, self.controller, snap)
        return Labels(costs, terms, fell)
