"""One table across the runs of a multirun sweep (``python train.py -m +sweep=seq_len``).

``python -m cart.experiments.sweep_summary multirun/train/<date>`` (train.py also runs it
when a multirun ends, as a Hydra callback) reads each run's overrides and metrics.json
(and its evaluation, when it ran one) and writes sweep_summary.csv and sweep_summary.md
into the sweep directory, sorted by validation regret.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import yaml
from hydra.experimental.callback import Callback
from omegaconf import DictConfig

from cart.errors import ConfigError
from cart.eval.csv_rows import write_csv
from cart.experiments.common import markdown_table

METRICS = ("val/regret", "test/regret", "test/nominal_regret", "test/random_regret", "test/spearman", "test/top1")


def _overrides(run: Path) -> dict[str, str]:
    path = run / ".hydra" / "overrides.yaml"
    items = yaml.safe_load(path.read_text()) if path.exists() else []
    return dict(item.split("=", 1) for item in items or [] if "=" in item)


def collect(sweep_dir: Path) -> list[dict]:
    """A row per finished run of ``sweep_dir``; writes the CSV and markdown there."""
    if not sweep_dir.is_dir():
        raise ConfigError(f"sweep directory: {sweep_dir} does not exist")
    runs = sorted((p.parent for p in sweep_dir.glob("*/metrics.json")), key=lambda p: p.name)
    if not runs:
        raise ConfigError(f"sweep directory: {sweep_dir} has no finished runs (no */metrics.json); "
                          "an empty or failed sweep")
    overrides = {run: _overrides(run) for run in runs}
    swept = sorted({k for o in overrides.values() for k in o
                    if len({overrides[r].get(k) for r in runs}) > 1 or len(runs) == 1})
    rows = []
    for run in runs:
        metrics = json.loads((run / "metrics.json").read_text())
        row = {"run": run.name, **{k: overrides[run].get(k, "") for k in swept},
               **{m: metrics.get(m, float("nan")) for m in METRICS}}
        result = run / "evaluation" / "result.json"
        if result.exists():
            ev = json.loads(result.read_text())
            row.update({f"success/{m}": s["success_rate"] for m, s in ev["methods"].items()})
            row.update({f"target/{k}": v for k, v in (ev.get("targets") or {}).items()})
        rows.append(row)
    rows.sort(key=lambda r: (r["val/regret"] is None, r["val/regret"]))
    write_csv(sweep_dir / "sweep_summary.csv", rows)
    keys = list(dict.fromkeys(k for r in rows for k in r))
    lines = [f"# Sweep summary: {sweep_dir}", "", f"{len(rows)} runs, swept: {', '.join(swept) or 'nothing'}; "
             "sorted by validation regret (lower is better).", "",
             *markdown_table(keys, [[r.get(k, "") for k in keys] for r in rows]), ""]
    (sweep_dir / "sweep_summary.md").write_text("\n".join(lines))
    return rows


class SweepSummary(Callback):
    """Hydra callback: write the sweep summary when a multirun ends."""

    def on_multirun_end(self, config: DictConfig, **kwargs) -> None:
        try:
            rows = collect(Path(config.hydra.sweep.dir))
            print(f"sweep summary: {len(rows)} runs -> {Path(config.hydra.sweep.dir) / 'sweep_summary.md'}")
        except ConfigError as err:
            print(f"sweep summary: {err}", file=sys.stderr)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep_dir", type=Path, help="a Hydra multirun directory, e.g. multirun/train/<date>")
    args = parser.parse_args(argv)
    try:
        rows = collect(args.sweep_dir)
    except ConfigError as err:
        print(f"error: {err}", file=sys.stderr)
        sys.exit(2)
    print(json.dumps({"dir": str(args.sweep_dir), "runs": len(rows),
                      "best": {k: v for k, v in rows[0].items() if not k.startswith(("success/", "target/"))}}))


if __name__ == "__main__":
    main()
