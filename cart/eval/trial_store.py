"""An evaluation directory's record: ``evaluation.json`` (the config's fingerprint) and
``trials.jsonl`` (one finished trial per line, with the model and decision rule it ran with).

A rerun into the same directory skips what is there, so an interrupted evaluation resumes;
a rerun with another checkpoint reuses only the model-free methods' trials; a directory
holding another config's evaluation is refused, untouched. Rows are read as data.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import fields
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from cart.data.generation import cost_spec
from cart.errors import ConfigError
from cart.eval.checkpoints import load_checkpoint
from cart.eval.eval_config import TrialKey, checkpoint_for, state_noise
from cart.eval.policies import MODEL_BASED, MODEL_FREE, applied_rule, look_commands
from cart.modules.model_io import weights_digest
from cart.modules.selection import SelectionRule

TRIALS_FILE = "trials.jsonl"
FINGERPRINT_FILE = "evaluation.json"
# eval keys that choose which trials run or how they are summarised, not what a trial does
_SELECTION_KEYS = ("trials", "methods", "terrains", "difficulties", "workers", "bootstrap", "checkpoints", "margin",
                   "noise", "hold", "fall_gate", "fall_cost", "speedup_after",
                   "speedup_cost", "max_alpha_step", "look_commands")


_TRIAL_DATA_KEYS = ("warmup_decisions",)  # the data keys a closed-loop trial reads (cart.eval.runner)

# What a trial row means, beside the config: raised when the code measures a row differently
# (2: a decision's realised cost tracks the reference velocity its tick's command was made
# from, as the labels do), so an older directory is refused instead of mixed with new rows.
TRIAL_FORMAT = 2


def fingerprint(cfg: DictConfig) -> str:
    """What makes a model-free trial's result: the config minus the trial selection, and the row format.

    Of the training sections only what a trial reads is kept (``data.warmup_decisions``; nothing
    of ``model``: a model-based method's trials are keyed by its checkpoint's digest), so a new
    training option does not orphan every stored evaluation."""
    spec = OmegaConf.to_container(cfg, resolve=True)
    if "cost" in spec:
        spec["cost"] = cost_spec(cfg)
    for k in _SELECTION_KEYS:
        spec["eval"].pop(k, None)
    spec.pop("model", None)
    if "data" in spec:
        spec["data"] = {k: spec["data"][k] for k in _TRIAL_DATA_KEYS if k in spec["data"]}
    spec.pop("ckpt", None)
    for key in ("record", "video", "video_distance"):  # they read, never change, a trial
        spec.pop(key, None)
    spec["trial_format"] = TRIAL_FORMAT
    return hashlib.sha256(json.dumps(spec, sort_keys=True).encode()).hexdigest()


def rule_key(rule: SelectionRule) -> str:
    """A decision rule as a trial key's suffix: each set key in the rule's field order
    (":margin=0.02:hold:gate=0.3..."); empty where none is set."""
    out = ""
    for field in fields(rule):
        value = getattr(rule, field.name)
        if value is None:
            continue
        if field.name == "hold":
            out += ":hold" if value else ":no_hold"
        else:
            out += f":{'gate' if field.name == 'fall_gate' else field.name}={float(value):g}"
    return out


def model_digests(cfg: DictConfig) -> dict[str, str]:
    """What keys each model-based method's trials: its file's :func:`weights_digest` (the weights,
    apart from the stored rule) plus the whole decision rule it runs (:func:`rule_key` of ``eval.*``'s
    overrides over the file's own rule). Its trials are reused only for the same, and one driven with
    a rule as an override is the trial of a file that later stores that rule."""
    out = {}
    for method in (m for m in cfg.eval.methods if m in MODEL_BASED):
        path = checkpoint_for(cfg, method)
        out[method] = weights_digest(path) + rule_key(applied_rule(load_checkpoint(path), cfg.eval))
    if "robust_oracle" in cfg.eval.methods:  # its trials depend on the noise, the others' do not
        noise, copies = state_noise(cfg)
        out["robust_oracle"] = f"noise:{noise.joint_vel:g},{noise.base_rate:g},{noise.base_vel:g}," \
                               f"{noise.height:g}x{copies}"
    if "look_only" in cfg.eval.methods:  # and look_only's on its table
        table = sorted(look_commands(cfg.eval, cfg.eval.methods).items())
        out["look_only"] = "looks:" + ",".join(f"{look}={a:g}/{d:+g}" for look, (a, d) in table)
    return out


def _key_of(row: dict) -> TrialKey:
    return TrialKey(row["terrain"], float(row["difficulty"]), row["method"], int(row["trial"]))


def check_directory(cfg: DictConfig, out_dir: Path) -> None:
    """Refuse (reading only) a directory that holds another config's evaluation."""
    fp = out_dir / FINGERPRINT_FILE
    if not fp.exists():
        return
    try:
        stored = json.loads(fp.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        stored = None
    if not isinstance(stored, dict) or not isinstance(stored.get("fingerprint"), str):
        raise ConfigError(f"hydra.run.dir: {fp} is corrupt or not a CART evaluation record; "
                          "use a new directory (nothing there was changed)")
    if stored["fingerprint"] != fingerprint(cfg):
        raise ConfigError(f"hydra.run.dir: {out_dir} holds an evaluation of another config; "
                          "use a new directory (nothing there was changed)")


def _plain_row(row) -> bool:
    """A trials.jsonl row is data: its keys and the types of the ones the runner relies on."""
    def plain(v) -> bool:
        return v is None or isinstance(v, (bool, int, float, str)) or (
            isinstance(v, list) and all(plain(x) for x in v))
    return (isinstance(row, dict) and isinstance(row.get("terrain"), str) and row.get("method") in MODEL_FREE +
            MODEL_BASED and isinstance(row.get("trial"), int) and isinstance(row.get("difficulty"), (int, float))
            and all(isinstance(k, str) and plain(v) for k, v in row.items()))


def _cut_partial_line(path: Path) -> None:
    """Drop a last line cut short by a kill, so the next row starts on a line of its own."""
    blob = path.read_bytes()
    if blob and not blob.endswith(b"\n"):
        with open(path, "r+b") as f:
            f.truncate(blob.rfind(b"\n") + 1)


def _entries(path: Path) -> list[dict]:
    """The well-formed ``{"model", "row"}`` entries of a trials.jsonl (damaged lines skipped: they run again)."""
    out = []
    for line in (path.read_text().splitlines() if path.is_file() else []):
        try:
            entry = json.loads(line)
        except json.JSONDecodeError:
            continue
        if isinstance(entry, dict) and _plain_row(entry.get("row")):
            out.append(entry)
    return out


def read_entries(out_dir: Path) -> list[tuple[str | None, dict]]:
    """Every well-formed trial stored in ``out_dir`` as (what keyed it, :func:`model_digests`' value
    for a model-based method, else None; its row), read only, whatever config wrote it, in file order."""
    return [(entry["model"] if isinstance(entry.get("model"), str) else None, entry["row"])
            for entry in _entries(out_dir / TRIALS_FILE)]


def read_rows(out_dir: Path) -> list[dict]:
    """Every well-formed trial row stored in ``out_dir`` (:func:`read_entries`); another evaluation's
    trials read as data (e.g. a constant-command line)."""
    return [row for _, row in read_entries(out_dir)]


def load_done(out_dir: Path, digest: str, models: dict[str, str]) -> dict[TrialKey, dict]:
    """Finished trials of this config in ``out_dir`` (model-based ones only for the same weights
    and rule, :func:`model_digests`, so a new model reuses the baselines' trials); another config's
    evaluation there is refused."""
    fp = out_dir / FINGERPRINT_FILE
    if not fp.exists():
        out_dir.mkdir(parents=True, exist_ok=True)
        fp.write_text(json.dumps({"fingerprint": digest}))
    done: dict[TrialKey, dict] = {}
    path = out_dir / TRIALS_FILE
    if path.exists():
        _cut_partial_line(path)
        for entry in _entries(path):
            row = entry["row"]
            if entry.get("model") == models.get(row["method"]):
                done[_key_of(row)] = row
    return done
