"""CART's selection rule chosen on more validation courses than train.py's own choice: the
do-no-harm margin, with and without the hold rule (``eval.hold``: the margin protects the command
applied now instead of the nominal). Each (hold, margin) drives ``trials`` validation courses
(``eval.split=validation``, never the test courses) of each of the training config's
``eval.terrains``; the best success rate wins, ties broken by the lower mean rollout cost, as in
``cart.eval.margin``. With margin 0 the hold rule changes nothing, so it is run once (hold=false). ``eval.fall_cost=C``
prices a predicted fall at C J instead of the model's own price (its training ``cost.fall_penalty``
or a stored choice) for the whole table; run one table per price and compare them on validation.
The price the table ran under is stored with the margin and hold rule.
With ``store=true`` the choice replaces the one train.py stored in the checkpoint's card (margin and
hold rule), so every evaluation with ``eval.margin`` and ``eval.hold`` unset runs it, each model its
own; otherwise pass it as ``eval.hold=H eval.margin=M``. Writes benchmarks/results/STEM.json
(default selection_rule; ``model_sha256`` is the file as scored, before any store); the trials
stay in ``out=DIR`` (resumable).

    python benchmarks/selection_rule.py ckpt=PATH [experiment=NAME ...evaluation overrides] [result=STEM]
        [margins=0,0.02,0.05,0.1] [trials=30] [store=false] [out=DIR]
"""

from __future__ import annotations

import hashlib
from pathlib import Path

from evaluation_bench import ROOT, check_stem, evaluation_config, run, split_arg, split_out, write_result
from omegaconf import open_dict

import cart.config.store  # noqa: F401
from cart.errors import ConfigError
from cart.eval.margin import best_row, margin_table
from cart.modules.model_io import load_model, set_selection


def _numbers(option: str, text: str) -> list[float]:
    try:
        values = [float(x) for x in text.split(",") if x]
    except ValueError:
        raise ConfigError(f"{option}={text}: a comma-separated list of numbers, e.g. 0,0.02,0.05") from None
    if not values:
        raise ConfigError(f"{option}=: give at least one value")
    return values


def main(argv: list[str]) -> dict:
    stem, rest = split_arg(argv, "result", "selection_rule")
    margins_text, rest = split_arg(rest, "margins", "0,0.02,0.05,0.1")
    trials_text, rest = split_arg(rest, "trials", "30")
    ckpt_text, rest = split_arg(rest, "ckpt", "")
    store_text, rest = split_arg(rest, "store", "false")
    if store_text not in ("true", "false"):
        raise ConfigError(f"store={store_text}: true or false")
    out, overrides = split_out(rest, ROOT / "outputs" / "selection_rule" / stem)
    check_stem("result=", stem)
    margins = _numbers("margins", margins_text)
    if any(m < 0 for m in margins):
        raise ConfigError(f"margins={margins_text}: every margin must be >= 0 (J units)")
    if not trials_text.isdigit() or int(trials_text) < 1:
        raise ConfigError(f"trials={trials_text}: a whole number of validation courses >= 1")
    trials = int(trials_text)
    ckpt = Path(ckpt_text)
    if not ckpt_text or not ckpt.is_file():
        raise ConfigError(f"ckpt={ckpt_text}: no model file there (a train.py run's model.pt)")
    cfg = evaluation_config(overrides)
    rows = []
    for hold in (False, True):
        run_cfg = cfg.copy()
        with open_dict(run_cfg):
            run_cfg.eval.hold = hold
        candidates = [m for m in margins if not (hold and m == 0)]
        if candidates:
            table = margin_table(run_cfg, ckpt, candidates, trials, out / ("hold" if hold else "no_hold"))
            rows += [{"hold": hold, **row} for row in table]
    best = best_row(rows)
    scored = hashlib.sha256(ckpt.read_bytes()).hexdigest()
    price = cfg.eval.get("fall_cost")  # the price every run used: the override, else the model's own
    price = float(load_model(ckpt)[0].fall_cost if price is None else price)
    chosen = {"hold": best["hold"], "margin": best["margin"], "fall_cost": price}
    if store_text == "true":
        set_selection(ckpt, {**chosen, "chosen_on": "validation",
                             "table": rows, "trials": trials, "by": "benchmarks/selection_rule.py"})
    override = f"eval.hold={str(best['hold']).lower()} eval.margin={best['margin']:g} eval.fall_cost={price:g}"
    result = {"command": " ".join(["python", "benchmarks/selection_rule.py", *argv]),
              "model_sha256": scored, "stored": store_text == "true",
              "terrains": list(cfg.eval.terrains), "trials": trials,
              "chosen": chosen, "override": override, "table": rows}
    write_result(stem, result)
    return {k: result[k] for k in ("chosen", "override")}


if __name__ == "__main__":
    run(main)
