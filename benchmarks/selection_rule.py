"""CART's selection rule chosen on more validation courses than train.py's own choice: the
do-no-harm margin, with and without the hold rule (``eval.hold``: the margin protects the command
applied now instead of the nominal). Each (hold, margin) drives ``trials`` validation courses
(``eval.split=validation``, never the test courses) of each of the training config's
``eval.terrains``; the best success rate wins, ties broken by the lower mean rollout cost, as in
``cart.eval.margin``. With margin 0 the hold rule changes nothing, so it is run once (hold=false). ``eval.fall_cost=C``
prices a predicted fall at C J instead of the model's own price (its training ``cost.fall_penalty``
or a stored choice) for the whole table; ``fall_costs=none,2,5,10`` tables the price as one more
dimension instead (none: the model's own), so the decision-time price is chosen on validation
with the rest. The price the chosen rule ran under is stored with the margin and hold rule.
``speedups=1,2,3`` adds the speed-up delay (``eval.speedup_after``: decisions in a row a faster
command must be chosen before it applies) as a third dimension of the table; 1 (the default) is
the paper's rule, at once. ``speedup_costs=0,0.02,0.05`` likewise tables the speed-up cost
(``eval.speedup_cost``: J a faster command must promise over the one applied now; 0, the default,
none), and ``alpha_steps=none,0.2`` the alpha step limit (``eval.max_alpha_step``: the most alpha
may change per decision; none, the default, no limit).
``criterion=success`` (default) chooses as above; ``criterion=line line=DIR,DIR[,...]`` chooses the
fewest falls above the line through constant commands driven on the same validation courses
(``cart.eval.constant_line``; each DIR a ``cart.evaluate ... eval.split=validation
eval.methods=[conservative] eval.conservative_alpha=A`` run directory), ties broken by the success
rate, then the cost: whether a rule buys more safety for its time than a feel-blind constant command,
where courses crossed in time reward speed alone. ``line=`` with the default criterion adds the
column without choosing on it.
With ``store=true`` the choice replaces the one train.py stored in the checkpoint's card (margin,
hold rule, price, delay, speed-up cost and step limit), so every evaluation with those ``eval``
keys unset runs it, each model its own;
otherwise pass it as the ``override`` the result names. Writes benchmarks/results/STEM.json
(default selection_rule; ``model_sha256`` is the file as scored, before any store); the trials
stay in ``out=DIR`` (resumable).

    python benchmarks/selection_rule.py ckpt=PATH [experiment=NAME ...evaluation overrides] [result=STEM]
        [margins=0,0.02,0.05,0.1] [speedups=1] [speedup_costs=0] [alpha_steps=none] [fall_costs=none]
        [trials=30] [criterion=success|line] [line=DIR,DIR] [store=false] [out=DIR]
"""

from __future__ import annotations

import hashlib
import itertools
from pathlib import Path

from command_line import rerun_command
from evaluation_bench import ROOT, check_stem, evaluation_config, number_list, run, split_arg, split_out, write_result
from omegaconf import open_dict

import cart.config.store  # noqa: F401
from cart.errors import ConfigError
from cart.eval.constant_line import constant_rows, points
from cart.eval.margin import CRITERIA, best_row, margin_table, validation_courses
from cart.modules.model_io import load_model, set_selection


def main(argv: list[str]) -> dict:
    stem, rest = split_arg(argv, "result", "selection_rule")
    margins_text, rest = split_arg(rest, "margins", "0,0.02,0.05,0.1")
    speedups_text, rest = split_arg(rest, "speedups", "1")
    tolls_text, rest = split_arg(rest, "speedup_costs", "0")
    steps_text, rest = split_arg(rest, "alpha_steps", "none")
    prices_text, rest = split_arg(rest, "fall_costs", "none")
    trials_text, rest = split_arg(rest, "trials", "30")
    ckpt_text, rest = split_arg(rest, "ckpt", "")
    store_text, rest = split_arg(rest, "store", "false")
    criterion, rest = split_arg(rest, "criterion", "success")
    line_text, rest = split_arg(rest, "line", "")
    if criterion not in CRITERIA:
        raise ConfigError(f"criterion={criterion}: one of {', '.join(CRITERIA)}")
    if criterion == "line" and not line_text:
        raise ConfigError("criterion=line: give line=DIR,DIR (constant-command evaluations on the validation courses)")
    if store_text not in ("true", "false"):
        raise ConfigError(f"store={store_text}: true or false")
    out, overrides = split_out(rest, ROOT / "outputs" / "selection_rule" / stem)
    check_stem("result=", stem)
    margins = number_list("margins", margins_text)
    if any(m < 0 for m in margins):
        raise ConfigError(f"margins={margins_text}: every margin must be >= 0 (J units)")
    if not trials_text.isdigit() or int(trials_text) < 1:
        raise ConfigError(f"trials={trials_text}: a whole number of validation courses >= 1")
    speedups = number_list("speedups", speedups_text)
    if any(k < 1 or k != int(k) for k in speedups):
        raise ConfigError(f"speedups={speedups_text}: whole numbers of decisions >= 1 (1: a faster command at once)")
    tolls = number_list("speedup_costs", tolls_text)
    if any(c < 0 for c in tolls):
        raise ConfigError(f"speedup_costs={tolls_text}: every speed-up cost must be >= 0 (J units)")
    steps = [None if x == "none" else number_list("alpha_steps", x)[0] for x in steps_text.split(",")]
    if any(x is not None and x <= 0 for x in steps):
        raise ConfigError(f"alpha_steps={steps_text}: none or numbers > 0 (the most alpha may change per decision)")
    prices = [None if x == "none" else number_list("fall_costs", x)[0] for x in prices_text.split(",")]
    if any(x is not None and x < 0 for x in prices):
        raise ConfigError(f"fall_costs={prices_text}: none or numbers >= 0 (J of a predicted fall)")
    trials = int(trials_text)
    ckpt = Path(ckpt_text)
    if not ckpt_text or not ckpt.is_file():
        raise ConfigError(f"ckpt={ckpt_text}: no model file there (a train.py run's model.pt)")
    cfg = evaluation_config(overrides)
    if prices != [None] and cfg.eval.get("fall_cost") is not None:
        raise ConfigError("eval.fall_cost: give fall_costs=C[,C...] instead when the price is tabled")
    for key, option in (("speedup_after", "speedups=K[,K...]"), ("speedup_cost", "speedup_costs=C[,C...]"),
                        ("max_alpha_step", "alpha_steps=none|S[,...]")):
        if cfg.eval.get(key) is not None:
            raise ConfigError(f"eval.{key}: selection_rule.py tables it itself; give {option}")
    line_dirs = [Path(p) for p in line_text.split(",") if p]
    line = constant_rows(line_dirs, validation_courses(cfg, trials)) if line_dirs else None  # refused before any work
    own = load_model(ckpt)[0]
    fixed = cfg.eval.get("fall_cost")  # one price for the whole table: the override, else the model's own
    fixed = float(own.fall_cost if fixed is None else fixed)
    rows = []
    for price, step, toll, after, hold in itertools.product(prices, steps, tolls, [int(k) for k in speedups],
                                                            (False, True)):
        price = fixed if price is None else float(price)
        run_cfg = cfg.copy()
        with open_dict(run_cfg):
            # the model's own price unset, as a plain evaluation runs it: one trial key for both
            run_cfg.eval.fall_cost = None if price == own.fall_cost else price
            # the model's own delay and toll unset, as a plain evaluation runs them: one trial key for both
            run_cfg.eval.hold = hold
            run_cfg.eval.speedup_after = None if after == own.speedup_after else after
            run_cfg.eval.speedup_cost = None if toll == own.speedup_cost else toll
            if step != own.max_alpha_step:
                if step is None:
                    raise ConfigError(f"alpha_steps=none: {ckpt} stores a step limit of {own.max_alpha_step:g}, "
                                      "which an unset eval.max_alpha_step runs; give that limit instead")
                run_cfg.eval.max_alpha_step = step
        candidates = [m for m in margins if not (hold and m == 0)]
        if candidates:  # the paper's rule keeps the layout of the tables before these existed (resumable)
            where = (out / (f"fall_cost_{price:g}" if price != fixed else "")
                     / (f"alpha_step_{step:g}" if step is not None else "")
                     / (f"speedup_cost_{toll:g}" if toll > 0 else "") / (f"speedup_{after}" if after > 1 else "")
                     / ("hold" if hold else "no_hold"))
            table = margin_table(run_cfg, ckpt, candidates, trials, where, line=line)
            rows += [{"fall_cost": price, "hold": hold, "speedup_after": after, "speedup_cost": toll,
                      "max_alpha_step": step, **row} for row in table]
    best = best_row(rows, criterion)
    scored = hashlib.sha256(ckpt.read_bytes()).hexdigest()
    price = best["fall_cost"]
    chosen = {"hold": best["hold"], "margin": best["margin"], "fall_cost": price,
              "speedup_after": best["speedup_after"], "speedup_cost": best["speedup_cost"],
              "max_alpha_step": best["max_alpha_step"]}
    if store_text == "true":
        set_selection(ckpt, {**chosen, "chosen_on": "validation", "criterion": criterion,
                             "table": rows, "trials": trials, "by": "benchmarks/selection_rule.py"})
    step = best["max_alpha_step"]
    override = (f"eval.hold={str(best['hold']).lower()} eval.margin={best['margin']:g} eval.fall_cost={price:g} "
                f"eval.speedup_after={best['speedup_after']} eval.speedup_cost={best['speedup_cost']:g} "
                f"eval.max_alpha_step={'null' if step is None else format(step, 'g')}")
    result = {"command": rerun_command(__file__, argv),
              "model_sha256": scored, "stored": store_text == "true",
              "terrains": list(cfg.eval.terrains), "trials": trials,
              "criterion": criterion, "line": [str(p) for p in line_dirs],
              "line_points": points(line) if line else [],  # each constant's (mean time, falls)
              "chosen": chosen, "override": override, "table": rows}
    write_result(stem, result)
    return {k: result[k] for k in ("chosen", "override")}


if __name__ == "__main__":
    run(main)
