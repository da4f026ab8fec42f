"""A trial as a Rerun recording (``.rrd``, saved to a file; no viewer is spawned).

Entities (timeline ``sim_time``): ``world/terrain`` (the height raster, coloured by each
tile's look), ``world/tiles`` (one outline per tile, coloured by its feel and labelled
"visual/physical"), ``world/robot`` (base pose), ``world/trajectory``,
``world/robot/feet`` (red in stance), ``world/scan`` (the height scan's ground points),
``world/robot/camera`` (pinhole with the RGB image), ``camera/depth``, ``decision/scores`` (the
K candidate scores), ``decision/chosen`` (the chosen candidate's bar alone),
``decision/log`` (text), and time series under ``plots/``: commands, angular rates,
foot slip and each decision's cost terms.
"""

from __future__ import annotations

import zlib
from pathlib import Path

import numpy as np

from cart.logs.ros2_messages import quat_to_matrix
from cart.logs.trial_log import DecisionState, StaticInfo, TickState

# how each physical class is drawn; others get a colour from their name
PHYSICAL_RGB = {"concrete": (150, 150, 150), "gravel": (120, 110, 100), "grass": (60, 170, 60),
                "mulch": (140, 80, 40), "mud": (110, 70, 30), "snow": (120, 170, 255)}
MAX_TERRAIN_VERTICES = 40_000


def class_colour(name: str, table: dict[str, tuple]) -> tuple[int, int, int]:
    if name in table:
        return tuple(int(c) for c in table[name])
    h = zlib.crc32(name.encode())
    return (h & 0xFF, (h >> 8) & 0xFF, (h >> 16) & 0xFF)


def terrain_mesh(info: StaticInfo) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vertices (N, 3), triangles (M, 3) and vertex colours (N, 3) of the height raster,
    thinned to at most MAX_TERRAIN_VERTICES vertices."""
    heights = info.terrain_heights
    x0, y0, res = info.terrain_origin
    ny, nx = heights.shape
    stride = max(1, int(np.ceil(np.sqrt(nx * ny / MAX_TERRAIN_VERTICES))))
    rows, cols = np.arange(0, ny, stride), np.arange(0, nx, stride)
    z = heights[np.ix_(rows, cols)]
    gx, gy = np.meshgrid(x0 + cols * res, y0 + rows * res)
    verts = np.stack([gx.ravel(), gy.ravel(), z.ravel()], axis=1)
    r, c = len(rows), len(cols)
    idx = np.arange(r * c).reshape(r, c)
    a, b, d, e = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel()
    tris = np.concatenate([np.stack([a, b, e], 1), np.stack([a, e, d], 1)])
    visual_rgb = {k: tuple(255 * np.asarray(v)) for k, v in info.visual_rgb.items()}
    colours = np.zeros((len(verts), 3), dtype=np.uint8)
    for x_lo, x_hi, visual, _ in info.tiles:
        inside = (verts[:, 0] >= x_lo - 1e-9) & (verts[:, 0] <= x_hi + 1e-9)
        colours[inside] = class_colour(visual, visual_rgb)
    shade = np.clip(0.75 + 2.0 * (verts[:, 2] - z.mean()), 0.45, 1.25)  # darker low, lighter high
    return verts, tris, np.clip(colours * shade[:, None], 0, 255).astype(np.uint8)


def blueprint(start: tuple[float, float, float]):
    """The layout a recording opens with: the 3D world following the robot, the camera, the
    candidate scores and the chosen one, the decision log, angular rates and commands."""
    import rerun.blueprint as rrb

    x, y, z = start
    eye = rrb.EyeControls3D(kind=rrb.components.Eye3DKind.Orbital, tracking_entity="world/robot",
                            position=[x - 1.3, y - 1.7, z + 0.8], look_target=[x, y, z - 0.3])
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(rrb.Spatial3DView(name="world", origin="world", eye_controls=eye),
                         rrb.Horizontal(rrb.TimeSeriesView(name="angular rates", origin="plots/angular_rate"),
                                        rrb.TimeSeriesView(name="commands", origin="plots/command")),
                         row_shares=[3, 1]),
            rrb.Vertical(rrb.Horizontal(rrb.Spatial2DView(name="trunk camera", origin="world/robot/camera"),
                                        rrb.Spatial2DView(name="depth", origin="camera")),
                         rrb.BarChartView(name="candidate scores", origin="decision/scores"),
                         rrb.BarChartView(name="chosen candidate", origin="decision/chosen"),
                         rrb.TextLogView(name="decisions", origin="decision/log")),
            column_shares=[2, 1]),
        rrb.TimePanel(state="collapsed", play_state="following"),
        collapse_panels=True)


class RerunTrialSink:
    def __init__(self, path: Path, name: str = "cart") -> None:
        import rerun as rr

        self.rr = rr
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._partial = self.path.with_name(self.path.name + ".partial")
        self.rec = rr.RecordingStream("cart", recording_id=name)
        self.rec.save(self._partial)
        self._info: StaticInfo | None = None
        self._path: list[np.ndarray] = []
        self._ticks: list[TickState] = []

    def _time(self, t_ns: int) -> None:
        self.rec.set_time("sim_time", duration=t_ns * 1e-9)

    def start(self, info: StaticInfo, t_ns: int) -> None:
        rr, rec = self.rr, self.rec
        self._info = info
        rec.send_blueprint(blueprint(tuple(float(v) for v in info.start_position)))
        rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        if info.terrain_heights is not None:
            verts, tris, colours = terrain_mesh(info)
            rec.log("world/terrain", rr.Mesh3D(vertex_positions=verts, triangle_indices=tris, vertex_colors=colours),
                    static=True)
            top = float(info.terrain_heights.max()) + 0.01
            half_w = 0.5 * (info.terrain_heights.shape[0] - 1) * info.terrain_origin[2]
            centres = [[0.5 * (a + b), 0.0, top] for a, b, _, _ in info.tiles]
            sizes = [[b - a, 2 * half_w, 0.0] for a, b, _, _ in info.tiles]
            rec.log("world/tiles", rr.Boxes3D(centers=centres, sizes=sizes,
                                              colors=[class_colour(p, PHYSICAL_RGB) for _, _, _, p in info.tiles],
                                              labels=[f"{v}/{p}" for _, _, v, p in info.tiles]), static=True)
        h, w = info.image_size
        f = 0.5 * h / np.tan(np.radians(info.fovy_deg) / 2)
        rec.log("world/robot/camera", rr.Transform3D(translation=info.camera_translation,
                                                     mat3x3=info.camera_rotation), static=True)
        rec.log("world/robot/camera", rr.Pinhole(focal_length=float(f), width=w, height=h,
                                                 camera_xyz=rr.ViewCoordinates.RDF), static=True)
        rec.log("world/robot/body", rr.Boxes3D(half_sizes=[[0.3, 0.12, 0.08]], colors=[(200, 120, 40)]), static=True)

    def tick(self, s: TickState) -> None:
        """Buffered: per-tick rows go out as columns at the next decision (one call per entity,
        not one per tick, keeps recording cheap)."""
        self._ticks.append(s)
        self._path.append(np.asarray(s.base_position, dtype=np.float64).copy())

    def _flush_ticks(self) -> None:
        if not self._ticks:
            return
        rr, rec, ticks = self.rr, self.rec, self._ticks
        self._ticks = []
        index = [rr.TimeColumn("sim_time", duration=np.array([s.t_ns for s in ticks]) * 1e-9)]
        rots = np.stack([quat_to_matrix(np.asarray(s.base_orientation, dtype=np.float64)) for s in ticks])
        pos = np.stack([s.base_position for s in ticks])
        rec.send_columns("world/robot", index, rr.Transform3D.columns(translation=pos, mat3x3=rots))
        feet = np.concatenate([(s.foot_positions - s.base_position) @ r for s, r in zip(ticks, rots, strict=True)])
        colours = np.array([(230, 40, 40) if c else (60, 60, 220) for s in ticks for c in s.foot_contact], np.uint8)
        rec.send_columns("world/robot/feet", index, rr.Points3D.columns(positions=feet, colors=colours).partition(
            [len(s.foot_contact) for s in ticks]))
        series = {"plots/command/vx": [s.command[0] for s in ticks],
                  "plots/command/body_height": [s.command[3] for s in ticks],
                  "plots/command/alpha": [s.alpha for s in ticks], "plots/command/dh": [s.dh for s in ticks],
                  "plots/foot_slip": [float(np.sum(s.foot_slip)) for s in ticks]}
        for i, axis in enumerate(("roll", "pitch", "yaw")):
            series[f"plots/angular_rate/{axis}"] = [s.base_angular[i] for s in ticks]
        for name, values in series.items():
            rec.send_columns(name, index, rr.Scalars.columns(scalars=np.asarray(values, dtype=np.float64)))

    def decision(self, s: DecisionState) -> None:
        rr, rec = self.rr, self.rec
        self._flush_ticks()
        self._time(s.t_ns)
        if self._path:
            rec.log("world/trajectory", rr.LineStrips3D([np.array(self._path)], colors=[(250, 200, 0)]))
        rec.log("world/scan", rr.Points3D(s.scan_points, radii=0.015, colors=[(255, 0, 255)]))
        rec.log("world/robot/camera/rgb", rr.Image(s.rgb))
        rec.log("camera/depth", rr.DepthImage(s.depth, meter=1.0))  # 2D only: not back-projected into the world
        if s.scores is not None:
            scores = np.asarray(s.scores, dtype=np.float64)
            rec.log("decision/scores", rr.BarChart(scores))
            chosen = np.zeros_like(scores)
            if 0 <= s.chosen < len(scores):
                chosen[s.chosen] = scores[s.chosen]
            rec.log("decision/chosen", rr.BarChart(chosen, color=(230, 40, 40)))
        rec.log("decision/log", rr.TextLog(f"{s.method}: candidate {s.chosen} (alpha {s.alpha:.2f}, dh {s.dh:+.3f})"
                                           f"{' blind' if s.blind else ''} on {s.visual}/{s.physical}"))

    def cost(self, t_ns: int, cost: float, terms: dict[str, float], fell: bool) -> None:
        self._time(t_ns)
        for name, value in (("cost", cost), *terms.items()):
            self.rec.log(f"plots/decision_cost/{name}", self.rr.Scalars([float(value)]))

    def close(self) -> Path:
        self._flush_ticks()
        self.rec.flush()
        self.rec.disconnect()
        self._partial.replace(self.path)
        return self.path

