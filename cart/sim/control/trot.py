"""Model-based trot: Raibert footholds, analytic IK, gravity feed-forward, terrain levelling.

Per 50 Hz tick the controller plans each foot in the gravity-aligned, yaw-rotated base
frame: stance feet slide backward under the commanded base twist, swing feet arc (sin^2
lift, so they land softly) toward a Raibert foothold. Foot heights follow a ground plane
fitted to where feet really touched down, and roll/pitch are levelled by leg length.
The planned targets are then expressed in the tilted trunk frame for the IK: holding
them fixed in the trunk frame instead let a tilt slide the feet sideways under the body,
and the trot tipped over (measured here). Joint targets carry the
weight-bearing torque, ``ctrl = q_des + tau_ff / kp`` for position servos, where
``tau_ff`` also damps vertical bounce and roll/pitch.

The gait runs on a batch of robots at once (arrays (N, 4, ...)): the protocol methods
drive one robot (N = 1), and :meth:`TrotController.compute_batch` drives the K branch
rollouts of a labelling step together, so Python overhead is paid once per tick, not K
times. Both are the same code.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, fields

import mujoco
import numpy as np

from cart.config.schema import RobotConfig, TrotConfig
from cart.sim.control.base import COMMAND_CHANNELS, BaseCommand
from cart.sim.control.kinematics import inverse_kinematics, jacobian_transpose_times
from cart.sim.measurements import trunk_motion_batch
from cart.sim.robot import RobotLayout

# Diagonal pairs FL+HR and FR+HL swing half a period apart.
_PHASE_OFFSET = np.array([0.0, 0.5, 0.5, 0.0])
_GRAVITY = 9.81

# A height map: world (x, y) arrays -> ground heights of the same shape (the course raster).
HeightMap = Callable[[np.ndarray, np.ndarray], np.ndarray]
# Fore-aft foothold shifts tried off a step edge, smallest first: 0, -2.5, +2.5, ... +-17.5 cm.
_EDGE_SHIFTS = np.arange(-7, 8)[np.argsort(np.abs(np.arange(-7, 8)), kind="stable")] * 0.025


def _world_xy(bx: np.ndarray, by: np.ndarray, c: np.ndarray, s: np.ndarray, x: np.ndarray,
              y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World x, y of yaw-frame offsets (x, y) from a base at (bx, by) with heading (cos c, sin s);
    every argument broadcast to the offsets' shape."""
    return bx + c * x - s * y, by + s * x + c * y


def _smoothstep(x: np.ndarray) -> np.ndarray:
    x = np.minimum(np.maximum(x, 0.0), 1.0)  # np.clip's wrapper costs more than the maths here
    return x * x * (3.0 - 2.0 * x)


@dataclass
class TrotState:
    """Everything the gait remembers between ticks, for a batch of N robots."""

    tick: np.ndarray  # (N,) int
    targets: np.ndarray  # (N, 4, 3) foot targets, gravity-aligned yaw frame
    liftoff: np.ndarray  # (N, 4, 3)
    touchdown: np.ndarray  # (N, 4, 3) world points for the ground plane
    reach: np.ndarray  # (N, 4) extra reach of late feet
    landed: np.ndarray  # (N, 4) bool
    swing: np.ndarray  # (N, 4) bool
    slope: np.ndarray  # (N, 2) world dz/dx, dz/dy
    v_bias: np.ndarray  # (N, 2) integral velocity correction
    lift_ground: np.ndarray  # (N, 4) raster height where each foot last lifted off (terrain_aware)

    def copy(self) -> TrotState:
        return TrotState(*(getattr(self, f.name).copy() for f in fields(self)))

    def repeat(self, n: int) -> TrotState:
        """n copies of a one-robot state, as a batch."""
        return TrotState(*(np.repeat(getattr(self, f.name), n, axis=0) for f in fields(self)))


@dataclass(frozen=True)
class TrotInputs:
    """What one tick reads from each robot's physics, stacked over the batch."""

    rot: np.ndarray  # (N, 3, 3) trunk orientation
    vel: np.ndarray  # (N, 3) base linear velocity, world
    w_local: np.ndarray  # (N, 3) base angular velocity, trunk frame
    q: np.ndarray  # (N, 4, 3) leg joint angles
    touch: np.ndarray  # (N, 4) foot touch force
    feet: np.ndarray  # (N, 4, 3) foot site positions, world
    base: np.ndarray  # (N, 3) trunk position, world

    @classmethod
    def gather(cls, datas: list[mujoco.MjData], layout: RobotLayout) -> TrotInputs:
        f, jq = layout.free_dof, layout.joint_qpos
        rot, vel = trunk_motion_batch(datas, layout)
        return cls(rot, vel, np.stack([d.qvel[f + 3:f + 6] for d in datas]),
                   np.stack([d.qpos[jq] for d in datas]).reshape(-1, 4, 3),
                   np.stack([d.sensordata[layout.touch_adr] for d in datas]),
                   np.stack([d.site_xpos[layout.foot_sites] for d in datas]),
                   np.stack([d.xpos[layout.trunk_body] for d in datas]))


class TrotController:
    """Trot gait behind the :class:`~cart.sim.control.base.LowLevelController` protocol."""

    channels = COMMAND_CHANNELS  # velocity, yaw rate and body height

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
        self._set_nominal(self._under_hips.copy())
        self.weight = layout.mass * _GRAVITY
        self.max_grad = math.tan(math.radians(self.cfg.max_slope_deg))
        self.stance_time = self.cfg.period * (1 - self.cfg.swing_fraction)
        # Gains in units of the robot's own size, so one config serves ANYmal and Go2.
        self.swing_height = self.cfg.swing_height * float(np.mean(self.kin.l1 + self.kin.l2))
        self.tilt_scale = self.weight * float(np.mean(np.abs(self.kin.hip[:, 0])))
        self.foot_offset_y = 0.0  # injected lateral stance-foot offset dq (paper Fig. 3)
        self.height_map: HeightMap | None = None  # read only with cfg.terrain_aware (set_height_map)
        self.state = self._initial_state(np.zeros((4, 3)))

    def _set_nominal(self, nominal: np.ndarray) -> None:
        self.nominal = nominal
        self._step_lo, self._step_hi = nominal - self.cfg.max_step, nominal + self.cfg.max_step
        # Fore-aft probe points (4, 9) around a foothold for the edge test: edge_margin behind
        # and ahead, plus a share of the knee's offset from the foot on the knee's side.
        kin, cfg = self.kin, self.cfg
        stand = nominal.copy()
        stand[:, 2] = -(self.robot.h0 - kin.foot_radius)
        q = inverse_kinematics(kin, stand)
        knee_dx = kin.hip[:, 0] - kin.l1 * np.sin(q[:, 1] + kin.beta1) - nominal[:, 0]
        ahead = cfg.edge_margin + cfg.knee_margin_fraction * np.maximum(knee_dx, 0.0)
        behind = cfg.edge_margin + cfg.knee_margin_fraction * np.maximum(-knee_dx, 0.0)
        t = np.linspace(-1.0, 1.0, 9)
        self._edge_probe = np.where(t < 0, t[None] * behind[:, None], t[None] * ahead[:, None])

    def _initial_state(self, feet_world: np.ndarray) -> TrotState:
        targets = self.nominal.copy()
        targets[:, 2] = -(self.robot.h0 - self.kin.foot_radius)
        return TrotState(np.zeros(1, dtype=np.int64), targets[None].copy(), targets[None].copy(),
                         feet_world[None].copy(), np.zeros((1, 4)), np.ones((1, 4), dtype=bool),
                         np.zeros((1, 4), dtype=bool), np.zeros((1, 2)), np.zeros((1, 2)), np.zeros((1, 4)))

    def set_height_map(self, height_map: HeightMap) -> None:
        """The ground heights a terrain-aware swing plans footholds and clearance from (the
        course raster, as a robot's elevation map would give it); ignored unless
        ``terrain_aware``."""
        self.height_map = height_map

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
        nominal = self._under_hips.copy()
        nominal[:, :2] += com[:2]
        self._set_nominal(nominal)
        self.state = self._initial_state(data.site_xpos[lay.foot_sites])

    def get_state(self) -> TrotState:
        return self.state.copy()

    def set_state(self, state: TrotState) -> None:
        self.state = state.copy()

    def compute(self, data: mujoco.MjData, command: BaseCommand) -> np.ndarray:
        ctrl = self.step(self.state, TrotInputs.gather([data], self.layout), command.as_row())[0]
        data.ctrl[self.layout.actuators] = ctrl
        return ctrl

    def compute_batch(self, state: TrotState, datas: list[mujoco.MjData], commands: np.ndarray,
                      inputs: TrotInputs | None = None) -> None:
        """One tick for a batch: ``state`` (N robots) advances, each data gets its controls."""
        inputs = TrotInputs.gather(datas, self.layout) if inputs is None else inputs
        ctrl = self.step(state, inputs, commands)
        actuators = self.layout.actuators
        for d, c in zip(datas, ctrl, strict=True):
            d.ctrl[actuators] = c

    # -- the gait, batched ----------------------------------------------------------------
    def step(self, st: TrotState, inp: TrotInputs, commands: np.ndarray) -> np.ndarray:
        """Advance ``st`` by one tick and return joint position targets (N, 12).

        ``commands`` is (N, 4): vx, vy, yaw rate in the yaw frame, body height.
        """
        cfg, kin, dt = self.cfg, self.kin, self.control_dt
        rot = inp.rot
        yaw = np.arctan2(rot[:, 1, 0], rot[:, 0, 0])
        cy, sy = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
        roll = np.arctan2(rot[:, 2, 1], rot[:, 2, 2])[:, None]
        pitch = -np.arcsin(np.minimum(np.maximum(rot[:, 2, 0], -1.0), 1.0))[:, None]
        vel = inp.vel
        vhx = cy[:, 0] * vel[:, 0] + sy[:, 0] * vel[:, 1]
        vhy = -sy[:, 0] * vel[:, 0] + cy[:, 0] * vel[:, 1]
        contact = inp.touch > cfg.contact_force

        phase = (st.tick[:, None] * (dt / cfg.period) + _PHASE_OFFSET) % 1.0
        swing = phase < cfg.swing_fraction
        s_swing = phase / cfg.swing_fraction
        lifting = swing & ~st.swing
        landing = ~swing & st.swing
        st.liftoff[lifting] = st.targets[lifting]
        st.reach[landing] = 0.0
        st.landed[landing] = False
        st.swing = swing
        stance = ~swing

        # Stance feet move against the commanded base twist, plus an integral correction:
        # servo compliance couples vertical load into fore-aft foot motion (its sign set by
        # the knee direction), and slopes pull, so a pure kinematic gait drifts.
        cap = cfg.max_velocity_bias
        # The error is clipped before integrating: a steady drift still winds the bias up,
        # but the large transient errors of a stumble on a box do not.
        error = np.stack([commands[:, 0] - vhx, commands[:, 1] - vhy], axis=1)
        error = np.minimum(np.maximum(error, -cfg.velocity_error_clip), cfg.velocity_error_clip)
        st.v_bias[:] = np.minimum(np.maximum(st.v_bias + cfg.velocity_ki * dt * error, -cap), cap)
        vx = (commands[:, 0] + st.v_bias[:, 0])[:, None]
        vy = (commands[:, 1] + st.v_bias[:, 1])[:, None]
        wz = commands[:, 2][:, None]
        tx, ty = st.targets[..., 0], st.targets[..., 1]
        tx -= np.where(stance, (vx - wz * ty) * dt, 0.0)
        ty -= np.where(stance, (vy + wz * tx) * dt, 0.0)

        # Swing feet head for a Raibert foothold, recomputed every tick.
        half = 0.5 * self.stance_time
        nx, ny = self.nominal[:, 0], self.nominal[:, 1]
        hold_x = nx + (vx - wz * ny) * half + cfg.raibert_gain * (vhx - commands[:, 0])[:, None]
        hold_y = ny + (vy + wz * nx) * half + cfg.raibert_gain * (vhy - commands[:, 1])[:, None]
        hold_x = np.minimum(np.maximum(hold_x, self._step_lo[:, 0]), self._step_hi[:, 0])
        hold_y = np.minimum(np.maximum(hold_y, self._step_lo[:, 1]), self._step_hi[:, 1])
        terrain = cfg.terrain_aware and self.height_map is not None
        if terrain:
            hold_x = np.minimum(np.maximum(hold_x + self._edge_shift(inp.base, cy, sy, hold_x, hold_y, swing),
                                           self._step_lo[:, 0]), self._step_hi[:, 0])
        # Feet travel forward only while high (20-80 % of swing) so they do not trip on bumps.
        blend = _smoothstep((s_swing - 0.2) / 0.6)
        # A foot that meets the ground late in its swing stays where it touched rather
        # than being driven on into the bump.
        early = swing & contact & (s_swing > 0.6)
        moving = swing & ~early
        lift_x, lift_y = st.liftoff[..., 0], st.liftoff[..., 1]
        tx[:] = np.where(moving, lift_x + (hold_x - lift_x) * blend, tx)
        ty[:] = np.where(moving, lift_y + (hold_y - lift_y) * blend, ty)

        # Touchdowns refresh the ground plane; late feet keep reaching down.
        new_contact = stance & contact & ~st.landed
        if new_contact.any():
            st.touchdown[new_contact] = inp.feet[new_contact]
            st.landed |= new_contact
            rows = new_contact.any(axis=1)
            st.slope[rows] = self._fit_planes(st.touchdown[rows])
        reached = np.minimum(st.reach + cfg.reach_down_speed * dt, cfg.max_reach)
        st.reach[:] = np.where(stance & ~st.landed, reached, st.reach)

        if terrain:
            ground = self._raster_ground(st, inp.base, inp.feet, cy, sy, hold_x, hold_y, blend, swing, lifting)
        else:
            gx = cy * st.slope[:, :1] + sy * st.slope[:, 1:]
            gy = -sy * st.slope[:, :1] + cy * st.slope[:, 1:]
            ground = gx * tx + gy * ty
        ground = ground - (commands[:, 3:4] - kin.foot_radius)
        # Up in the first 30 % of swing, down in the last 30 %, zero vertical speed at
        # lift-off and touchdown: no stomping.
        lift = np.where(swing, self.swing_height * _smoothstep(np.minimum(s_swing, 1.0 - s_swing) / 0.3), -st.reach)
        level = cfg.level_gain * (-pitch * kin.hip[:, 0] + roll * kin.hip[:, 1])
        if terrain:
            lift = lift + np.where(swing, self._extra_clearance(inp.base, cy, sy, tx, ty, hold_x, hold_y,
                                                                ground + lift + level, s_swing), 0.0)
        z_new = ground + lift + level
        st.targets[..., 2] = np.where(early, np.maximum(z_new, st.targets[..., 2]), z_new)

        feet = st.targets.copy()
        if self.foot_offset_y:
            s_stance = (phase - cfg.swing_fraction) / (1.0 - cfg.swing_fraction)
            feet[..., 1] += np.where(stance, self.foot_offset_y * np.sin(2.0 * np.pi * s_stance), 0.0)
        # Targets live in the gravity-aligned yaw frame; express them in the tilted trunk
        # frame (p_trunk = R^T R_yaw p), so a tilt does not drag the feet sideways.
        yaw_t = np.zeros((len(rot), 3, 3))  # R_yaw^T
        yaw_t[:, 0, 0] = yaw_t[:, 1, 1] = cy[:, 0]
        yaw_t[:, 0, 1], yaw_t[:, 1, 0], yaw_t[:, 2, 2] = sy[:, 0], -sy[:, 0], 1.0
        feet = feet @ (yaw_t @ rot)
        q_des = inverse_kinematics(kin, feet)
        if cfg.gravity_ff:
            # No velocity feed-forward: differentiating targets that move with the measured
            # tilt injects noise through kv and destabilised the gait.
            tau = jacobian_transpose_times(kin, inp.q, self._support_forces(inp, stance, feet, roll, pitch))
            q_des -= tau / self.kp
        st.tick += 1
        return q_des.reshape(-1, 12)

    def _edge_shift(self, base: np.ndarray, cy: np.ndarray, sy: np.ndarray, hold_x: np.ndarray,
                    hold_y: np.ndarray, swing: np.ndarray) -> np.ndarray:
        """Fore-aft foothold shifts (N, 4) off step edges for the swing feet (stance feet do not
        use their foothold; 0 there): the smallest candidate shift whose ground stays within
        ``edge_tolerance`` of the foothold's over the leg's margins. A blind trot stood a hind
        foot just before a riser and a front foot just past one's nose, and the shank caught
        the edge (measured on stairs), so the margin is wider on the side the knee points to."""
        out = np.zeros_like(hold_x)
        n, leg = np.nonzero(swing)
        if n.size == 0:
            return out
        along = hold_x[n, leg][:, None, None] + _EDGE_SHIFTS[:, None] + self._edge_probe[leg][:, None, :]  # (M, S, P)
        c, s = cy[n, 0][:, None, None], sy[n, 0][:, None, None]
        wx, wy = _world_xy(base[n, 0][:, None, None], base[n, 1][:, None, None], c, s, along,
                           hold_y[n, leg][:, None, None])
        h = self.height_map(wx, wy)
        centre = self._edge_probe.shape[-1] // 2
        uneven = np.abs(h - h[..., centre:centre + 1]).max(axis=-1) > self.cfg.edge_tolerance  # (M, S)
        first_even = np.argmin(uneven, axis=-1)  # the first False; 0 when all are uneven
        out[n, leg] = np.where(uneven.all(axis=-1), 0.0, _EDGE_SHIFTS[first_even])
        return out

    def _raster_ground(self, st: TrotState, base: np.ndarray, feet: np.ndarray, cy: np.ndarray,
                       sy: np.ndarray, hold_x: np.ndarray, hold_y: np.ndarray, blend: np.ndarray, swing: np.ndarray,
                       lifting: np.ndarray) -> np.ndarray:
        """Ground height (N, 4) under each foot relative to the mean of the four, from the
        raster: stance feet where they stand (``feet``, world), swing feet moving from their lift-off ground to
        their foothold's as they travel. The base then rides ``h_cmd`` above the mean foot
        ground, level, however the steps lie; a plane fitted to touchdowns cannot tell a
        step from a slope, and a foot stepping down a stair reached for ground that was not there."""
        # Where each foot really is: a stance target that drifts while the body stalls must
        # not carry the foot's ground over a riser with it (measured: feet lifted, it fell).
        here = self.height_map(feet[..., 0], feet[..., 1])
        st.lift_ground[lifting] = here[lifting]
        hx, hy = _world_xy(base[:, :1], base[:, 1:2], cy, sy, hold_x, hold_y)
        landing = self.height_map(hx, hy)
        ground = np.where(swing, st.lift_ground + (landing - st.lift_ground) * blend, here)
        return ground - ground.mean(axis=1, keepdims=True)

    def _extra_clearance(self, base: np.ndarray, cy: np.ndarray, sy: np.ndarray, tx: np.ndarray,
                         ty: np.ndarray, hold_x: np.ndarray, hold_y: np.ndarray, z_planned: np.ndarray,
                         s_swing: np.ndarray) -> np.ndarray:
        """Extra lift (N, 4) so a swing foot clears the highest ground between it and its
        foothold by ``step_clearance``, fading to zero at lift-off and touchdown as the lift does."""
        cfg, r = self.cfg, self.kin.foot_radius
        t = np.linspace(0.0, 1.0, 5)
        px = tx[..., None] + (hold_x - tx)[..., None] * t
        py = ty[..., None] + (hold_y - ty)[..., None] * t
        wx, wy = _world_xy(base[:, :1, None], base[:, 1:2, None], cy[..., None], sy[..., None], px, py)
        highest = self.height_map(wx, wy).max(axis=-1)
        bottom = base[:, 2:3] + z_planned - r  # the foot's lowest point if it followed the plan
        envelope = _smoothstep(np.minimum(s_swing, 1.0 - s_swing) / 0.3)
        return np.maximum(highest + cfg.step_clearance - bottom, 0.0) * envelope

    def _support_forces(self, inp: TrotInputs, stance: np.ndarray, feet: np.ndarray, roll: np.ndarray,
                        pitch: np.ndarray) -> np.ndarray:
        """Ground reactions (N, 4, 3), trunk frame, that stance feet should carry.

        The body's weight, shared by the stance feet, plus damping of vertical motion and
        a roll/pitch moment (a small virtual-model balance term): a trot on position servos
        alone bounces near its vertical resonance and tips over sideways.
        """
        cfg = self.cfg
        n = np.maximum(stance.sum(axis=1, keepdims=True), 1)
        vz = inp.vel[:, 2:3]
        fz = self.weight * (1.0 - cfg.height_damping * vz) / n
        tau_x = -self.tilt_scale * (cfg.tilt_kp * roll + cfg.tilt_kd * inp.w_local[:, 0:1])
        tau_y = -self.tilt_scale * (cfg.tilt_kp * pitch + cfg.tilt_kd * inp.w_local[:, 1:2])
        x, y = feet[..., 0], feet[..., 1]
        sx = np.maximum(np.where(stance, x * x, 0.0).sum(axis=1, keepdims=True), 1e-3)
        sy = np.maximum(np.where(stance, y * y, 0.0).sum(axis=1, keepdims=True), 1e-3)
        fz = fz + tau_x * y / sy - tau_y * x / sx
        fz = np.where(stance, np.maximum(fz, 0.0), 0.0)
        return fz[..., None] * inp.rot[:, None, 2, :]

    def _fit_planes(self, points: np.ndarray) -> np.ndarray:
        """Gradients (M, 2) of least-squares planes z = a x + b y + c through (M, 4, 3) points."""
        a = np.concatenate([points[..., :2], np.ones(points.shape[:-1] + (1,))], axis=-1)
        ata = np.swapaxes(a, -1, -2) @ a + 1e-9 * np.eye(3)  # a tiny ridge for collinear feet
        atb = np.swapaxes(a, -1, -2) @ points[..., 2:3]
        grad = np.linalg.solve(ata, atb)[..., :2, 0]
        norm = np.hypot(grad[:, 0], grad[:, 1])[:, None]
        return grad * np.minimum(1.0, self.max_grad / np.maximum(norm, 1e-12))
