"""Saving and loading CART models. A checkpoint is data: names and numbers, never code.

``model.pt`` holds a plain state dict (``torch.load(weights_only=True)``), the resolved
config of the run that made it (for provenance only: never instantiated) and a *card*: the
world the model was trained for (robot, observation sizes, library hash), its selection
settings. Rebuilding reads the stored ``model`` node through an allowlist of this
package's own classes, per role; every constructor argument must be a plain number,
string, boolean or list of numbers and a parameter of that class. Anything else in the
file (a ``_target_`` outside the allowlist, a nested object, an interpolation) is refused
with one line before a single object is built.
"""

from __future__ import annotations

import functools
import hashlib
import inspect
import json
import os
import pickle
import zipfile
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import torch
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from cart.config.schema import TssConfig
from cart.errors import ConfigError
from cart.modules.cart_module import CARTModule
from cart.modules.ensemble import ModelEnsemble
from cart.modules.fusion import AttentionFusion, ConcatFusion
from cart.modules.mesh import MeshEncoder
from cart.modules.proprio import ProprioEncoder
from cart.modules.scorer import Scorer
from cart.modules.sequence import SequenceEncoder
from cart.modules.visual import VisualEncoder
from cart.tss import SequenceLibrary, build_library

FORMAT = "cart-model/2"
ENSEMBLE_FORMAT = "cart-ensemble/1"  # a JSON file: member model.pt paths with their sha256, and a selection
# the parts of a run's config a checkpoint needs
RECORDED = ("model", "tss", "seed", "robot", "controller", "task", "cost")

# role in CARTModule -> the classes a file may name for it
ALLOWED: dict[str, dict[str, type]] = {
    "visual": {"cart.modules.visual.VisualEncoder": VisualEncoder},
    "mesh": {"cart.modules.mesh.MeshEncoder": MeshEncoder},
    "proprio": {"cart.modules.proprio.ProprioEncoder": ProprioEncoder},
    "fusion": {"cart.modules.fusion.AttentionFusion": AttentionFusion,
               "cart.modules.fusion.ConcatFusion": ConcatFusion},
    "sequence_encoder": {"cart.modules.sequence.SequenceEncoder": SequenceEncoder},
    "scorer": {"cart.modules.scorer.Scorer": Scorer},
}
_ROOT = "cart.modules.cart_module.CARTModule"
# arguments CARTModule and its parts get from code (widths, the library), never from a file
_STRUCTURAL = {"sequences", "nominal_index", "class_names", "in_dims", "seq_len", "context_dim", "sequence_dim",
               "optimizer", "outputs"}
_LOSS_KEYS = {"kind": str, "temperature": (int, float), "margin": (int, float), "fall_weight": (int, float),
              "gain_weight": (int, float), "gain_scale": (int, float), "standardise": str}


class CheckpointError(ConfigError):
    """A model file that is not a CART checkpoint, or holds something other than names and numbers."""


@dataclass
class ModelCard:
    """What a checkpoint says about the world it was trained for and how it selects."""

    robot: str
    library_hash: str
    image_size: list[int]  # [H, W]
    scan_size: int
    proprio_shape: list[int]  # [window, features]
    tss: dict = field(default_factory=dict)
    selection: dict = field(default_factory=dict)  # e.g. {"margin": 0.02}: chosen on validation courses
    metrics: dict = field(default_factory=dict)
    # The low-level controller the labels were measured over (its _target_, compared, never
    # instantiated); "" in cards written before it was recorded, which are not checked for it.
    controller: str = ""


# -- validation of the stored data -------------------------------------------------------------
def _plain(value: Any, where: str, maps: bool = False) -> Any:
    """``value`` if it is a number, string, bool, None or a (nested) list of them (with
    ``maps``, also string-keyed mappings of them); else refused."""
    if value is None or isinstance(value, (bool, int, float)):
        return value
    if isinstance(value, str):
        if "${" in value:
            raise CheckpointError(f"{where}: an interpolation {value!r} in a checkpoint is refused")
        return value
    if isinstance(value, (list, tuple)):
        return [_plain(v, f"{where}[{i}]", maps) for i, v in enumerate(value)]
    if maps and isinstance(value, Mapping) and all(isinstance(k, str) for k in value):
        return {k: _plain(v, f"{where}.{k}", maps) for k, v in value.items()}
    raise CheckpointError(f"{where}: a checkpoint may hold only names and numbers, not {type(value).__name__}")


def _arguments(node: Mapping, cls: type, where: str) -> dict[str, Any]:
    params = inspect.signature(cls.__init__).parameters
    out = {}
    for key, value in node.items():
        if key in ("_target_", "_partial_"):
            continue
        if key not in params or key in _STRUCTURAL:
            raise CheckpointError(f"{where}.{key}: not a stored argument of {cls.__name__}")
        out[key] = _plain(value, f"{where}.{key}")
    return out


def _part(node: Any, role: str, where: str):
    """A built encoder (roles visual/mesh/proprio), or a partial for the others; None if off."""
    if node is None:
        return None
    if not isinstance(node, Mapping):
        raise CheckpointError(f"{where}: expected a mapping or null, got {type(node).__name__}")
    target = node.get("_target_")
    allowed = ALLOWED[role]
    if target not in allowed:
        raise CheckpointError(f"{where}._target_={target!r}: refused; a checkpoint may name only "
                              f"{', '.join(allowed)}")
    cls = allowed[target]
    kwargs = _arguments(node, cls, where)
    if role in ("visual", "mesh", "proprio"):
        return cls(**kwargs)
    return functools.partial(cls, **kwargs)


def _loss(node: Any) -> dict:
    if node is None:
        return {}
    if not isinstance(node, Mapping):
        raise CheckpointError("model.loss: expected a mapping")
    out = {}
    for key, value in node.items():
        if key not in _LOSS_KEYS or not isinstance(value, _LOSS_KEYS[key]) or isinstance(value, bool):
            raise CheckpointError(f"model.loss.{key}={value!r}: not a stored loss setting")
        out[key] = _plain(value, f"model.loss.{key}")
    return out


def build_from_spec(spec: Mapping, library: SequenceLibrary, class_names: dict | None = None) -> CARTModule:
    """A CARTModule from a stored ``model`` node, through the allowlist only."""
    if not isinstance(spec, Mapping) or spec.get("_target_") != _ROOT:
        raise CheckpointError(f"model._target_: a checkpoint's model must be {_ROOT}")
    parts = {role: _part(spec.get(role), role, f"model.{role}") for role in ALLOWED}
    # the optimizer is training-only: never built from a file, so an earlier format's node is skipped
    skip = ("_target_", "loss", "defaults", "optimizer")
    rest = {k: v for k, v in spec.items() if k not in ALLOWED and k not in skip}
    kwargs = _arguments(rest, CARTModule, "model")
    return CARTModule(sequences=torch.from_numpy(library.sequences), nominal_index=library.nominal_index,
                      class_names=class_names, loss=_loss(spec.get("loss")), **parts, **kwargs)


def library_from(tss: Any) -> SequenceLibrary:
    """The TSS library from stored settings, typed by :class:`TssConfig` (a wrong type is refused)."""
    if not isinstance(tss, Mapping):
        raise CheckpointError("tss: a checkpoint must hold its TSS library settings")
    _plain(dict(tss), "tss", maps=True)
    try:
        typed = OmegaConf.merge(OmegaConf.structured(TssConfig), dict(tss))
    except OmegaConfBaseException as err:
        raise CheckpointError(f"tss.{getattr(err, 'full_key', '') or '?'}: not a valid stored TSS setting "
                              f"({type(err).__name__})") from None
    return build_library(OmegaConf.to_object(typed))


# -- files ---------------------------------------------------------------------------------------
def model_card(config: Mapping, library: SequenceLibrary, metrics: Mapping | None = None,
               selection: Mapping | None = None) -> ModelCard:
    task, model = config["task"], config["model"]
    proprio = (model.get("proprio") or {}).get("in_dim") if isinstance(model.get("proprio"), Mapping) else None
    controller = config.get("controller")
    return ModelCard(robot=str(config["robot"]["name"]), library_hash=library.content_hash,
                     controller=str(controller["_target_"]) if isinstance(controller, Mapping) else "",
                     image_size=[int(task["image_height"]), int(task["image_width"])],
                     scan_size=int(task["scan_rows"]) * int(task["scan_cols"]),
                     proprio_shape=[int(task["proprio_window"]), int(proprio or 0)],
                     tss=dict(config["tss"]), selection=dict(selection or {}),
                     metrics={k: float(v) for k, v in (metrics or {}).items() if isinstance(v, (int, float))})


def save_model(path: Path, model: CARTModule, config: Mapping, metrics: Mapping[str, float],
               selection: Mapping | None = None) -> None:
    """``config``: the run's config (model, tss, robot, task at least); stored resolved, as plain
    containers, for provenance; never instantiated."""
    if isinstance(config, DictConfig):
        config = OmegaConf.to_container(config, resolve=True)
    library = library_from(config["tss"])
    card = model_card(config, library, metrics, selection)
    spec = {k: v for k, v in config["model"].items() if k != "optimizer"}
    tmp = Path(path).with_name(Path(path).name + ".tmp")
    torch.save({"format": FORMAT, "state_dict": model.state_dict(), "model": spec, "card": asdict(card),
                "config": config, "metrics": dict(metrics)}, tmp)
    tmp.replace(path)


def read_checkpoint(path: str | Path) -> dict:
    """The checkpoint's contents (tensors and plain data only), or a one-line refusal."""
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"ckpt: no checkpoint file at {path}")
    try:
        blob = torch.load(path, map_location="cpu", weights_only=True)
    except (pickle.UnpicklingError, zipfile.BadZipFile, RuntimeError, EOFError, ValueError, KeyError) as err:
        # torch's message here advises weights_only=False, which would run the file's code: never shown
        raise CheckpointError(f"ckpt: {path} is not a readable CART model.pt ({type(err).__name__}); "
                              "it may be truncated, corrupt, or not a checkpoint") from None
    if not isinstance(blob, dict) or "state_dict" not in blob or ("model" not in blob and "config" not in blob):
        hint = " (a Lightning checkpoint such as last.ckpt resumes training: ckpt_path=...; evaluate <run>/model.pt)" \
            if isinstance(blob, dict) and "pytorch-lightning_version" in blob else ""
        raise CheckpointError(f"ckpt: {path} is not a CART model.pt{hint}")
    return blob


def load_model(path: str | Path) -> tuple[CARTModule | ModelEnsemble, ModelCard]:
    """Rebuild a model saved by :func:`save_model` (or by the earlier format, which lacks a card),
    or an ensemble written by :func:`write_ensemble` (a ``.json`` file)."""
    if Path(path).suffix == ".json":
        return load_ensemble(path)
    blob = read_checkpoint(path)
    config = blob.get("config") or {}
    spec = blob.get("model", config.get("model") if isinstance(config, Mapping) else None)
    card_data = blob.get("card")
    try:
        tss = card_data["tss"] if isinstance(card_data, Mapping) else config["tss"]
        library = library_from(tss)
        card = ModelCard(**card_data) if isinstance(card_data, Mapping) else model_card(
            config, library, blob.get("metrics"))
    except (KeyError, TypeError) as err:
        raise CheckpointError(f"ckpt: {path} lacks what a CART model.pt records ({err})") from None
    _plain(asdict(card), "card", maps=True)
    model = build_from_spec(spec, library)
    try:
        model.load_state_dict(blob["state_dict"])
    except RuntimeError as err:
        first = str(err).splitlines()[1].strip() if len(str(err).splitlines()) > 1 else str(err)
        raise CheckpointError(f"ckpt: {path}: weights do not fit the stored model ({first})") from None
    _apply_selection(model, card.selection, path)
    return model.eval(), card


def _apply_selection(model: CARTModule | ModelEnsemble, selection: Mapping, path: str | Path) -> None:
    """The stored margin, hold rule and (where one was chosen) fall cost, speed-up delay, speed-up
    cost and alpha step limit, checked, onto ``model``."""
    def non_negative(key: str, value) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or value < 0:
            raise CheckpointError(f"ckpt: {path}: card.selection.{key}={value!r} must be a number >= 0")
        return float(value)

    model.margin = non_negative("margin", selection.get("margin", 0.0))
    hold = selection.get("hold", False)
    if not isinstance(hold, bool):
        raise CheckpointError(f"ckpt: {path}: card.selection.hold={hold!r} must be true or false")
    model.hold = hold
    if "fall_cost" in selection:  # a price chosen with the margin; else the one it was trained with
        model.fall_cost = non_negative("fall_cost", selection["fall_cost"])
    after = selection.get("speedup_after", 1)
    if isinstance(after, bool) or not isinstance(after, int) or after < 1:
        raise CheckpointError(f"ckpt: {path}: card.selection.speedup_after={after!r} must be a whole number >= 1")
    model.speedup_after = after
    model.speedup_cost = non_negative("speedup_cost", selection.get("speedup_cost", 0.0))
    step = selection.get("max_alpha_step")
    if step is not None and (isinstance(step, bool) or not isinstance(step, (int, float)) or step <= 0):
        raise CheckpointError(f"ckpt: {path}: card.selection.max_alpha_step={step!r} must be a number > 0 or null")
    model.max_alpha_step = None if step is None else float(step)


# -- ensembles ------------------------------------------------------------------------------------
_WORLD = ("robot", "library_hash", "image_size", "scan_size", "proprio_shape", "controller")


def sha256_of(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def weights_digest(path: str | Path) -> str:
    """sha256 of everything a model file decides with except its stored selection rule: the
    weights (name, dtype, shape, bytes), the model spec, config and card, or for an ensemble its
    members' digests. Trials key on this plus the rule they ran (:mod:`cart.eval.trial_store`), so
    storing a rule chosen on validation keeps the trials already driven with that rule."""
    path = Path(path)
    digest = hashlib.sha256()
    if path.suffix == ".json":
        blob = _read_ensemble(path)
        digest.update(json.dumps([ENSEMBLE_FORMAT, [m["sha256"] for m in blob["members"]]]).encode())
        return digest.hexdigest()
    blob = read_checkpoint(path)
    for name, tensor in sorted(blob["state_dict"].items()):
        flat = tensor.detach().cpu().contiguous().reshape(-1)
        digest.update(f"{name}:{flat.dtype}:{list(tensor.shape)}".encode())
        digest.update(flat.view(torch.uint8).numpy().tobytes())
    rest = {k: v for k, v in blob.items() if k != "state_dict"}
    if isinstance(rest.get("card"), dict):
        rest["card"] = {k: v for k, v in rest["card"].items() if k != "selection"}
    digest.update(json.dumps(rest, sort_keys=True, default=repr).encode())
    return digest.hexdigest()


def _read_ensemble(path: Path) -> dict:
    if not path.is_file():
        raise CheckpointError(f"ckpt: no ensemble file at {path}")
    try:
        blob = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise CheckpointError(f"ckpt: {path} is not a readable ensemble JSON ({type(err).__name__})") from None
    members = blob.get("members") if isinstance(blob, dict) else None
    if not isinstance(blob, dict) or blob.get("format") != ENSEMBLE_FORMAT or not isinstance(members, list) or \
            len(members) < 2 or not all(isinstance(m, dict) and isinstance(m.get("path"), str) and
                                        isinstance(m.get("sha256"), str) for m in members):
        raise CheckpointError(f"ckpt: {path} is not a CART ensemble (format {ENSEMBLE_FORMAT!r}, members: "
                              "two or more {path, sha256})")
    _plain(blob, "ensemble", maps=True)
    if not isinstance(blob.get("selection", {}), dict):
        raise CheckpointError(f"ckpt: {path}: selection must be a mapping")
    return blob


def load_ensemble(path: str | Path) -> tuple[ModelEnsemble, ModelCard]:
    """The ensemble in ``path``: every member verified against its recorded sha256 and made for
    the same world; the card is the first member's with the ensemble's own selection."""
    path = Path(path)
    blob = _read_ensemble(path)
    members, cards = [], []
    for entry in blob["members"]:
        member = Path(entry["path"]) if Path(entry["path"]).is_absolute() else path.parent / entry["path"]
        if member.suffix == ".json":
            raise CheckpointError(f"ckpt: {path}: member {entry['path']} is an ensemble; members are model.pt files")
        if not member.is_file():
            raise CheckpointError(f"ckpt: {path}: member {member} is missing")
        if sha256_of(member) != entry["sha256"]:
            raise CheckpointError(f"ckpt: {path}: member {member} is not the file the ensemble recorded "
                                  "(sha256 differs); rebuild it with python -m cart.ensemble")
        model, card = load_model(member)
        members.append(model)
        cards.append(card)
    for card, entry in zip(cards[1:], blob["members"][1:], strict=True):
        for key in _WORLD:
            if getattr(card, key) != getattr(cards[0], key):
                raise CheckpointError(f"ckpt: {path}: member {entry['path']} was trained with {key} = "
                                      f"{getattr(card, key)}, the first with {getattr(cards[0], key)}")
    try:
        ensemble = ModelEnsemble(members)
    except ValueError as err:
        raise CheckpointError(f"ckpt: {path}: {err}") from None
    selection = blob.get("selection", {})
    _apply_selection(ensemble, selection, path)
    card = ModelCard(**{**asdict(cards[0]), "selection": dict(selection), "metrics": {}})
    return ensemble.eval(), card


def _write_json(path: Path, blob: dict) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(blob, indent=2))
    tmp.replace(path)


def write_ensemble(path: str | Path, members: list[str | Path]) -> dict:
    """An ensemble file at ``path`` over ``members`` (model.pt files, checked by loading them all
    as one); member paths are stored relative to the file's directory."""
    path = Path(path)
    if path.suffix != ".json":
        raise CheckpointError(f"out={path}: an ensemble is a .json file")
    if len(members) < 2:
        raise CheckpointError(f"members: an ensemble needs two or more model.pt files, got {len(members)}")
    if path.exists():
        raise CheckpointError(f"out={path} exists (its stored selection would be lost); remove it or choose another")
    entries = []
    for member in map(Path, members):
        if not member.is_file():
            raise CheckpointError(f"members: no model file at {member}")
        entries.append({"path": os.path.relpath(member.resolve(), path.resolve().parent),
                        "sha256": sha256_of(member)})
    blob = {"format": ENSEMBLE_FORMAT, "members": entries, "selection": {}}
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")  # beside it, so the relative member paths hold
    tmp.write_text(json.dumps(blob, indent=2))
    try:
        load_ensemble(tmp)  # every member loads, and all were made for one world
    except CheckpointError as err:
        tmp.unlink()
        raise CheckpointError(str(err).replace(str(tmp), str(path))) from None
    tmp.replace(path)
    return blob


def check_compatible(card: ModelCard, robot: str, library: SequenceLibrary, image_size: list[int],
                     scan_size: int, proprio_window: int, path: str | Path, controller: str = "") -> None:
    """Refuse a model trained for another world: robot, controller, observation sizes or library."""
    checks = [("robot", card.robot, robot), ("task.image_height/width", list(card.image_size), list(image_size)),
              ("task.scan_rows x scan_cols", card.scan_size, scan_size),
              ("task.proprio_window", card.proprio_shape[0], proprio_window),
              ("tss (library hash)", card.library_hash, library.content_hash)]
    if card.controller and controller:
        checks.append(("controller._target_", card.controller, controller))
    for key, theirs, ours in checks:
        if theirs != ours:
            raise CheckpointError(f"ckpt: {path} was trained with {key} = {theirs}, this run has {ours}; "
                                  "evaluate it with the config it was trained with")


def set_selection(path: str | Path, selection: Mapping) -> None:
    """Store selection settings (e.g. the margin chosen on validation courses) in a model.pt's card,
    or in an ensemble file."""
    if Path(path).suffix == ".json":
        blob = _read_ensemble(Path(path))
        blob["selection"] = _plain(dict(selection), "selection", maps=True)
        _write_json(Path(path), blob)
        return
    blob = read_checkpoint(path)
    if not isinstance(blob.get("card"), dict):
        raise CheckpointError(f"ckpt: {path} has no card (an earlier format); retrain to store a selection")
    blob["card"]["selection"] = _plain(dict(selection), "selection", maps=True)
    tmp = Path(path).with_name(Path(path).name + ".tmp")
    torch.save(blob, tmp)
    tmp.replace(path)
