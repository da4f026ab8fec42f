"""Reading labelled-rollout datasets: a lazy torch Dataset and a LightningDataModule.

Shards are verified against the manifest (size and sha256) before use, so a truncated
or corrupt shard is named instead of failing mid-epoch. Train and validation are split
by episode: consecutive decisions of one episode are near-duplicates, and letting them
straddle the split would leak.
"""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import lightning as L
import numpy as np
import torch
from torch.utils.data import DataLoader, Dataset, Subset

from cart.data.generation import MANIFEST
from cart.data.shards import DatasetError, open_shard, sha256_file


def load_manifest(directory: Path, verify: bool = True) -> dict:
    path = Path(directory) / MANIFEST
    if not path.exists():
        raise DatasetError(f"{path}: no manifest; the dataset is incomplete (rerun python -m cart.generate)")
    try:
        manifest = json.loads(path.read_text())
        shards = manifest["shards"]
        if not all(isinstance(s["file"], str) and isinstance(s["sha256"], str) and "/" not in s["file"]
                   for s in shards):
            raise TypeError("shard entries need a plain file name and a sha256 string")
    except (UnicodeDecodeError, json.JSONDecodeError, KeyError, TypeError) as err:
        raise DatasetError(f"{path}: corrupt manifest ({type(err).__name__}: {err})") from None
    if verify:
        for shard in manifest["shards"]:
            file = Path(directory) / shard["file"]
            if not file.exists():
                raise DatasetError(f"{file}: shard listed in the manifest is missing")
            if sha256_file(file) != shard["sha256"]:
                raise DatasetError(f"{file}: checksum differs from the manifest (truncated or corrupt shard)")
    return manifest


_EPISODE_SPAN = 1 << 40  # > any episode id of one directory (shard * 10_000 + episode)


class LabelledRollouts(Dataset):
    """Samples (shard, row) of one dataset; shard files open lazily in each process."""

    def __init__(self, directory: Path, rows: list[tuple[str, int]], vocab: dict[str, list[str]],
                 cache: bool = True) -> None:
        self.directory = Path(directory)
        self.rows = rows
        self.vocab = vocab
        self._index = {k: {name: i for i, name in enumerate(v)} for k, v in vocab.items()}
        self._files: dict[str, h5py.File] = {}
        # Decoded samples are kept after the first epoch: decompressing images dominated
        # epoch time, and a CPU-scale dataset (tens of MB) fits in memory.
        self._cache: dict[int, dict[str, torch.Tensor]] | None = {} if cache else None

    def __len__(self) -> int:
        return len(self.rows)

    def _file(self, name: str) -> h5py.File:
        if name not in self._files:
            self._files[name] = open_shard(self.directory / name)
        return self._files[name]

    def __getitem__(self, i: int) -> dict[str, torch.Tensor]:
        if self._cache is not None and i in self._cache:
            return self._cache[i]
        sample = self._read(i)
        if self._cache is not None:
            self._cache[i] = sample
        return sample

    def _read(self, i: int) -> dict[str, torch.Tensor]:
        name, row = self.rows[i]
        try:
            return self._decode(self._file(name), row)
        except DatasetError:
            raise
        except (OSError, ValueError, KeyError, RuntimeError) as err:  # h5py: a damaged chunk, a bad filter
            raise DatasetError(f"{self.directory / name}: sample {row} cannot be read (corrupt shard: "
                               f"{type(err).__name__}); regenerate it with python -m cart.generate") from None

    def _decode(self, f: h5py.File, row: int) -> dict[str, torch.Tensor]:
        rgb = torch.from_numpy(f["rgb"][row].astype(np.float32) / 255.0)
        depth = torch.from_numpy(f["depth"][row].astype(np.float32))[None]
        return {
            "rgbd": torch.cat([rgb, depth], dim=0),
            "height_scan": torch.from_numpy(f["height_scan"][row]),
            "proprio": torch.from_numpy(f["proprio"][row]),
            "costs": torch.from_numpy(f["costs"][row]),
            "cost_terms": torch.from_numpy(f["cost_terms"][row]),
            "fell": torch.from_numpy(f["fell"][row]),
            "executed": torch.tensor(int(f["executed"][row])),
            "visual": torch.tensor(self._index["visual"][f["visual"][row].decode()]),
            "physical": torch.tensor(self._index["physical"][f["physical"][row].decode()]),
            "episode": torch.tensor(int(f["episode"][row])),
        }

    def __getstate__(self) -> dict:  # open files do not cross process boundaries
        state = self.__dict__.copy()
        state["_files"] = {}
        state["_cache"] = {} if self._cache is not None else None
        return state


def split_by_episode(episodes: np.ndarray, val_fraction: float, seed: int = 0, test_fraction: float = 0.0
                     ) -> tuple[set[int], set[int], set[int]]:
    """(train, val, test) episode ids: a seeded shuffle of unique episodes; ``val_fraction``
    to validation (checkpoint choice), ``test_fraction`` to test (reported offline metrics).
    With fewer than three episodes there is no separate test split: test is validation."""
    unique = np.unique(episodes)
    order = np.random.default_rng(seed).permutation(unique)
    n_val = int(round(val_fraction * len(unique)))
    if len(unique) >= 2 and val_fraction > 0:
        n_val = min(max(n_val, 1), len(unique) - 1)
    n_test = 0
    if test_fraction > 0 and len(unique) >= 3:
        n_test = min(max(int(round(test_fraction * len(unique))), 1), len(unique) - n_val - 1)
        n_test = max(n_test, 0)
    val = set(order[:n_val].tolist())
    test = set(order[n_val:n_val + n_test].tolist()) if n_test else val
    return set(order[n_val + n_test:].tolist()), val, test


def index_dataset(directory: Path, verify: bool = True) -> tuple[dict, list[tuple[str, int, int]], dict]:
    """Manifest, every (shard file, row, episode), and the surface-class vocabularies."""
    manifest, rows, vocab, _ = _index(directory, verify)
    return manifest, rows, vocab


def _index(directory: Path, verify: bool) -> tuple[dict, list[tuple[str, int, int]], dict, list[float]]:
    """:func:`index_dataset` plus each row's course difficulty."""
    manifest = load_manifest(directory, verify)
    rows, names, difficulty = [], {"visual": set(), "physical": set()}, []
    for shard in manifest["shards"]:
        with open_shard(Path(directory) / shard["file"]) as f:
            rows += [(shard["file"], r, int(e)) for r, e in enumerate(f["episode"][:])]
            difficulty += [float(d) for d in f["difficulty"][:]]
            for key in names:
                names[key].update(v.decode() for v in f[key][:])
    return manifest, rows, {k: sorted(v) for k, v in names.items()}, difficulty


def curriculum_subset(difficulty: np.ndarray, epoch: int, epochs: int) -> np.ndarray:
    """Indices of the training samples a curriculum admits at ``epoch`` (0-based): difficulty
    <= a cap that rises linearly over the samples' difficulty range, ``(epoch + 1) / epochs``
    of the way from the lowest to the highest (all from epoch ``epochs - 1`` on); ``epochs``
    <= 1 admits everything."""
    if epochs <= 1 or len(difficulty) == 0:
        return np.arange(len(difficulty))
    lo, hi = float(difficulty.min()), float(difficulty.max())
    cap = lo + (hi - lo) * min(1.0, (epoch + 1) / epochs)
    return np.flatnonzero(difficulty <= cap + 1e-9)


class CartDataModule(L.LightningDataModule):
    """One dataset directory, or several read as one (a base dataset plus the rounds that
    on-policy aggregation appended); every directory is verified against its manifest."""

    def __init__(self, directory: str | Path | list[str | Path], batch_size: int = 64, val_fraction: float = 0.2,
                 num_workers: int = 0, split_seed: int = 0, cache: bool = True, test_fraction: float = 0.0,
                 curriculum_epochs: int = 0) -> None:
        super().__init__()
        self.test_fraction = test_fraction
        # > 1: the training set grows from the easiest courses (see curriculum_subset); the
        # trainer must then reload the training loader every epoch
        self.curriculum_epochs = curriculum_epochs
        self.train_difficulty = np.zeros(0)
        self.directories = [Path(d) for d in (directory if isinstance(directory, (list, tuple)) else [directory])]
        self.directory = self.directories[0]
        self.batch_size, self.val_fraction = batch_size, val_fraction
        self.num_workers, self.split_seed, self.cache = num_workers, split_seed, cache
        self.train_set: LabelledRollouts | None = None
        self.val_set: LabelledRollouts | None = None
        self.test_set: LabelledRollouts | None = None
        self.manifest: dict = {}

    def setup(self, stage: str | None = None) -> None:
        if self.train_set is not None:
            return
        rows, names, difficulty = [], {"visual": set(), "physical": set()}, []
        for i, directory in enumerate(self.directories):
            manifest, found, vocab, found_difficulty = _index(directory, verify=True)
            self.manifest = self.manifest or manifest
            # episode ids are unique within a directory; the directory's index makes them unique across
            rows += [(str((directory / f).resolve()), r, i * _EPISODE_SPAN + e) for f, r, e in found]
            difficulty += found_difficulty
            for key in names:
                names[key].update(vocab[key])
        vocab = {k: sorted(v) for k, v in names.items()}
        train_eps, val_eps, test_eps = split_by_episode(np.array([e for *_, e in rows]), self.val_fraction,
                                                        self.split_seed, self.test_fraction)
        pick = lambda eps: [(f, r) for f, r, e in rows if e in eps]  # noqa: E731
        self.train_difficulty = np.array([d for (*_, e), d in zip(rows, difficulty, strict=True) if e in train_eps])
        self.train_set = LabelledRollouts(self.directory, pick(train_eps), vocab, self.cache)
        self.val_set = LabelledRollouts(self.directory, pick(val_eps), vocab, self.cache)
        self.test_set = self.val_set if test_eps is val_eps else \
            LabelledRollouts(self.directory, pick(test_eps), vocab, self.cache)

    def _loader(self, dataset: Dataset, shuffle: bool, epoch: int = 0) -> DataLoader:
        # a loader rebuilt each epoch (the curriculum) gets its own order each epoch
        generator = torch.Generator().manual_seed(self.split_seed + 100_003 * epoch)
        # a training batch of one sample would break BatchNorm: drop it when the split leaves one
        drop_last = shuffle and len(dataset) % self.batch_size == 1 and len(dataset) > 1
        return DataLoader(dataset, batch_size=self.batch_size, shuffle=shuffle, num_workers=self.num_workers,
                          generator=generator, persistent_workers=self.num_workers > 0, drop_last=drop_last)

    def train_dataloader(self) -> DataLoader:
        if self.curriculum_epochs <= 1:
            return self._loader(self.train_set, shuffle=True)
        epoch = self.trainer.current_epoch if self.trainer is not None else 0
        admitted = curriculum_subset(self.train_difficulty, epoch, self.curriculum_epochs)
        return self._loader(Subset(self.train_set, admitted.tolist()), shuffle=True, epoch=epoch)

    def val_dataloader(self) -> DataLoader:
        return self._loader(self.val_set, shuffle=False)

    def test_dataloader(self) -> DataLoader:
        return self._loader(self.test_set, shuffle=False)
