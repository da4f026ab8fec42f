# ruff: noqa: I001  (cart must be imported before mujoco)
"""The closed-loop ablation table: CART variants against nominal and conservative on the
same validation courses (every choice is made there), with paired 95 % CIs and the offline
metrics each checkpoint recorded. Writes benchmarks/results/closed_loop_ablation.json.

    python benchmarks/closed_loop_ablation.py NAME=CKPT[@MARGIN][@gate=P] ... [KEY=VALUE ...] [result=FILE_STEM]

An argument whose key has a dot or names a config group (``robot=go2_mjcf``,
``controller=onnx_policy``) overrides the evaluation's config; any other ``NAME=`` is a variant.
``result=`` names the JSON (default closed_loop_ablation; another stem adds a table beside it
without rewriting the one it has). ``@MARGIN`` overrides the stored do-no-harm margin
(``@0``: none); ``@gate=P`` lets the variant leave nominal only where it predicts nominal falls
with a probability above P (``eval.fall_gate``). Each variant is driven with the TSS library
its checkpoint was trained with (its card's ``tss``: a ``tss.seq_len=4`` variant beside
``seq_len=2`` ones). The trials go to
benchmarks/results/closed_loop_ablation_run/ (or out=DIR), one subdirectory per library
(``lib-<hash>``), and resume there; the baselines run once per library and every variant
with that library reuses them.
"""

from __future__ import annotations

import cart  # noqa: F401  (first: selects MUJOCO_GL=egl before mujoco picks a GL backend)


from evaluation_bench import RESULTS, ROOT, evaluation_config, run, split_out, write_result
from command_line import rerun_command

from cart.errors import ConfigError
from cart.eval.headline import headline
from cart.eval.runner import run_trials
from cart.modules.model_io import load_model

DEFAULTS = ["terrain=hard4", "eval.terrains=[rough,boxes,slope_up,slope_down]", "eval.difficulties=[0.7]",
            "eval.trials=5", "eval.split=validation", "eval.methods=[nominal,conservative,cart]"]
_OFFLINE_KEYS = ("regret", "nominal_regret", "fall_regret", "choice_falls", "nominal_falls",
                 "regret_where_nominal_falls", "spearman")
OFFLINE = tuple(f"{split}/{k}" for split in ("test", "val") for k in _OFFLINE_KEYS)


def library_overrides(tss: dict) -> list[str]:
    """Hydra overrides that rebuild a checkpoint's stored TSS library settings."""
    def value(v) -> str:
        return "[" + ",".join(map(str, v)) + "]" if isinstance(v, list) else str(v)

    return [f"tss.{key}={value(v)}" for key, v in sorted(tss.items())]


def variant_rule(name: str, value: str) -> tuple[str, list[str]]:
    """(checkpoint, eval overrides) of one ``NAME=CKPT[@MARGIN][@gate=P]`` argument."""
    ckpt, *rule = value.split("@")
    overrides = []
    for part in rule:
        key, number = ("eval.fall_gate", part[5:]) if part.startswith("gate=") else ("eval.margin", part)
        try:
            overrides.append(f"{key}={float(number)}")
        except ValueError:
            raise ConfigError(f"{name}={value}: {part!r} is neither a margin (a number) nor gate=P") from None
    return ckpt, overrides


def split_arguments(argv: list[str]) -> tuple[list[tuple[str, str, list[str]]], list[str], str]:
    """(variants as (name, checkpoint, eval overrides), config overrides, result stem) of the arguments."""
    variants, overrides, stem = [], [], "closed_loop_ablation"
    for arg in argv:
        key, _, value = arg.partition("=")
        if key == "result":
            stem = value
        elif "." in key or key == "difficulty" or (ROOT / "conf" / key).is_dir():  # a key or a config group
            overrides.append(arg)
        else:
            variants.append((key, *variant_rule(key, value)))
    return variants, overrides, stem


def main(argv: list[str]) -> dict:
    out, argv_rest = split_out(argv, RESULTS / "closed_loop_ablation_run")
    variants, overrides, stem = split_arguments(argv_rest)
    if not variants:
        raise ConfigError("variants: give at least one NAME=CKPT[@MARGIN][@gate=P]")
    table = {}
    for name, ckpt, rule in variants:
        model, card = load_model(ckpt)
        cfg = evaluation_config([*DEFAULTS, *library_overrides(card.tss), *overrides, f"ckpt={ckpt}", *rule])
        rows = run_trials(cfg, out / f"lib-{card.library_hash}")
        h = headline(rows, n_boot=int(cfg.eval.bootstrap))
        margin = model.margin if cfg.eval.margin is None else float(cfg.eval.margin)
        table[name] = {"ckpt": ckpt, "margin": margin, "fall_gate": cfg.eval.fall_gate, "heads": model.heads,
                       **{k: h[k] for k in ("success", "success_gain_pts", "success_gain_ci95", "rate_var_ratio_ci95",
                                            "rate_var_improvement", "distance_gain_m", "distance_gain_ci95", "cost",
                                            "angular_rate_var", "command_activity") if k in h},
                       "offline": {k: card.metrics[k] for k in OFFLINE if k in card.metrics}}
    result = {"command": rerun_command(__file__, argv),
              "courses": "validation", "variants": table}
    return write_result(stem, result)


if __name__ == "__main__":
    run(main)
