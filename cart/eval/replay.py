"""The CART runtime over a recorded log: S_v, S_m, S_p rebuilt from messages at every
decision, scored by a trained model, with no simulator anywhere (this module imports
nothing of ``cart.sim`` or MuJoCo; ``tests/test_import_layers.py`` checks it).

Decisions fall every ``decision_dt`` on the log's clock, counted from one tick before its
first joint state (a live trial's clock starts there), from the first at which a camera
image exists. A log recorded by ``record=mcap`` holds the live run's decisions, so replay
can say how often it chose the same candidate.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from cart.config.observation_spec import scan_grid
from cart.logs import ros2_messages as ros
from cart.logs.log_observations import (
    Stream,
    base_pose,
    depth_points_world,
    proprio_rows,
    proprio_window,
    scan_from_cloud,
)
from cart.logs.log_observations import scan_from_depth as depth_scan
from cart.logs.mcap_log import LogError, read_messages
from cart.logs.topic_map import TopicMap
from cart.modules.cart_module import CARTModule
from cart.modules.observation_batch import observation_batch

SENSOR_ROLES = ("camera_rgb", "camera_depth", "joint_states", "imu", "odometry", "command", "body_height",
                "foot_contacts")


@dataclass
class ReplayDecision:
    t_ns: int
    chosen: int
    alpha: float
    dh: float
    blind: bool
    scores: np.ndarray  # [K] the model's ranking scores
    context: np.ndarray  # S_hat
    visual: str  # the log's surface classes at the decision ("" where it has none)
    physical: str
    live_chosen: int | None  # the live run's choice at the same time, when the log holds one
    live_scores: np.ndarray | None


@dataclass(frozen=True)
class ScanGeometry:
    grid: np.ndarray  # (N, 2) yaw-frame points
    spacing: float  # grid step (m), the reach of a depth point
    depth_max: float
    h0: float  # nominal standing height: the ground under the feet when the camera sees none

    @classmethod
    def from_config(cls, task, robot) -> ScanGeometry:
        """From a config's ``task`` (scan layout) and ``robot`` (camera range, h0) sections."""
        return cls(scan_grid(task.scan_rows, task.scan_cols, task.scan_length, task.scan_width, task.scan_behind),
                   spacing=float(task.scan_length) / max(int(task.scan_rows) - 1, 1),
                   depth_max=float(robot.camera.depth_max), h0=float(robot.h0))


def _camera_extrinsic(streams: dict[str, Stream], frame: str) -> tuple[np.ndarray, np.ndarray]:
    """The camera's optical frame in the base frame, from the first /tf_static that names it."""
    for msg in streams["tf_static"].messages:
        for tf in msg.transforms:
            if tf.child_frame_id == frame:
                t, q = tf.transform.translation, tf.transform.rotation
                return np.array([t.x, t.y, t.z]), ros.quat_to_matrix(ros.quat_wxyz(q))
    raise LogError(f"topics.tf_static: no transform to the camera frame {frame!r} (scan_from_depth needs it)")


def load_streams(log: Path, topics: TopicMap, scan_from_depth: bool) -> dict[str, Stream]:
    roles = list(SENSOR_ROLES) + (["camera_info", "tf_static"] if scan_from_depth else ["height_scan"])
    wanted = {r: topics.topic(r) for r in roles + ["decision", "surface"]}
    raw = read_messages(log, wanted, optional=("decision", "surface"))
    return {role: Stream.of(role, items) for role, items in raw.items()}


def replay(log: Path, model: CARTModule, topics: TopicMap, geometry: ScanGeometry, decision_dt: float,
           image_size: tuple[int, int], window: int, scan_from_depth: bool = False,
           margin: float | None = None) -> list[ReplayDecision]:
    """Every decision the model makes over ``log``."""
    streams = load_streams(log, topics, scan_from_depth)
    times, rows = proprio_rows(streams, topics.joint_names or None, topics.foot_names or None)
    if len(times) < 2:
        raise LogError(f"topics.joint_states: {topics.topic('joint_states')} has {len(times)} messages in {log}; "
                       "replay needs the control ticks")
    tick = int(np.median(np.diff(times)))
    tolerance = tick // 2
    extrinsic = _camera_extrinsic(streams, topics.camera_frame) if scan_from_depth else None
    live = {int(t): m for t, m in zip(streams["decision"].times, streams["decision"].messages, strict=True)}
    live_times = np.array(sorted(live), dtype=np.int64)
    step = int(round(decision_dt * 1e9))
    t0 = int(times[0]) - tick
    out: list[ReplayDecision] = []
    model = model.eval()
    for k in range(1, int((times[-1] + tolerance - t0) // step) + 1):
        t = t0 + k * step
        rgb_msg, depth_msg = streams["camera_rgb"].latest(t, tolerance), streams["camera_depth"].latest(t, tolerance)
        odom = streams["odometry"].latest(t, tolerance)
        if rgb_msg is None or depth_msg is None or odom is None:
            continue
        rgb = ros.image_array(rgb_msg, topics.topic("camera_rgb"))
        depth = ros.image_array(depth_msg, topics.topic("camera_depth"))
        if rgb.shape[:2] != tuple(image_size) or depth.shape != tuple(image_size):
            raise LogError(f"topics.camera_rgb: images are {rgb.shape[0]}x{rgb.shape[1]} (depth "
                           f"{depth.shape[0]}x{depth.shape[1]}); the model was trained on "
                           f"{image_size[0]}x{image_size[1]}")
        position, rotation = base_pose(odom)
        if scan_from_depth:
            info = streams["camera_info"].latest(t, tolerance)
            cam_t, cam_r = extrinsic
            points = depth_points_world(depth, list(info.k), position + rotation @ cam_t, rotation @ cam_r,
                                        geometry.depth_max)
            scan, _ = depth_scan(points, position, rotation, geometry.grid, geometry.spacing,
                                      position[2] - geometry.h0)
        else:
            cloud = streams["height_scan"].latest(t, tolerance)
            scan = scan_from_cloud(ros.point_cloud_array(cloud, topics.topic("height_scan")), position, rotation,
                                   geometry.grid)
        j = int(np.searchsorted(live_times, t - tolerance)) if len(live_times) else 0
        live_msg = live[int(live_times[j])] if j < len(live_times) and abs(live_times[j] - t) <= tolerance else None
        blind = bool(live_msg.blind) if live_msg is not None else False
        obs = {"rgb": np.ascontiguousarray(rgb.transpose(2, 0, 1)), "depth": depth.astype(np.float16),
               "height_scan": scan, "proprio": proprio_window(times, rows, t, window, tolerance)}
        with torch.no_grad():
            batch = {key: v.to(model.device) for key, v in observation_batch(obs).items()}
            context = model.context(batch, mask_exteroception=blind)
            chosen, outputs = model.choose(context, margin)
        c = int(chosen[0])
        alpha, dh = model.sequences[c, 0].tolist()
        surface = streams["surface"].latest(t, tolerance)
        own = live_msg is not None and len(live_msg.context) > 0  # only a CART policy records its context
        out.append(ReplayDecision(
            t_ns=t, chosen=c, alpha=float(alpha), dh=float(dh), blind=blind,
            scores=outputs["score"][0].cpu().numpy(), context=context[0].cpu().numpy(),
            visual="" if surface is None else str(surface.visual), physical="" if surface is None else
            str(surface.physical), live_chosen=int(live_msg.chosen) if own else None,
            live_scores=np.asarray(live_msg.scores, dtype=np.float32) if own else None))
    return out


def matches_live(decisions: list[ReplayDecision]) -> tuple[float | None, float | None]:
    """(share of the live run's decisions replay chose the same for, largest score difference)."""
    paired = [d for d in decisions if d.live_chosen is not None]
    if not paired:
        return None, None
    same = float(np.mean([d.chosen == d.live_chosen for d in paired]))
    diff = max(float(np.max(np.abs(d.scores - d.live_scores))) for d in paired if len(d.live_scores) == len(d.scores))
    return same, diff
