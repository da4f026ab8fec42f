"""What a trial log holds, tick by tick and decision by decision, and its MCAP writer.

The simulator side (``cart.sim.trial_recording``) fills :class:`TickState` and
:class:`DecisionState` from MuJoCo; the sinks here (MCAP below, Rerun in
``cart.logs.rerun_log``) turn them into files without knowing where they came from.
``TOPICS`` is the topic map of CART's own logs, and the replay's default.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

import numpy as np

from cart.logs import ros2_messages as ros
from cart.logs.mcap_log import McapLog

# role -> topic; a real robot's log names its own topics in a YAML map (cart.logs.topic_map)
TOPICS: dict[str, str] = {
    "camera_rgb": "/camera/color/image_raw",
    "camera_depth": "/camera/depth/image_raw",
    "camera_info": "/camera/color/camera_info",
    "joint_states": "/joint_states",
    "imu": "/imu/data",
    "odometry": "/odom",
    "command": "/cmd_vel",
    "body_height": "/cart/cmd_body_height",
    "foot_contacts": "/cart/foot_contacts",
    "height_scan": "/cart/height_scan",
    "tf": "/tf",
    "tf_static": "/tf_static",
    "decision": "/cart/decision",
    "decision_cost": "/cart/decision_cost",
    "surface": "/cart/surface_class",
}
ODOM_FRAME, BASE_FRAME, CAMERA_FRAME = "odom", "base", "camera_optical"


@dataclass
class StaticInfo:
    """What holds for the whole trial."""

    joint_names: list[str]
    foot_names: list[str]
    camera_translation: np.ndarray  # optical frame in the base frame
    camera_rotation: np.ndarray  # (3, 3)
    image_size: tuple[int, int]  # (H, W)
    fovy_deg: float
    candidates: np.ndarray  # (K, 2): each library sequence's first (alpha, dh)
    terrain_heights: np.ndarray | None = None  # (ny, nx) raster, for the 3D view
    terrain_origin: tuple[float, float, float] = (0.0, 0.0, 0.0)  # x, y origin, resolution
    tiles: list[tuple[float, float, str, str]] = field(default_factory=list)  # x0, x1, visual, physical
    visual_rgb: dict[str, tuple[float, float, float]] = field(default_factory=dict)  # each look's colour
    h0: float = 0.0  # nominal standing height
    start_position: tuple[float, float, float] = (0.0, 0.0, 0.0)  # the base at the start


@dataclass
class TickState:
    t_ns: int
    joint_position: np.ndarray
    joint_velocity: np.ndarray
    joint_effort: np.ndarray
    base_position: np.ndarray
    base_orientation: np.ndarray  # (w, x, y, z)
    base_linear: np.ndarray  # in the base frame
    base_angular: np.ndarray  # in the base frame (the gyro)
    acceleration: np.ndarray  # the accelerometer
    foot_contact: np.ndarray
    foot_force: np.ndarray
    foot_slip: np.ndarray
    foot_positions: np.ndarray  # (4, 3) world
    command: np.ndarray  # vx, vy, yaw rate, body height
    alpha: float
    dh: float


@dataclass
class DecisionState:
    t_ns: int
    rgb: np.ndarray  # (H, W, 3) uint8
    depth: np.ndarray  # (H, W) float32 metres
    scan_points: np.ndarray  # (N, 3) world: the height scan's ground points
    visual: str
    physical: str
    method: str
    chosen: int
    alpha: float
    dh: float
    blind: bool
    scores: np.ndarray | None
    context: np.ndarray | None


class TrialSink(Protocol):
    def start(self, info: StaticInfo, t_ns: int) -> None: ...

    def tick(self, s: TickState) -> None: ...

    def decision(self, s: DecisionState) -> None: ...

    def cost(self, t_ns: int, cost: float, terms: dict[str, float], fell: bool) -> None: ...

    def close(self) -> Path: ...


class McapTrialSink:
    """ROS 2 topics (``TOPICS``) in an MCAP file; timestamps are sim time."""

    def __init__(self, path: Path) -> None:
        self._log = McapLog(path)
        self._info: StaticInfo | None = None

    def start(self, info: StaticInfo, t_ns: int) -> None:
        self._info = info
        camera = ros.transform(BASE_FRAME, CAMERA_FRAME, info.camera_translation,
                               ros.matrix_to_quat(info.camera_rotation), t_ns)
        self._log.write(TOPICS["tf_static"], "tf2_msgs/TFMessage", ros.tf_message([camera]), t_ns)

    def tick(self, s: TickState) -> None:
        info, w, t = self._info, self._log.write, s.t_ns
        w(TOPICS["joint_states"], "sensor_msgs/JointState",
          ros.joint_state(info.joint_names, s.joint_position, s.joint_velocity, s.joint_effort, t), t)
        w(TOPICS["imu"], "sensor_msgs/Imu", ros.imu(s.base_orientation, s.base_angular, s.acceleration, t,
                                                    BASE_FRAME), t)
        w(TOPICS["odometry"], "nav_msgs/Odometry", ros.odometry(s.base_position, s.base_orientation, s.base_linear,
                                                                s.base_angular, t, ODOM_FRAME, BASE_FRAME), t)
        w(TOPICS["tf"], "tf2_msgs/TFMessage", ros.tf_message(
            [ros.transform(ODOM_FRAME, BASE_FRAME, s.base_position, s.base_orientation, t)]), t)
        w(TOPICS["foot_contacts"], "cart_msgs/FootContacts",
          ros.foot_contacts(info.foot_names, s.foot_contact, s.foot_force, s.foot_slip, t, BASE_FRAME), t)
        w(TOPICS["command"], "geometry_msgs/TwistStamped",
          ros.twist_stamped(s.command[0], s.command[1], s.command[2], t, BASE_FRAME), t)
        w(TOPICS["body_height"], "std_msgs/Float64", ros.float64(s.command[3]), t)

    def decision(self, s: DecisionState) -> None:
        info, w, t = self._info, self._log.write, s.t_ns
        h, wd = info.image_size
        w(TOPICS["camera_rgb"], "sensor_msgs/Image", ros.image_rgb8(s.rgb, t, CAMERA_FRAME), t)
        w(TOPICS["camera_depth"], "sensor_msgs/Image", ros.image_32fc1(s.depth, t, CAMERA_FRAME), t)
        w(TOPICS["camera_info"], "sensor_msgs/CameraInfo", ros.camera_info(h, wd, info.fovy_deg, t, CAMERA_FRAME), t)
        w(TOPICS["height_scan"], "sensor_msgs/PointCloud2", ros.point_cloud_xyz(s.scan_points, t, ODOM_FRAME), t)
        w(TOPICS["surface"], "cart_msgs/SurfaceClass", ros.surface_class(s.visual, s.physical, t), t)
        w(TOPICS["decision"], "cart_msgs/Decision", ros.decision(s.method, s.chosen, s.alpha, s.dh, s.blind, s.scores,
                                                                 s.context, info.candidates, t), t)

    def cost(self, t_ns: int, cost: float, terms: dict[str, float], fell: bool) -> None:
        self._log.write(TOPICS["decision_cost"], "cart_msgs/DecisionCost", ros.decision_cost(cost, terms, fell, t_ns),
                        t_ns)

    def close(self) -> Path:
        return self._log.close()
