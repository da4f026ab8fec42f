"""How much a falling candidate flattens the ranking target, plain vs robust standardisation.

For every sample of a dataset with at least one falling and two surviving candidates, the
spread (std) of the standardised costs of the survivors: plain standardisation divides by
a std that the fall penalty inflates; robust standardisation by the survivors' own. Also
the share of samples where the listwise target (softmax(-z / T)) puts most of its mass on
the best survivor. Writes benchmarks/results/standardisation.json.

    python benchmarks/standardisation.py DATASET_DIR [--temperature 0.5]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import h5py
import numpy as np
import torch

from cart.data.datamodule import load_manifest
from cart.modules.losses import robust_standardise, standardise


def measure(directory: Path, temperature: float) -> dict:
    manifest = load_manifest(directory)
    costs, fell = [], []
    for shard in manifest["shards"]:
        with h5py.File(directory / shard["file"], "r") as f:
            costs.append(f["costs"][:])
            fell.append(f["fell"][:])
    c, f = torch.from_numpy(np.concatenate(costs)), torch.from_numpy(np.concatenate(fell))
    mixed = f.any(1) & ((~f).sum(1) >= 2)
    out = {"dataset": str(directory), "samples": int(c.shape[0]), "samples_with_a_fall": float(f.any(1).float().mean()),
           "candidates_falling": float(f.float().mean()), "mixed_samples": int(mixed.sum())}
    if mixed.any():
        cm, fm = c[mixed], f[mixed]
        for name, z in (("plain", standardise(cm)), ("robust", robust_standardise(cm, fm))):
            survivors = torch.where(~fm, z, torch.nan)
            spread = torch.tensor([float(torch.std(row[~torch.isnan(row)])) for row in survivors])
            target = torch.softmax(-z / temperature, dim=-1)
            best = torch.where(~fm, cm, torch.inf).argmin(1)
            out[name] = {"survivor_spread_median": float(spread.median()),
                         "target_mass_on_best_survivor_median": float(target.gather(1, best[:, None]).median())}
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("directory", type=Path)
    parser.add_argument("--temperature", type=float, default=0.5)
    args = parser.parse_args()
    result = measure(args.directory, args.temperature)
    path = Path(__file__).resolve().parent / "results" / "standardisation.json"
    path.write_text(json.dumps(result, indent=2))
    print(json.dumps(result))


if __name__ == "__main__":
    main()
