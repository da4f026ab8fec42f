"""Sharded, resumable, parallel generation of labelled-rollout datasets.

A dataset lives in a directory keyed by a hash of everything that determines its
content. Shard ``i`` holds ``data.shard_size`` samples from episodes seeded by
(data.seed, i, episode), so shards are independent: any number of workers, any order,
any interruption gives the same bytes. Shards appear atomically; a rerun keeps finished
ones. ``manifest.json`` (per-shard sha256) is written once every shard exists.
"""

from __future__ import annotations

import hashlib
import json
import multiprocessing as mp
import os
import queue as queue_module
import threading
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path

from omegaconf import DictConfig, OmegaConf, open_dict
from tqdm import tqdm

from cart.config.schema import DataConfig
from cart.config.validate import check_unit_interval, validate_labelling, warn
from cart.data.collect import Chooser, behaviour_chooser, episode_seeds, nominal_chooser, run_episode, run_fall_window
from cart.data.cost import validate_cost
from cart.data.shards import DatasetError, open_shard, sha256_file, write_shard
from cart.errors import ConfigError
from cart.sim.setup import check_controller_accepts
from cart.tss import SequenceLibrary, build_library

MANIFEST = "manifest.json"
CONFIG = "config.json"
_EPISODES_PER_SHARD = 10_000  # episode ids are shard * this + index: unique across shards
MAX_EMPTY_EPISODES = 5  # consecutive episodes without a sample: the config cannot yield any
MAX_EPISODES_WITHOUT_FALL = 200  # the same for fall-window data


def _container(node: DictConfig) -> dict:
    return OmegaConf.to_container(node, resolve=True)


# Options added after datasets existed: left out of the spec at their defaults, so datasets
# they do not change keep their hashes (as label_copies below).
_TERRAIN_DEFAULTS = {"tile_length_range": None, "paradox_rate": 0.0}
_TERRAIN_AWARE_KEYS = ("terrain_aware", "edge_margin", "knee_margin_fraction", "edge_tolerance", "step_clearance")
STAIRS_TILE_VERSION = 2  # the flight-landing-flight stairs tile (version 1 had a ridge between its flights)


def _terrain_spec(cfg: DictConfig) -> dict:
    terrain = _container(cfg.terrain)
    for key, default in _TERRAIN_DEFAULTS.items():
        if terrain.get(key, default) == default:
            terrain.pop(key, None)
    if "stairs" in terrain.get("kinds", ()):
        terrain["stairs_tile"] = STAIRS_TILE_VERSION
    return terrain


def _surfaces_spec(cfg: DictConfig) -> dict:
    """The surface classes the course uses (no other can change its bytes, so adding a class
    to the library moves no hash), with ``relief`` only where it is set."""
    pairs = [cfg.terrain.start_surface, *cfg.terrain.surfaces]
    surfaces = _container(cfg.surfaces)
    visual = {p.visual for p in pairs}
    physical = {p.physical for p in pairs}
    out = {"visual": {k: v for k, v in surfaces["visual"].items() if k in visual},
           "physical": {k: v for k, v in surfaces["physical"].items() if k in physical}}
    for values in out["physical"].values():
        if not values.get("relief"):
            values.pop("relief", None)
    return out


def _controller_spec(cfg: DictConfig) -> dict:
    controller = _container(cfg.controller)
    if "terrain_aware" in controller and not controller["terrain_aware"]:  # the blind trot, bit for bit
        for key in _TERRAIN_AWARE_KEYS:
            controller.pop(key, None)
    return controller


def cost_spec(cfg: DictConfig) -> dict:
    """The cost config, ``w_rate`` only where set (datasets and evaluations without it keep their hashes)."""
    cost = _container(cfg.cost)
    if not cost.get("w_rate"):
        cost.pop("w_rate", None)
    return cost


def dataset_spec(cfg: DictConfig, library: SequenceLibrary) -> dict:
    """Everything that determines a dataset's bytes (and nothing that does not, like workers)."""
    data: DataConfig = OmegaConf.to_object(cfg.data)
    keep = ("seed", "shard_size", "difficulty_range", "max_decisions", "warmup_decisions", "p_best")
    if data.label_copies > 1:  # only then: exact-label datasets keep the hashes they always had
        keep += ("label_copies", "label_noise_scale")
    if data.fall_window:  # as label_copies
        keep += ("fall_window",)
    return {
        "robot": _container(cfg.robot), "terrain": _terrain_spec(cfg), "surfaces": _surfaces_spec(cfg),
        "controller": _controller_spec(cfg), "physics": _container(cfg.physics), "task": _container(cfg.task),
        "tss": _container(cfg.tss), "library_hash": library.content_hash, "cost": cost_spec(cfg),
        "data": {k: v for k, v in asdict(data).items() if k in keep},
    }


def canonical_json(obj) -> bytes:
    return json.dumps(obj, sort_keys=True, separators=(",", ":")).encode()


def spec_hash(spec: dict) -> str:
    return hashlib.sha256(canonical_json(spec)).hexdigest()[:12]


def validate_data(cfg: DictConfig) -> DataConfig:
    validate_labelling(cfg)
    data: DataConfig = OmegaConf.to_object(cfg.data)
    checks = [("data.label_copies", 1 <= data.label_copies <= 32, "in [1, 32]"),
              ("data.label_noise_scale", data.label_noise_scale >= 0, ">= 0"),
              ("data.num_samples", data.num_samples >= 1, ">= 1"), ("data.shard_size", data.shard_size >= 1, ">= 1"),
              ("data.workers", data.workers >= 1, ">= 1"), ("data.max_decisions", data.max_decisions >= 1, ">= 1"),
              ("data.p_best", 0.0 <= data.p_best <= 1.0, "in [0, 1]"),
              ("data.fall_window", data.fall_window >= 0, ">= 0 (0: label every decision)"),
              ("data.curriculum_epochs", data.curriculum_epochs >= 0, ">= 0"),
              ("data.num_jobs", data.num_jobs >= 1, ">= 1"),
              ("data.job", 0 <= data.job < data.num_jobs, "in [0, data.num_jobs)")]
    for key, ok, allowed in checks:
        if not ok:
            raise ConfigError(f"{key}={OmegaConf.select(cfg, key)}: must be {allowed}")
    check_unit_interval("data.difficulty_range", data.difficulty_range)
    validate_cost(OmegaConf.to_object(cfg.cost))
    check_controller_accepts(cfg)
    return data


def dataset_dir(cfg: DictConfig, digest: str) -> Path:
    if cfg.data.dir:
        return Path(cfg.data.dir).expanduser()
    return Path(cfg.data.root).expanduser() / f"{cfg.robot.name}-{cfg.terrain.name}-{digest}"


def read_config_json(path: Path, key: str) -> dict:
    """A dataset's ``config.json``, validated as data: {"hash": str, "spec": dict}."""
    try:
        blob = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise ConfigError(f"{key}: {path} is corrupt ({type(err).__name__}); "
                          "choose another data.dir (or data.root); nothing was changed") from None
    if not isinstance(blob, dict) or not isinstance(blob.get("hash"), str) or not isinstance(blob.get("spec"), dict):
        raise ConfigError(f"{key}: {path} is not a CART dataset config (needs a 'hash' string and a 'spec' "
                          "mapping); nothing was changed")
    return blob


_OURS = {CONFIG + ".tmp", ".write_test"}  # what a concurrent job of this same dataset may have left


def prepare_dir(path: Path, spec: dict, digest: str, key: str) -> None:
    """Create the dataset directory, or check that the one there holds this dataset.

    A directory that is neither empty nor holds this project's ``config.json`` is refused
    untouched: its files are someone else's.
    """
    config = path / CONFIG
    if path.is_dir() and not config.exists() and any(p.name not in _OURS for p in path.iterdir()):
        raise ConfigError(f"{key}: {path} is not empty and holds no CART dataset ({CONFIG} missing); "
                          "choose an empty or new directory; nothing was changed")
    if config.exists():
        existing = read_config_json(config, key)["hash"]
        if existing != digest:
            raise ConfigError(
                f"{key}: {path} holds a dataset with config hash {existing}, but this config hashes to {digest}; "
                "choose another data.dir (or data.root); nothing was changed"
            )
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / ".write_test"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as err:
        raise ConfigError(f"{key}: cannot write dataset directory {path}: {err.strerror or err}") from err
    if config.exists():
        return
    tmp = config.with_name(CONFIG + ".tmp")
    tmp.write_text(json.dumps({"hash": digest, "spec": spec}, indent=2, sort_keys=True))
    os.replace(tmp, config)


def shard_path(directory: Path, shard: int) -> Path:
    return directory / f"shard_{shard:05d}.h5"


def checksum_path(shard: Path) -> Path:
    """The sidecar holding a shard's sha256, written before the shard is renamed into place."""
    return shard.with_name(shard.name + ".sha256")


def shard_is_complete(path: Path, expected: int) -> bool:
    if not path.exists():
        return False
    try:
        with open_shard(path) as f:
            return len(f["executed"]) == expected
    except DatasetError:
        return False


def verified_checksum(path: Path, expected: int, manifest: dict[str, str]) -> str | None:
    """The sha256 of a finished shard that verifies (against the manifest if it lists the
    shard, else against its sidecar); None if the shard must be (re)generated."""
    if not shard_is_complete(path, expected):
        return None
    want = manifest.get(path.name)
    if want is None:
        sidecar = checksum_path(path)
        want = sidecar.read_text().strip() if sidecar.is_file() else None
    actual = sha256_file(path)
    if want != actual:
        why = "has no recorded checksum" if want is None else "differs from its recorded checksum"
        warn(f"{path} {why}: regenerating it (a shard is never adopted unverified)")
        return None
    return actual


def recorded_checksums(directory: Path) -> dict[str, str]:
    """file name -> sha256 from an existing manifest (validated as data), else empty."""
    path = directory / MANIFEST
    if not path.exists():
        return {}
    try:
        manifest = json.loads(path.read_text())
        return {str(s["file"]): str(s["sha256"]) for s in manifest["shards"]}
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, KeyError, TypeError) as err:
        raise DatasetError(f"{path}: corrupt manifest ({type(err).__name__}); delete it to re-verify the shards "
                           "from their .sha256 sidecars") from None


# -- one shard ---------------------------------------------------------------------------
_progress = None  # a worker's queue for per-sample progress


def _init_worker(queue) -> None:
    global _progress
    _progress = queue
    os.environ["LP_NUM_THREADS"] = "1"  # software GL: one rendering thread per worker


def generate_shard(cfg: DictConfig, shard: int, directory: str, behaviour: Callable[[], Chooser] | None = None,
                   stream: int = 0) -> tuple[int, str]:
    """Generate shard ``shard`` and return (shard, sha256). ``behaviour`` builds the chooser of
    executed candidates in the worker (default: the labelled-best / random mix); ``stream``
    selects another set of courses (see :func:`episode_seeds`). With ``data.fall_window`` > 0
    only the decisions before the behaviour's falls are labelled (default behaviour: nominal)."""
    data: DataConfig = OmegaConf.to_object(cfg.data)
    path = shard_path(Path(directory), shard)
    library = build_library(OmegaConf.to_object(cfg.tss))
    if behaviour is not None:
        choose = behaviour()
    else:
        choose = nominal_chooser(library.nominal_index) if data.fall_window else behaviour_chooser(data.p_best)
    if data.fall_window:  # an episode that does not fall is normal there
        limit = MAX_EPISODES_WITHOUT_FALL
        why_empty = (f"data.fall_window={data.fall_window}: the behaviour fell in none of {limit} episodes in a row; "
                     "raise data.difficulty_range or data.max_decisions")
    else:
        limit = MAX_EMPTY_EPISODES
        why_empty = (f"data: no sample in {limit} episodes in a row: episodes end before the first decision; "
                     "check physics.timestep / data.warmup_decisions / difficulty range")
    samples: list[dict] = []
    episode, empty = 0, 0
    while len(samples) < data.shard_size:
        if episode >= _EPISODES_PER_SHARD:
            raise ConfigError(f"data: shard {shard} needs more than {_EPISODES_PER_SHARD} episodes for "
                              f"{data.shard_size} samples; lower data.shard_size or raise data.max_decisions")
        remaining = data.shard_size - len(samples)
        if data.fall_window:
            new = run_fall_window(cfg, library, lambda e=episode: episode_seeds(data, shard, e, stream),
                                  data.fall_window, remaining, choose)
        else:
            new = run_episode(cfg, library, episode_seeds(data, shard, episode, stream), remaining, choose).samples
        for s in new:
            s["episode"] = shard * _EPISODES_PER_SHARD + episode
        samples += new
        empty = 0 if new else empty + 1
        if empty >= limit:
            raise ConfigError(why_empty)
        if _progress is not None:
            _progress.put(len(new))
        episode += 1
    attrs = {"robot": cfg.robot.name, "terrain": cfg.terrain.name, "shard": shard,
             "library_hash": library.content_hash, "num_candidates": library.size}
    return shard, write_shard(path, samples, attrs, checksum_path(path))


def _run_shard(args) -> tuple[int, str]:
    return generate_shard(*args)


# -- the whole dataset -------------------------------------------------------------------
def write_manifest(directory: Path, digest: str, library: SequenceLibrary, data: DataConfig,
                   checksums: dict[int, str]) -> str:
    shards = [{"file": shard_path(directory, i).name, "samples": data.shard_size, "sha256": checksums[i]}
              for i in sorted(checksums)]
    manifest = {"config_hash": digest, "library_hash": library.content_hash, "num_candidates": library.size,
                "seq_len": library.seq_len, "samples": data.shard_size * len(shards), "shards": shards}
    blob = canonical_json(manifest)
    tmp = directory / (MANIFEST + ".tmp")
    tmp.write_bytes(blob)
    os.replace(tmp, directory / MANIFEST)
    return hashlib.sha256(blob).hexdigest()


def generate(cfg: DictConfig, progress: bool = True, behaviour: Callable[[], Chooser] | None = None,
             stream: int = 0, extra_spec: dict | None = None) -> dict:
    """Generate (or complete) the dataset of ``cfg``; the summary that the CLI prints.

    ``behaviour``, ``stream`` and ``extra_spec`` serve on-policy aggregation: a picklable
    factory of the executed-candidate chooser, the course stream, and what identifies that
    behaviour in the dataset's spec (and so in its hash).
    """
    data = validate_data(cfg)
    library = build_library(OmegaConf.to_object(cfg.tss))
    spec = {**dataset_spec(cfg, library), **(extra_spec or {})}
    digest = spec_hash(spec)
    directory = dataset_dir(cfg, digest)
    prepare_dir(directory, spec, digest, "data.dir" if cfg.data.dir else "data.root")
    num_shards = -(-data.num_samples // data.shard_size)
    mine = [i for i in range(num_shards) if i % data.num_jobs == data.job]
    recorded = recorded_checksums(directory)

    def verified(i: int) -> str | None:
        return verified_checksum(shard_path(directory, i), data.shard_size, recorded)

    checksums = {i: sha for i in mine if (sha := verified(i)) is not None}  # reused, not regenerated
    checksums.update(_run_shards(cfg, [i for i in mine if i not in checksums], directory, data, progress,
                                 behaviour, stream))
    # With several jobs, whichever finds every shard present (and verified) writes the manifest.
    for i in range(num_shards):
        if i not in checksums and (sha := verified(i)) is not None:
            checksums[i] = sha
    if len(checksums) < num_shards:
        return {"dir": str(directory), "samples": data.shard_size * len(checksums), "manifest_sha256": None,
                "pending_shards": num_shards - len(checksums)}
    manifest_sha = write_manifest(directory, digest, library, data, checksums)
    return {"dir": str(directory), "samples": data.shard_size * num_shards, "manifest_sha256": manifest_sha}


FALL_STREAM = 2_000  # fall-window courses: disjoint from the base dataset's (0) and the rounds' (1000 + r)
PROBE_STREAM = 3_000  # offline probe courses (cart.eval.offline_probe): no training data comes from them


def fall_window_data(cfg: DictConfig, window: int) -> dict:
    """``data.*`` values that make a dataset fall-window data on the courses ``falls.*`` names
    (the run's fall-window dataset, and aggregation rounds with ``aggregate.fall_window``)."""
    return {"fall_window": int(window), "difficulty_range": list(cfg.falls.difficulty_range),
            "max_decisions": int(cfg.falls.max_decisions)}


def fall_data_config(cfg: DictConfig) -> DictConfig:
    """The config of the run's fall-window dataset (``falls.*`` over ``data.*``): its own
    directory (``<data.dir>-falls`` where data.dir is set), course stream and hash."""
    run = cfg.copy()
    with open_dict(run):
        run.data.update(num_samples=int(cfg.falls.samples), dir=f"{cfg.data.dir}-falls" if cfg.data.dir else None,
                        **fall_window_data(cfg, cfg.falls.window))
    return run


def generate_fall_data(cfg: DictConfig, progress: bool = True) -> dict | None:
    """The fall-window dataset beside the base one (``falls.samples`` > 0), else None."""
    if not int(cfg.falls.samples):
        return None
    return generate(fall_data_config(cfg), progress, stream=FALL_STREAM, extra_spec={"course_stream": FALL_STREAM})


def _run_shards(cfg: DictConfig, shards: list[int], directory: Path, data: DataConfig, progress: bool,
                behaviour: Callable[[], Chooser] | None = None, stream: int = 0) -> dict[int, str]:
    checksums: dict[int, str] = {}
    if not shards:
        return checksums
    bar = tqdm(total=len(shards) * data.shard_size, unit="sample", desc="labelling", disable=not progress,
               smoothing=0.1)
    ctx = mp.get_context("spawn")
    queue = ctx.Queue() if data.workers > 1 else None
    if queue is None:
        _init_worker(_InlineProgress(bar))
        try:
            for i in shards:
                _, checksums[i] = generate_shard(cfg, i, str(directory), behaviour, stream)
        finally:
            _init_worker(None)
    else:
        stop = threading.Event()
        pump = threading.Thread(target=_pump, args=(queue, bar, stop), daemon=True)
        pump.start()
        with ctx.Pool(data.workers, initializer=_init_worker, initargs=(queue,)) as pool:
            tasks = [(cfg, i, str(directory), behaviour, stream) for i in shards]
            for i, sha in pool.imap_unordered(_run_shard, tasks):
                checksums[i] = sha
        stop.set()
        pump.join()
    bar.close()
    return checksums


class _InlineProgress:
    def __init__(self, bar: tqdm) -> None:
        self.bar = bar

    def put(self, n: int) -> None:
        self.bar.update(n)


def _pump(queue, bar: tqdm, stop: threading.Event) -> None:
    while not stop.is_set() or not queue.empty():
        try:
            bar.update(queue.get(timeout=0.2))
        except queue_module.Empty:
            continue
