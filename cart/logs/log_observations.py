"""CART's three modalities rebuilt from decoded log messages, as the live task builds them.

- S_p: one row per joint-state message (PROPRIO_FIELDS order), each field from the
  latest message of its topic at or before that tick; the window is the last rows at
  or before the decision, zero-padded at the start of a log as the live window is.
- S_m: ground heights at the yaw-aligned scan grid around the base, minus the base
  height, from the recorded height scan (nearest cloud point in x-y), or, for a log
  without one, from the depth image unprojected through the camera pose
  (:func:`scan_from_depth`).
- S_v: the latest RGB and depth images, depth rounded to float16 as the live
  observation is.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from cart.config.observation_spec import PROPRIO_DIM
from cart.logs import ros2_messages as ros


@dataclass
class Stream:
    """One topic's messages in time order, looked up by time."""

    role: str
    times: np.ndarray  # int64 ns
    messages: list

    @classmethod
    def of(cls, role: str, items: list[tuple[int, Any]]) -> Stream:
        return cls(role, np.array([t for t, _ in items], dtype=np.int64), [m for _, m in items])

    def latest(self, t_ns: int, tolerance_ns: int = 0) -> Any | None:
        """The last message stamped at or before ``t_ns`` (+ ``tolerance_ns``), else None."""
        i = int(np.searchsorted(self.times, t_ns + tolerance_ns, side="right")) - 1
        return self.messages[i] if i >= 0 else None


def projected_gravity(orientation_wxyz: np.ndarray) -> np.ndarray:
    """Unit gravity direction in the base frame, from the base orientation in the world."""
    return -ros.quat_to_matrix(orientation_wxyz)[2]


def _reorder(names: list[str], values: list[float], order: list[str] | None, role: str) -> list[float]:
    if not order:
        return list(values)
    index = {n: i for i, n in enumerate(names)}
    missing = [n for n in order if n not in index]
    if missing:
        raise ValueError(f"topics.{role}: names {missing} are not in the message (it has {names})")
    return [values[index[n]] for n in order]


def proprio_rows(streams: dict[str, Stream], joint_names: list[str] | None = None,
                 foot_names: list[str] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Tick times (N,) ns and S_p rows (N, PROPRIO_DIM) float32, one per joint-state message."""
    joints = streams["joint_states"]
    rows = np.zeros((len(joints.messages), PROPRIO_DIM), dtype=np.float32)
    for i, (t, js) in enumerate(zip(joints.times, joints.messages, strict=True)):
        imu, odom = streams["imu"].latest(t), streams["odometry"].latest(t)
        feet, cmd, height = (streams["foot_contacts"].latest(t), streams["command"].latest(t),
                             streams["body_height"].latest(t))
        if imu is None or odom is None or feet is None or cmd is None or height is None:
            continue  # a tick before every topic has spoken stays zero, like the live window's start
        names = list(js.name)
        lin = odom.twist.twist.linear
        w = imu.angular_velocity
        rows[i] = np.concatenate([
            _reorder(names, js.position, joint_names, "joint_states"),
            _reorder(names, js.velocity, joint_names, "joint_states"),
            _reorder(names, js.effort, joint_names, "joint_states"),
            [w.x, w.y, w.z], projected_gravity(ros.quat_wxyz(imu.orientation)), [lin.x, lin.y, lin.z],
            np.asarray(_reorder(list(feet.name), feet.in_contact, foot_names, "foot_contacts"), dtype=float),
            _reorder(list(feet.name), feet.slip_speed, foot_names, "foot_contacts"),
            [cmd.twist.linear.x, cmd.twist.linear.y, cmd.twist.angular.z, height.data],
        ]).astype(np.float32)
    return joints.times, rows


def proprio_window(times: np.ndarray, rows: np.ndarray, t_ns: int, window: int, tolerance_ns: int) -> np.ndarray:
    """The last ``window`` rows at or before ``t_ns``, zero-padded in front."""
    end = int(np.searchsorted(times, t_ns + tolerance_ns, side="right"))
    out = np.zeros((window, rows.shape[1]), dtype=np.float32)
    got = rows[max(0, end - window):end]
    if len(got):
        out[window - len(got):] = got
    return out


def base_pose(odom: Any) -> tuple[np.ndarray, np.ndarray]:
    """Base position (3,) and rotation matrix (3, 3) in the odometry frame."""
    p = odom.pose.pose.position
    return np.array([p.x, p.y, p.z]), ros.quat_to_matrix(ros.quat_wxyz(odom.pose.pose.orientation))


def scan_points_world(position: np.ndarray, rotation: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """World x-y (N, 2) of the yaw-frame scan grid around the base (the live task's arithmetic)."""
    yaw = math.atan2(rotation[1, 0], rotation[0, 0])
    c, s = math.cos(yaw), math.sin(yaw)
    return np.stack([position[0] + c * grid[:, 0] - s * grid[:, 1], position[1] + s * grid[:, 0] + c * grid[:, 1]],
                    axis=1)


def scan_from_cloud(cloud: np.ndarray, position: np.ndarray, rotation: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """S_m from ground points (M, 3) in the world: each grid point takes its nearest cloud point's height."""
    xy = scan_points_world(position, rotation, grid)
    d = ((xy[:, None, :] - cloud[None, :, :2]) ** 2).sum(-1)
    return (cloud[d.argmin(axis=1), 2] - position[2]).astype(np.float32)


def depth_points_world(depth: np.ndarray, k: list[float], camera_position: np.ndarray, camera_rotation: np.ndarray,
                       depth_max: float, stride: int = 1) -> np.ndarray:
    """Points (M, 3) in the world seen by a pinhole depth image (optical frame: x right, y down,
    z forward; ``k`` the row-major CameraInfo matrix); pixels at ``depth_max`` (sky) dropped."""
    fx, cx, fy, cy = k[0], k[2], k[4], k[5]
    v, u = np.mgrid[0:depth.shape[0]:stride, 0:depth.shape[1]:stride]
    z = depth[::stride, ::stride].astype(np.float64)
    keep = (z > 0) & (z < depth_max * 0.999)
    x = (u[keep] - cx) / fx * z[keep]
    y = (v[keep] - cy) / fy * z[keep]
    local = np.stack([x, y, z[keep]], axis=1)
    return camera_position + local @ camera_rotation.T


def scan_from_depth(points: np.ndarray, position: np.ndarray, rotation: np.ndarray, grid: np.ndarray,
                    spacing: float, fallback_height: float) -> tuple[np.ndarray, np.ndarray]:
    """S_m from depth points (M, 3) and the mask of grid cells the camera saw.

    A grid point is seen when a depth point lies within ``spacing`` of it in x-y; it takes
    the highest such point (the ground surface, not a point down a gap). Unseen points (under
    and behind the robot the trunk camera sees nothing) take the nearest seen point's height,
    or ``fallback_height`` (the ground under a standing robot, base z - h0) when none is seen.
    """
    xy = scan_points_world(position, rotation, grid)
    heights = np.full(len(grid), np.nan)
    if len(points):
        d2 = ((xy[:, None, :] - points[None, :, :2]) ** 2).sum(-1)
        near = d2 <= spacing * spacing
        z = np.where(near, points[None, :, 2], -np.inf).max(axis=1)
        heights = np.where(near.any(axis=1), z, np.nan)
    seen = np.isfinite(heights)
    if seen.any():
        gd = ((grid[:, None, :] - grid[None, seen, :]) ** 2).sum(-1)
        heights = np.where(seen, heights, heights[seen][gd.argmin(axis=1)])
    else:
        heights[:] = fallback_height
    return (heights - position[2]).astype(np.float32), seen
