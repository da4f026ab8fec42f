"""Shard files: HDF5 (h5py), one file per shard, written atomically.

Why HDF5: a single self-describing file per shard with per-dataset compression (gzip for
images), random access to one sample without reading the rest (lazy loading), and a
mature, well-kept library; with modification times off, the same samples give the same
bytes, so shard checksums make resumed and parallel runs comparable.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import h5py
import numpy as np

from cart.errors import ConfigError

ARRAYS = ("rgb", "depth", "height_scan", "proprio", "costs", "cost_terms", "fell", "executed", "step", "episode",
          "difficulty", "terrain_seed", "visual", "physical")
_COMPRESSED = {"rgb", "depth", "proprio"}
_DTYPES = {"executed": np.int16, "step": np.int16, "episode": np.int32, "difficulty": np.float32,
           "terrain_seed": np.int64, "visual": "S16", "physical": "S16"}


class DatasetError(ConfigError):
    """A shard or manifest is missing, truncated or corrupt; the message names the file."""


def sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def write_shard(path: Path, samples: list[dict], attrs: dict, sidecar: Path | None = None) -> str:
    """Write ``samples`` to ``path`` via a temporary file and an atomic rename; its sha256,
    also written to ``sidecar`` before the rename (so a shard in place always has one)."""
    tmp = path.with_name(path.name + ".tmp")
    with h5py.File(tmp, "w", track_order=False) as f:
        for key in ARRAYS:
            values = np.asarray([s[key] for s in samples], dtype=_DTYPES.get(key))
            kwargs = {"compression": "gzip", "compression_opts": 4, "chunks": (1, *values.shape[1:])} \
                if key in _COMPRESSED else {}
            f.create_dataset(key, data=values, track_times=False, **kwargs)
        for k, v in attrs.items():
            f.attrs[k] = v
    with open(tmp, "rb+") as fh:
        os.fsync(fh.fileno())
    digest = sha256_file(tmp)
    if sidecar is not None:
        side_tmp = sidecar.with_name(sidecar.name + ".tmp")
        side_tmp.write_text(digest + "\n")
        os.replace(side_tmp, sidecar)
    os.replace(tmp, path)
    return digest


def open_shard(path: Path) -> h5py.File:
    try:
        f = h5py.File(path, "r")
        missing = [k for k in ARRAYS if k not in f]
    except OSError as err:
        raise DatasetError(f"{path}: not a readable HDF5 shard (truncated or corrupt): {err}") from err
    if missing:
        f.close()
        raise DatasetError(f"{path}: shard lacks {missing}")
    return f
