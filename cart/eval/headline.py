"""The headline closed-loop numbers of CART against nominal (benchmarks/closed_loop.py).

Pooled over the scenarios and per terrain: success per method; CART's paired success gain
over nominal with its 95 % CI, and its paired gain in distance walked before a fall; the
paper's average improvement of angular-rate variance; the share of the nominal-to-oracle
rollout-cost gap CART closes, against the robust oracle (the reachable target) and the exact
one; completion time over successes relative to nominal.
"""

from __future__ import annotations

import numpy as np

from cart.eval.paired import paired_comparison
from cart.eval.statistics import average_improvement, command_activity, gap_closed, method_summary

TARGETS = {"success_gain_pts": (">=", 5.0), "success_gain_ci95_lo": (">", 0.0), "rate_var_improvement": (">=", 30.0),
           "gap_closed": (">=", 0.5), "time_ratio": ("<=", 1.05)}


def headline(rows: list[dict], method: str = "cart", seed: int = 0, n_boot: int = 1000) -> dict:
    """The numbers for ``rows`` (one scenario set); ``per_terrain`` has the same per terrain."""
    s = method_summary(rows, n_boot=1)
    if not {method, "nominal"} <= set(s):
        return {}
    cmp = paired_comparison(rows, method, "nominal", np.random.default_rng(seed), n_boot)
    return {"success": {m: v["success_rate"] for m, v in s.items()},
            "success_gain_pts": cmp["success_gain_pts"], "success_gain_ci95": cmp["success_gain_ci95"],
            "success_significant": cmp["success_significant"],
            "rate_var_improvement": average_improvement([s["nominal"]["angular_rate_var"]],
                                                        s[method]["angular_rate_var"]),
            "rate_var_ratio_ci95": cmp["rate_var_ratio_ci95"],
            **{k: cmp[k] for k in ("distance_gain_m", "distance_gain_ci95") if k in cmp},
            "gap_closed": gap_closed(s, method, "robust_oracle"), "gap_closed_exact": gap_closed(s, method, "oracle"),
            "time_ratio": s[method]["time"] / s["nominal"]["time"],
            "cost": {m: v["cost"] for m, v in s.items()},
            "command_activity": command_activity([r for r in rows if r["method"] == method]),
            "angular_rate_var": {m: v["angular_rate_var"] for m, v in s.items()}}


def headline_with_terrains(rows: list[dict], method: str = "cart", n_boot: int = 1000) -> dict:
    out = headline(rows, method, n_boot=n_boot)
    out["per_terrain"] = {t: headline([r for r in rows if r["terrain"] == t], method, n_boot=n_boot)
                          for t in dict.fromkeys(r["terrain"] for r in rows)}
    lo = out.get("success_gain_ci95", [float("nan")])[0]
    checks = {**{k: out.get(k) for k in TARGETS if k in out}, "success_gain_ci95_lo": lo}
    out["targets_met"] = {k: bool(v is not None and np.isfinite(v) and (v >= b if op == ">=" else v > b if op == ">"
                                                                          else v <= b))
                          for k, (op, b) in TARGETS.items() for v in [checks.get(k)]}
    worse = [t for t, h in out["per_terrain"].items() if h and h["success_gain_ci95"][1] < 0]
    out["terrains_significantly_worse"] = worse
    return out
