"""ROS 2 messages as plain dicts from numpy values, and numpy values back from decoded messages.

Conventions (REP 103/105): x forward, y left, z up; quaternions stored (x, y, z, w); a
base twist is expressed in the base frame (``child_frame_id``); camera images and
``CameraInfo`` live in the optical frame (x right, y down, z forward).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

FLOAT64 = 8  # sensor_msgs/PointField.FLOAT64


def stamp(t_ns: int) -> dict:
    return {"sec": int(t_ns // 1_000_000_000), "nanosec": int(t_ns % 1_000_000_000)}


def stamp_ns(header: Any) -> int:
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


def header(t_ns: int, frame: str) -> dict:
    return {"stamp": stamp(t_ns), "frame_id": frame}


def _vec(v: Sequence[float]) -> dict:
    return {"x": float(v[0]), "y": float(v[1]), "z": float(v[2])}


def _quat(wxyz: Sequence[float]) -> dict:
    return {"x": float(wxyz[1]), "y": float(wxyz[2]), "z": float(wxyz[3]), "w": float(wxyz[0])}


def quat_wxyz(q: Any) -> np.ndarray:
    return np.array([q.w, q.x, q.y, q.z], dtype=np.float64)


def quat_to_matrix(wxyz: np.ndarray) -> np.ndarray:
    """Rotation matrix (3, 3) of a unit quaternion (w, x, y, z)."""
    w, x, y, z = wxyz
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def matrix_to_quat(r: np.ndarray) -> np.ndarray:
    """(w, x, y, z) of a rotation matrix (Shepperd's method; w >= 0)."""
    m = np.asarray(r, dtype=np.float64).reshape(3, 3)
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = 2.0 * math.sqrt(tr + 1.0)
        q = [0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
    else:
        i = int(np.argmax(np.diag(m)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(1.0 + m[i, i] - m[j, j] - m[k, k])
        q = [0.0] * 4
        q[0] = (m[k, j] - m[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (m[j, i] + m[i, j]) / s
        q[1 + k] = (m[k, i] + m[i, k]) / s
    q = np.array(q)
    return q if q[0] >= 0 else -q


# -- sensors -------------------------------------------------------------------------------
def image_rgb8(rgb: np.ndarray, t_ns: int, frame: str) -> dict:
    """``rgb`` (H, W, 3) uint8."""
    h, w, _ = rgb.shape
    return {"header": header(t_ns, frame), "height": h, "width": w, "encoding": "rgb8", "is_bigendian": 0,
            "step": 3 * w, "data": np.ascontiguousarray(rgb, dtype=np.uint8).tobytes()}


def image_32fc1(depth: np.ndarray, t_ns: int, frame: str) -> dict:
    """``depth`` (H, W) metres, as little-endian float32."""
    h, w = depth.shape
    return {"header": header(t_ns, frame), "height": h, "width": w, "encoding": "32FC1", "is_bigendian": 0,
            "step": 4 * w, "data": np.ascontiguousarray(depth, dtype="<f4").tobytes()}


def image_array(msg: Any, topic: str) -> np.ndarray:
    """(H, W, 3) uint8 for rgb8, (H, W) float32 for 32FC1; anything else is refused."""
    data = bytes(msg.data)
    if msg.encoding == "rgb8":
        return np.frombuffer(data, np.uint8).reshape(msg.height, msg.step)[:, :3 * msg.width].reshape(
            msg.height, msg.width, 3)
    if msg.encoding == "32FC1":
        dtype = ">f4" if msg.is_bigendian else "<f4"
        rows = np.frombuffer(data, np.uint8).reshape(msg.height, msg.step)[:, :4 * msg.width]
        return np.ascontiguousarray(rows).view(dtype).reshape(msg.height, msg.width).astype(np.float32)
    raise ValueError(f"{topic}: image encoding {msg.encoding!r}; CART reads rgb8 and 32FC1")


def pinhole(height: int, width: int, fovy_deg: float) -> tuple[float, float, float]:
    """(focal length in pixels, cx, cy) of a square-pixel camera with vertical field of view ``fovy_deg``."""
    f = 0.5 * height / math.tan(math.radians(fovy_deg) / 2)
    return f, 0.5 * width - 0.5, 0.5 * height - 0.5


def camera_info(height: int, width: int, fovy_deg: float, t_ns: int, frame: str) -> dict:
    f, cx, cy = pinhole(height, width, fovy_deg)
    return {"header": header(t_ns, frame), "height": height, "width": width, "distortion_model": "plumb_bob",
            "d": [0.0] * 5, "k": [f, 0.0, cx, 0.0, f, cy, 0.0, 0.0, 1.0],
            "r": [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            "p": [f, 0.0, cx, 0.0, 0.0, f, cy, 0.0, 0.0, 0.0, 1.0, 0.0], "binning_x": 0, "binning_y": 0,
            "roi": {"x_offset": 0, "y_offset": 0, "height": 0, "width": 0, "do_rectify": False}}


def joint_state(names: Sequence[str], position: np.ndarray, velocity: np.ndarray, effort: np.ndarray,
                t_ns: int, frame: str = "") -> dict:
    return {"header": header(t_ns, frame), "name": list(names), "position": [float(v) for v in position],
            "velocity": [float(v) for v in velocity], "effort": [float(v) for v in effort]}


def imu(orientation_wxyz: np.ndarray, angular_velocity: np.ndarray, linear_acceleration: np.ndarray,
        t_ns: int, frame: str) -> dict:
    return {"header": header(t_ns, frame), "orientation": _quat(orientation_wxyz),
            "orientation_covariance": [0.0] * 9, "angular_velocity": _vec(angular_velocity),
            "angular_velocity_covariance": [0.0] * 9, "linear_acceleration": _vec(linear_acceleration),
            "linear_acceleration_covariance": [0.0] * 9}


def odometry(position: np.ndarray, orientation_wxyz: np.ndarray, linear_base: np.ndarray, angular_base: np.ndarray,
             t_ns: int, frame: str, child: str) -> dict:
    """Base pose in ``frame`` and its twist in the base frame ``child``."""
    return {"header": header(t_ns, frame), "child_frame_id": child,
            "pose": {"pose": {"position": _vec(position), "orientation": _quat(orientation_wxyz)},
                     "covariance": [0.0] * 36},
            "twist": {"twist": {"linear": _vec(linear_base), "angular": _vec(angular_base)},
                      "covariance": [0.0] * 36}}


def twist_stamped(vx: float, vy: float, yaw_rate: float, t_ns: int, frame: str) -> dict:
    return {"header": header(t_ns, frame), "twist": {"linear": _vec((vx, vy, 0.0)), "angular": _vec((0, 0, yaw_rate))}}


def float64(value: float) -> dict:
    return {"data": float(value)}


def point_cloud_xyz(points: np.ndarray, t_ns: int, frame: str) -> dict:
    """An unordered cloud of (N, 3) points with float64 x, y, z fields (exact heights)."""
    pts = np.ascontiguousarray(points, dtype="<f8")
    fields = [{"name": n, "offset": 8 * i, "datatype": FLOAT64, "count": 1} for i, n in enumerate("xyz")]
    return {"header": header(t_ns, frame), "height": 1, "width": len(pts), "fields": fields, "is_bigendian": False,
            "point_step": 24, "row_step": 24 * len(pts), "data": pts.tobytes(), "is_dense": True}


def point_cloud_array(msg: Any, topic: str) -> np.ndarray:
    """(N, 3) float64 x, y, z of a PointCloud2 whose x, y, z fields are FLOAT32 or FLOAT64."""
    fields = {f.name: f for f in msg.fields}
    if not {"x", "y", "z"} <= set(fields):
        raise ValueError(f"{topic}: PointCloud2 without x, y, z fields (has {', '.join(fields) or 'none'})")
    n = int(msg.width) * int(msg.height)
    raw = np.frombuffer(bytes(msg.data), np.uint8).reshape(n, msg.point_step)
    out = np.empty((n, 3))
    for i, name in enumerate("xyz"):
        f = fields[name]
        if f.datatype not in (7, FLOAT64):
            raise ValueError(f"{topic}: field {name} has PointField datatype {f.datatype}; CART reads 7 or 8")
        width, kind = (4, "f4") if f.datatype == 7 else (8, "f8")
        order = ">" if msg.is_bigendian else "<"
        out[:, i] = np.ascontiguousarray(raw[:, f.offset:f.offset + width]).view(order + kind)[:, 0]
    return out


def transform(parent: str, child: str, translation: np.ndarray, rotation_wxyz: np.ndarray, t_ns: int) -> dict:
    return {"header": header(t_ns, parent), "child_frame_id": child,
            "transform": {"translation": _vec(translation), "rotation": _quat(rotation_wxyz)}}


def tf_message(transforms: list[dict]) -> dict:
    return {"transforms": transforms}


# -- CART's own ------------------------------------------------------------------------------
def foot_contacts(names: Sequence[str], in_contact: np.ndarray, force: np.ndarray, slip_speed: np.ndarray,
                  t_ns: int, frame: str) -> dict:
    return {"header": header(t_ns, frame), "name": list(names), "in_contact": [bool(v) for v in in_contact],
            "force": [float(v) for v in force], "slip_speed": [float(v) for v in slip_speed]}


def decision(method: str, chosen: int, alpha: float, dh: float, blind: bool, scores: np.ndarray | None,
             context: np.ndarray | None, candidates: np.ndarray, t_ns: int) -> dict:
    """``candidates`` (K, 2): each library sequence's first (alpha, dh)."""
    return {"header": header(t_ns, "base"), "method": method, "chosen": int(chosen), "alpha": float(alpha),
            "dh": float(dh), "blind": bool(blind),
            "scores": [] if scores is None else [float(v) for v in np.asarray(scores, np.float32)],
            "context": [] if context is None else [float(v) for v in np.asarray(context, np.float32)],
            "candidate_alpha": [float(v) for v in candidates[:, 0]],
            "candidate_dh": [float(v) for v in candidates[:, 1]]}


def decision_cost(cost: float, terms: dict[str, float], fell: bool, t_ns: int) -> dict:
    return {"header": header(t_ns, "base"), "cost": float(cost), "slip": float(terms.get("slip", math.nan)),
            "tracking": float(terms.get("tracking", math.nan)), "effort": float(terms.get("effort", math.nan)),
            "fell": bool(fell)}


def surface_class(visual: str, physical: str, t_ns: int) -> dict:
    return {"header": header(t_ns, "base"), "visual": str(visual), "physical": str(physical)}
