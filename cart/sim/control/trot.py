"""Model-based trot: Raibert footholds, analytic IK, gravity feed-forward, terrain levelling.

Per 50 Hz tick the controller plans each foot in the gravity-aligned, yaw-rotated base
frame: stance feet slide backward under the commanded base twist, swing feet arc (sin^2
lift, so they land softly) toward a Raibert foothold. Foot heights follow a ground plane
fitted to where feet really touched down, and roll/pitch are levelled by leg length.
The planned targets are then expressed in the tilted trunk frame for the IK: holding
them fixed in the trunk frame instead let a tilt slide the feet sideways under the body,
and the trot tipped over (measured here; see the issue-2 note). Joint targets carry the
weight-bearing torque, ``ctrl = q_des + tau_ff / kp`` for position servos, where
``tau_ff`` also damps vertical bounce and roll/pitch. Everything is vectorised over the
four legs: this runs inside every rollout.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

from cart.config.schema import RobotConfig, TrotConfig
from cart.sim.control.base import BaseCommand
from cart.sim.control.kinematics import inverse_kinematics, jacobian_transpose_times
from cart.sim.robot import RobotLayout

# Diagonal pairs FL+HR and FR+HL swing half a period apart.
_PHASE_OFFSET = np.array([0.0, 0.5, 0.5, 0.0])
_GRAVITY = 9.81


def _smoothstep(x: np.ndarray) -> np.ndarray:
    x = np.minimum(np.maximum(x, 0.0), 1.0)  # np.clip's wrapper costs more than the maths here
    return x * x * (3.0 - 2.0 * x)


@dataclass
class TrotState:
    """Everything the gait remembers between ticks; copied for snapshots."""

    tick: int = 0
    targets: np.ndarray = field(default_factory=lambda: np.zeros((4, 3)))  # foot targets, base-yaw frame
    liftoff: np.ndarray = field(default_factory=lambda: np.zeros((4, 3)))
    touchdown: np.ndarray = field(default_factory=lambda: np.zeros((4, 3)))  # world points for the plane
    reach: np.ndarray = field(default_factory=lambda: np.zeros(4))  # extra reach of late feet
    landed: np.ndarray = field(default_factory=lambda: np.zeros(4, dtype=bool))
    swing: np.ndarray = field(default_factory=lambda: np.zeros(4, dtype=bool))
    slope: np.ndarray = field(default_factory=lambda: np.zeros(2))  # world dz/dx, dz/dy
    v_bias: np.ndarray = field(default_factory=lambda: np.zeros(2))  # integral velocity correction

    def copy(self) -> TrotState:
        return TrotState(self.tick, self.targets.copy(), self.liftoff.copy(), self.touchdown.copy(),
                         self.reach.copy(), self.landed.copy(), self.swing.copy(), self.slope.copy(),
                         self.v_bias.copy())


class TrotController:
    """Trot gait behind the :class:`~cart.sim.control.base.LowLevelController` protocol."""

    def __init__(self, robot: RobotConfig, layout: RobotLayout, control_dt: float = 0.02,
                 **params: float) -> None:
        self.cfg = TrotConfig(**params)
        self.robot = robot
        self.layout = layout
        self.kin = layout.kinematics
        self.control_dt = control_dt
        self.kp, self.kv = robot.kp, robot.kv
        # Nominal stance: under each leg plane, at the hip's x; reset() shifts it under the
        # centre of mass (see there).
        self._under_hips = self.kin.hip.copy()
        self._under_hips[:, 1] += self.kin.lateral
        self.nominal = self._under_hips.copy()
        self._step_lo, self._step_hi = self.nominal - self.cfg.max_step, self.nominal + self.cfg.max_step
        self.weight = layout.mass * _GRAVITY
        self.max_grad = math.tan(math.radians(self.cfg.max_slope_deg))
        self.stance_time = self.cfg.period * (1 - self.cfg.swing_fraction)
        # Gains in units of the robot's own size, so one config serves ANYmal and Go2.
        self.swing_height = self.cfg.swing_height * float(np.mean(self.kin.l1 + self.kin.l2))
        self.tilt_scale = self.weight * float(np.mean(np.abs(self.kin.hip[:, 0])))
        self.foot_offset_y = 0.0  # injected lateral stance-foot offset dq (paper Fig. 3)
        self.state = TrotState()

    # -- protocol ---------------------------------------------------------------------
    def standing_pose(self, height: float) -> np.ndarray:
        """Joint angles (12,) for a level stand at ``height``, for episode initialisation."""
        feet = self.nominal.copy()
        feet[:, 2] = -(height - self.kin.foot_radius)
        return inverse_kinematics(self.kin, feet).ravel()

    def reset(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        # Centre the footholds under the whole-body centre of mass. Legs whose knees all
        # bend one way move it off the hip centre by a few cm, and the Raibert term then
        # settles at a velocity error of offset / gain (Go2 drifted backward at -0.2 m/s).
        lay = self.layout
        rot = data.xmat[lay.trunk_body].reshape(3, 3)
        com = rot.T @ (data.subtree_com[lay.trunk_body] - data.xpos[lay.trunk_body])
        self.nominal = self._under_hips.copy()
        self.nominal[:, :2] += com[:2]
        self._step_lo, self._step_hi = self.nominal - self.cfg.max_step, self.nominal + self.cfg.max_step
        st = TrotState()
        st.targets = self.nominal.copy()
        st.targets[:, 2] = -(self.robot.h0 - self.kin.foot_radius)
        st.liftoff = st.targets.copy()
        st.touchdown = data.site_xpos[self.layout.foot_sites].copy()
        st.landed[:] = True
        self.state = st

    def get_state(self) -> TrotState:
        return self.state.copy()

    def set_state(self, state: TrotState) -> None:
        self.state = state.copy()

    def compute(self, data: mujoco.MjData, command: BaseCommand) -> np.ndarray:
        cfg, st, lay, kin = self.cfg, self.state, self.layout, self.kin
        dt = self.control_dt
        rot = data.xmat[lay.trunk_body].reshape(3, 3)
        yaw = math.atan2(rot[1, 0], rot[0, 0])
        cy, sy = math.cos(yaw), math.sin(yaw)
        roll = math.atan2(rot[2, 1], rot[2, 2])
        pitch = -math.asin(max(-1.0, min(1.0, rot[2, 0])))
        vel = data.qvel[lay.free_dof:lay.free_dof + 3]
        vhx, vhy = cy * vel[0] + sy * vel[1], -sy * vel[0] + cy * vel[1]
        contact = data.sensordata[lay.touch_adr] > cfg.contact_force

        phase = (st.tick * dt / cfg.period + _PHASE_OFFSET) % 1.0
        swing = phase < cfg.swing_fraction
        s_swing = phase / cfg.swing_fraction
        s_stance = (phase - cfg.swing_fraction) / (1.0 - cfg.swing_fraction)
        lifting = swing & ~st.swing
        landing = ~swing & st.swing
        st.liftoff[lifting] = st.targets[lifting]
        st.reach[landing] = 0.0
        st.landed[landing] = False
        st.swing = swing

        # Stance feet move against the commanded base twist, plus an integral correction:
        # servo compliance couples vertical load into fore-aft foot motion (its sign set by
        # the knee direction), and slopes pull, so a pure kinematic gait drifts.
        vx_cmd, vy_cmd, wz = command.vx, command.vy, command.yaw_rate
        bias, cap, gain = st.v_bias, cfg.max_velocity_bias, cfg.velocity_ki * dt
        bias[0] = max(-cap, min(cap, bias[0] + gain * (vx_cmd - vhx)))
        bias[1] = max(-cap, min(cap, bias[1] + gain * (vy_cmd - vhy)))
        vx, vy = vx_cmd + bias[0], vy_cmd + bias[1]
        tx, ty = st.targets[:, 0], st.targets[:, 1]
        stance = ~swing
        tx[stance] -= (vx - wz * ty[stance]) * dt
        ty[stance] -= (vy + wz * tx[stance]) * dt

        # Swing feet head for a Raibert foothold, recomputed every tick.
        half = 0.5 * self.stance_time
        hold_x = self.nominal[:, 0] + (vx - wz * self.nominal[:, 1]) * half + cfg.raibert_gain * (vhx - vx_cmd)
        hold_y = self.nominal[:, 1] + (vy + wz * self.nominal[:, 0]) * half + cfg.raibert_gain * (vhy - vy_cmd)
        hold_x = np.minimum(np.maximum(hold_x, self._step_lo[:, 0]), self._step_hi[:, 0])
        hold_y = np.minimum(np.maximum(hold_y, self._step_lo[:, 1]), self._step_hi[:, 1])
        # Feet travel forward only while high (20-80 % of swing) so they do not trip on bumps.
        blend = _smoothstep((s_swing - 0.2) / 0.6)
        # A foot that meets the ground late in its swing stays where it touched rather
        # than being driven on into the bump.
        early = swing & contact & (s_swing > 0.6)
        moving = swing & ~early
        tx[moving] = (st.liftoff[:, 0] + (hold_x - st.liftoff[:, 0]) * blend)[moving]
        ty[moving] = (st.liftoff[:, 1] + (hold_y - st.liftoff[:, 1]) * blend)[moving]

        # Touchdowns refresh the ground plane; late feet keep reaching down.
        new_contact = stance & contact & ~st.landed
        if new_contact.any():
            st.touchdown[new_contact] = data.site_xpos[lay.foot_sites[new_contact]]
            st.landed |= new_contact
            self._fit_plane()
        late = stance & ~st.landed
        st.reach[late] = np.minimum(st.reach[late] + cfg.reach_down_speed * dt, 0.1)

        gx = cy * st.slope[0] + sy * st.slope[1]
        gy = -sy * st.slope[0] + cy * st.slope[1]
        ground = gx * tx + gy * ty - (command.body_height - kin.foot_radius)
        # Up in the first 30 % of swing, down in the last 30 %, zero vertical speed at
        # lift-off and touchdown: no stomping.
        lift = np.where(swing, self.swing_height * _smoothstep(np.minimum(s_swing, 1.0 - s_swing) / 0.3), -st.reach)
        level = cfg.level_gain * (-pitch * kin.hip[:, 0] + roll * kin.hip[:, 1])
        z_prev = st.targets[:, 2].copy()
        st.targets[:, 2] = ground + lift + level
        st.targets[early, 2] = np.maximum(st.targets[early, 2], z_prev[early])

        feet = st.targets.copy()
        if self.foot_offset_y:
            feet[stance, 1] += self.foot_offset_y * np.sin(2.0 * np.pi * s_stance[stance])
        # Targets live in the gravity-aligned yaw frame; express them in the tilted trunk
        # frame (p_trunk = R^T R_yaw p), so a tilt does not drag the feet sideways.
        feet = feet @ (np.array([[cy, sy, 0.0], [-sy, cy, 0.0], [0.0, 0.0, 1.0]]) @ rot)
        q_des = inverse_kinematics(kin, feet)
        ctrl = q_des
        if cfg.gravity_ff:
            # No velocity feed-forward: differentiating targets that move with the measured
            # tilt injects noise through kv and destabilised the gait.
            tau = jacobian_transpose_times(kin, data.qpos[lay.joint_qpos].reshape(4, 3),
                                           self._support_forces(data, stance, feet, rot, roll, pitch))
            ctrl = q_des - tau / self.kp
        ctrl = ctrl.ravel()
        data.ctrl[lay.actuators] = ctrl
        st.tick += 1
        return ctrl

    def _support_forces(self, data: mujoco.MjData, stance: np.ndarray, feet: np.ndarray, rot: np.ndarray,
                        roll: float, pitch: float) -> np.ndarray:
        """Ground reactions (4, 3), trunk frame, that stance feet should carry.

        The body's weight, shared by the stance feet, plus damping of vertical motion and
        a roll/pitch moment (a small virtual-model balance term): a trot on position servos
        alone bounces near its vertical resonance and tips over sideways.
        """
        cfg = self.cfg
        n = int(stance.sum())
        if n == 0:
            return np.zeros((4, 3))
        lay = self.layout
        vz = data.qvel[lay.free_dof + 2]
        w_local = data.qvel[lay.free_dof + 3:lay.free_dof + 6]
        fz = np.full(4, self.weight * (1.0 - cfg.height_damping * vz) / n)
        tau_x = -self.tilt_scale * (cfg.tilt_kp * roll + cfg.tilt_kd * w_local[0])
        tau_y = -self.tilt_scale * (cfg.tilt_kp * pitch + cfg.tilt_kd * w_local[1])
        x, y = feet[:, 0], feet[:, 1]
        sx, sy = float((x[stance] ** 2).sum()), float((y[stance] ** 2).sum())
        fz += tau_x * y / max(sy, 1e-3) - tau_y * x / max(sx, 1e-3)
        fz = np.where(stance, np.maximum(fz, 0.0), 0.0)
        return fz[:, None] * rot[2][None, :]

    def _fit_plane(self) -> None:
        pts = self.state.touchdown
        a = np.column_stack([pts[:, 0], pts[:, 1], np.ones(4)])
        coef, *_ = np.linalg.lstsq(a, pts[:, 2], rcond=None)
        grad = coef[:2]
        norm = float(np.hypot(grad[0], grad[1]))
        if norm > self.max_grad:
            grad = grad * (self.max_grad / norm)
        self.state.slope = grad
