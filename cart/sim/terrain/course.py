"""A terrain course: a row of heightfield tiles along +x with independent look and feel.

The course keeps the exact height raster it was built from (one global grid; tiles
share their edge columns) and the (visual class, physical class) of every tile, so
observations and labels read the ground truth rather than probing the physics.

Two rasters where they differ: ``heights`` is the ground as it looks (what the camera
renders and the height scan reads), ``ground`` the ground the feet touch. They differ only
on tiles whose physical class has hidden relief (stones under a smooth look, e.g. grass
over rubble); a tile that looks like its own class shows its relief.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import mujoco
import numpy as np

from cart.config.schema import PhysicalClass, SurfaceLibrary, SurfacePair, TerrainConfig
from cart.errors import ConfigError
from cart.sim.instrumentation import TERRAIN_CONTACT
from cart.sim.terrain.generators import GENERATORS

_HFIELD_BASE = 0.2  # solid depth below each tile's lowest point (m)
ORDERS = ("cycle", "random", "shuffle")
_RELIEF_STREAM = 0x5E11EF  # relief draws from a stream of its own: courses without it keep their rasters
MAX_RELIEF = 0.2  # m
HIDDEN_GROUP = 3  # geom group cameras do not render (MuJoCo shows groups 0-2 by default)


def _interp(h: np.ndarray, x_origin: float, y_origin: float, res: float,
            x: np.ndarray | float, y: np.ndarray | float) -> np.ndarray:
    """Bilinear interpolation of raster ``h`` (vectorised); outside it, the edge value."""
    gx = (np.asarray(x, dtype=float) - x_origin) / res
    gy = (np.asarray(y, dtype=float) - y_origin) / res
    ny, nx = h.shape
    gx = np.clip(gx, 0.0, nx - 1.000001)
    gy = np.clip(gy, 0.0, ny - 1.000001)
    ix, iy = gx.astype(int), gy.astype(int)
    tx, ty = gx - ix, gy - iy
    top = h[iy, ix] * (1 - tx) + h[iy, ix + 1] * tx
    bottom = h[iy + 1, ix] * (1 - tx) + h[iy + 1, ix + 1] * tx
    return top * (1 - ty) + bottom * ty


def _interp_point(h: np.ndarray, x_origin: float, y_origin: float, res: float, x: float, y: float) -> float:
    """:func:`_interp` for one point in plain Python: ~5x faster in per-tick loops."""
    ny, nx = h.shape
    gx = min(max((x - x_origin) / res, 0.0), nx - 1.000001)
    gy = min(max((y - y_origin) / res, 0.0), ny - 1.000001)
    ix, iy = int(gx), int(gy)
    tx, ty = gx - ix, gy - iy
    row0, row1 = h[iy], h[iy + 1]
    top = float(row0[ix]) * (1 - tx) + float(row0[ix + 1]) * tx
    bottom = float(row1[ix]) * (1 - tx) + float(row1[ix + 1]) * tx
    return top * (1 - ty) + bottom * ty


@dataclass(frozen=True)
class Tile:
    kind: str
    x0: float
    x1: float
    col0: int  # first raster column (inclusive)
    col1: int  # last raster column (inclusive, shared with the next tile)
    visual: str
    physical: str


@dataclass
class TerrainCourse:
    heights: np.ndarray  # (ny, nx) metres, as the ground looks; column j at x = x_origin + j * resolution
    resolution: float
    x_origin: float
    y_origin: float
    tiles: list[Tile]
    difficulty: float
    seed: int
    ground: np.ndarray | None = None  # the ground feet touch; ``heights`` itself unless relief is hidden

    def __post_init__(self) -> None:
        if self.ground is None:
            self.ground = self.heights

    @property
    def length(self) -> float:
        return (self.heights.shape[1] - 1) * self.resolution

    @property
    def start_x(self) -> float:
        """Where the robot starts: the middle of the flat start tile."""
        return 0.5 * (self.tiles[0].x0 + self.tiles[0].x1)

    @property
    def goal_x(self) -> float:
        """The finish line: the start of the flat finish tile."""
        return self.tiles[-1].x0

    @property
    def half_width(self) -> float:
        return 0.5 * (self.heights.shape[0] - 1) * self.resolution

    def height_at(self, x: np.ndarray | float, y: np.ndarray | float) -> np.ndarray:
        """Height of the ground as it looks (bilinear; outside the raster, the edge value)."""
        return _interp(self.heights, self.x_origin, self.y_origin, self.resolution, x, y)

    def height_at_point(self, x: float, y: float) -> float:
        """:meth:`height_at` for one point in plain Python."""
        return _interp_point(self.heights, self.x_origin, self.y_origin, self.resolution, x, y)

    def ground_at(self, x: np.ndarray | float, y: np.ndarray | float) -> np.ndarray:
        """Height of the ground the feet touch (physics truth: falls are judged on it)."""
        return _interp(self.ground, self.x_origin, self.y_origin, self.resolution, x, y)

    def ground_at_point(self, x: float, y: float) -> float:
        return _interp_point(self.ground, self.x_origin, self.y_origin, self.resolution, x, y)

    def tile_index(self, x: float) -> int:
        for i, tile in enumerate(self.tiles):
            if x < tile.x1:
                return i
        return len(self.tiles) - 1

    def surface_at(self, x: float, y: float = 0.0) -> tuple[str, str]:
        """(visual class, physical class) of the ground at (x, y)."""
        tile = self.tiles[self.tile_index(x)]
        return tile.visual, tile.physical


def _picker(items: list, order: str, rng: np.random.Generator):
    """Item for tile i: ``cycle`` in list order, ``random`` independently per tile, ``shuffle``
    each pass through the list in a fresh random order (every item equally often, in an order
    that varies with the seed)."""
    deck: list = []

    def pick(i: int):
        if order == "cycle":
            return items[i % len(items)]
        if order == "random":
            return items[int(rng.integers(len(items)))]
        if not deck:
            deck.extend(items[j] for j in rng.permutation(len(items)))
        return deck.pop(0)

    return pick


def _disguise(surface: SurfacePair, surfaces: list[SurfacePair], rng: np.random.Generator) -> SurfacePair:
    """The same feel under another look drawn from the course's surfaces (a paradox tile)."""
    looks = sorted({s.visual for s in surfaces} - {surface.visual})
    return SurfacePair(looks[int(rng.integers(len(looks)))], surface.physical) if looks else surface


def build_course(cfg: TerrainConfig, difficulty: float, seed: int,
                 library: SurfaceLibrary | None = None) -> TerrainCourse:
    """Generate the course raster and tile classes from a seed and a difficulty; with the
    surface library, also the hidden relief of physical classes that have it."""
    for kind in cfg.kinds:
        if kind not in GENERATORS:
            raise ConfigError(f"terrain.kinds: unknown tile kind {kind!r}; allowed: {sorted(GENERATORS)}")
    if cfg.order not in ORDERS:
        raise ConfigError(f"terrain.order: {cfg.order!r}; allowed: {', '.join(ORDERS)}")
    rng = np.random.default_rng(seed)
    res = cfg.resolution
    ny = int(round(cfg.width / res)) + 1
    plan: list[tuple[str, float, SurfacePair]] = [("flat", cfg.start_length, cfg.start_surface)]
    surfaces = list(cfg.surfaces) or [cfg.start_surface]
    pick_kind, pick_surface = _picker(list(cfg.kinds), cfg.order, rng), _picker(surfaces, cfg.order, rng)
    for i in range(cfg.num_tiles):
        kind, surface = pick_kind(i), pick_surface(i)
        # Extra draws only when the options are on, so existing courses keep their rasters.
        length = float(rng.uniform(*cfg.tile_length_range)) if cfg.tile_length_range else cfg.tile_length
        if cfg.paradox_rate > 0 and rng.random() < cfg.paradox_rate:
            surface = _disguise(surface, surfaces, rng)
        plan.append((kind, length, surface))
    plan.append(("flat", cfg.finish_length, cfg.start_surface))

    columns: list[np.ndarray] = []
    tiles: list[Tile] = []
    level, col = 0.0, 0
    for kind, length, surface in plan:
        nx = int(round(length / res)) + 1
        tile_heights = level + GENERATORS[kind](rng, ny, nx, res, difficulty, cfg.ranges)
        level = float(tile_heights[:, -1].mean())
        columns.append(tile_heights if not columns else tile_heights[:, 1:])
        x0 = col * res
        tiles.append(Tile(kind, x0, x0 + (nx - 1) * res, col, col + nx - 1, surface.visual, surface.physical))
        col += nx - 1
    heights = np.concatenate(columns, axis=1)
    ground = heights
    if library is not None:
        heights, ground = _with_relief(heights, tiles, cfg, library, seed)
    return TerrainCourse(heights, res, 0.0, -cfg.width / 2, tiles, difficulty, seed, ground)


def _physical_class(library: SurfaceLibrary, name: str) -> PhysicalClass:
    phys = library.physical.get(name)
    if phys is None:
        raise ConfigError(f"terrain.surfaces: unknown physical class {name!r}; allowed: {sorted(library.physical)}")
    return phys


def _relief(surfaces: SurfaceLibrary, physical: str) -> float:
    phys = _physical_class(surfaces, physical)
    if not 0.0 <= phys.relief <= MAX_RELIEF:
        raise ConfigError(f"surfaces.physical.{physical}.relief={phys.relief}: must be in [0, {MAX_RELIEF}] (m)")
    return phys.relief


def _with_relief(heights: np.ndarray, tiles: list[Tile], cfg: TerrainConfig, surfaces: SurfaceLibrary,
                 seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(seen, touched) rasters with bumps of +-relief (the rough tile's shape, fading at the
    tile's edges) on tiles whose physical class has relief: in the touched ground always, in
    the seen one only where the tile looks like its own class. Where nothing is hidden both
    are one array (``heights`` itself when no class has relief)."""
    amplitudes = [_relief(surfaces, t.physical) for t in tiles]
    if not any(amplitudes):
        return heights, heights
    rng = np.random.default_rng([seed, _RELIEF_STREAM])
    seen, touched = heights.copy(), heights.copy()
    for tile, amp in zip(tiles, amplitudes, strict=True):
        if amp == 0:
            continue
        ny, nx = heights.shape[0], tile.col1 - tile.col0 + 1
        bumps = GENERATORS["rough"](rng, ny, nx, cfg.resolution, 0.0, replace(cfg.ranges, rough_amplitude=[amp, amp]))
        touched[:, tile.col0:tile.col1 + 1] += bumps
        if tile.visual == tile.physical:
            seen[:, tile.col0:tile.col1 + 1] += bumps
    return seen, (seen if np.array_equal(seen, touched) else touched)


def add_course_to_spec(spec: mujoco.MjSpec, course: TerrainCourse, library: SurfaceLibrary) -> None:
    """One heightfield geom per tile, with its visual class's material and physical contact.
    A tile with hidden relief gets two: the touched ground (named ``tile<i>``, in a geom group
    cameras do not render) and the look (``tile<i>_look``, rendered, never in contact)."""
    for name in sorted({t.visual for t in course.tiles}):  # sorted: material ids the same in every process
        _add_visual_class(spec, name, library)
    for i, tile in enumerate(course.tiles):
        phys = _physical_class(library, tile.physical)
        cols = slice(tile.col0, tile.col1 + 1)
        seen, touched = course.heights[:, cols], course.ground[:, cols]
        contact = {"priority": 1, "condim": 3, "friction": [phys.friction, 0.005, 0.0001],
                   "solref": list(phys.solref), "solimp": list(phys.solimp), **TERRAIN_CONTACT}
        if np.array_equal(seen, touched):
            _add_tile_geom(spec, course, tile, f"tile{i}", seen, material=f"visual_{tile.visual}", **contact)
        else:
            _add_tile_geom(spec, course, tile, f"tile{i}", touched, group=HIDDEN_GROUP, **contact)
            _add_tile_geom(spec, course, tile, f"tile{i}_look", seen, material=f"visual_{tile.visual}",
                           contype=0, conaffinity=0)


def _add_tile_geom(spec: mujoco.MjSpec, course: TerrainCourse, tile: Tile, name: str, data: np.ndarray,
                   **geom) -> None:
    lo, hi = float(data.min()), float(data.max())
    span = max(hi - lo, 1e-4)
    nrow, ncol = data.shape
    half_y = course.half_width
    hfield = spec.add_hfield(name=name, nrow=nrow, ncol=ncol,
                             size=[(tile.x1 - tile.x0) / 2, half_y, span, _HFIELD_BASE])
    # MuJoCo's hfield rows run along +y from -size[1]; heights are rescaled to [0, 1].
    hfield.userdata = ((data - lo) / span).astype(np.float32).ravel().tolist()
    spec.worldbody.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_HFIELD, hfieldname=name,
                            pos=[(tile.x0 + tile.x1) / 2, course.y_origin + half_y, lo], **geom)


def _add_visual_class(spec: mujoco.MjSpec, name: str, library: SurfaceLibrary) -> None:
    vis = library.visual.get(name)
    if vis is None:
        raise ConfigError(f"terrain.surfaces: unknown visual class {name!r}; allowed: {sorted(library.visual)}")
    spec.add_texture(
        name=f"tex_{name}", type=mujoco.mjtTexture.mjTEXTURE_2D, builtin=mujoco.mjtBuiltin.mjBUILTIN_FLAT,
        mark=mujoco.mjtMark.mjMARK_RANDOM, random=vis.speck_density, rgb1=list(vis.rgb),
        markrgb=list(vis.speck_rgb), width=128, height=128,
    )
    mat = spec.add_material(name=f"visual_{name}", texrepeat=[vis.texrepeat, vis.texrepeat],
                            reflectance=vis.reflectance)
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = f"tex_{name}"
