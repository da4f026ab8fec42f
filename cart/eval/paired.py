"""Paired comparisons: methods drive identical courses, so compare them course by course.

Trial i of a scenario is the same course for every method, so the difference of two
methods on it removes the course's own difficulty from the comparison. The paired
bootstrap resamples courses (pairs), not each method's trials independently.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

Statistic = Callable[[np.ndarray, np.ndarray], float]


def success_gain_pts(a: np.ndarray, b: np.ndarray) -> float:
    """Success-rate points of ``a`` above ``b`` (inputs are 0/1 per course)."""
    return float(100.0 * np.mean(a - b))


def mean_difference(a: np.ndarray, b: np.ndarray) -> float:
    """mean(a - b), in the inputs' units (e.g. metres walked before a fall or the course's end)."""
    return float(np.mean(a - b))


def mean_ratio(a: np.ndarray, b: np.ndarray) -> float:
    """mean(a) / mean(b): below 1 when ``a`` is lower (e.g. less angular-rate variance)."""
    den = float(np.mean(b))
    return float(np.mean(a)) / den if den > 0 else float("nan")


def paired_bootstrap(a: np.ndarray, b: np.ndarray, statistic: Statistic, rng: np.random.Generator,
                     n: int = 1000, q: float = 0.95) -> tuple[float, float, float]:
    """(statistic, lower, upper): percentile interval over courses resampled as pairs."""
    return clustered_bootstrap(np.asarray(a, dtype=float)[:, None], np.asarray(b, dtype=float)[:, None],
                               statistic, rng, n, q)


def clustered_bootstrap(a: np.ndarray, b: np.ndarray, statistic: Statistic, rng: np.random.Generator,
                        n: int = 1000, q: float = 0.95) -> tuple[float, float, float]:
    """(statistic, lower, upper) over pairs that come in clusters: ``a`` and ``b`` are [cluster, member]
    (NaN where a cluster has no pair in that place). Whole clusters are resampled, so pairs that share a
    course (the courses of several independently trained models) share its draw, and the interval is not
    narrowed as if they were independent courses. One member per cluster is the paired bootstrap."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    keep = np.isfinite(a) & np.isfinite(b)
    used = keep.any(axis=1)
    a, b, keep = a[used], b[used], keep[used]
    if a.shape[0] == 0:
        return float("nan"), float("nan"), float("nan")

    def value(clusters: np.ndarray) -> float:
        pick = keep[clusters]
        return statistic(a[clusters][pick], b[clusters][pick])

    idx = rng.integers(0, a.shape[0], size=(n, a.shape[0]))
    values = np.array([value(i) for i in idx])
    values = values[np.isfinite(values)]
    whole = value(np.arange(a.shape[0]))
    if values.size == 0:
        return whole, float("nan"), float("nan")
    return whole, float(np.quantile(values, (1 - q) / 2)), float(np.quantile(values, (1 + q) / 2))


def course_key(row: dict) -> tuple[str, float, int]:
    return row["terrain"], float(row["difficulty"]), int(row["trial"])


def pairs(rows: list[dict], method: str, baseline: str, key: str) -> tuple[np.ndarray, np.ndarray]:
    """``key`` of ``method`` and ``baseline`` on the courses both drove, in one order."""
    a = {course_key(r): float(r[key]) for r in rows if r["method"] == method}
    b = {course_key(r): float(r[key]) for r in rows if r["method"] == baseline}
    common = sorted(set(a) & set(b))
    return np.array([a[c] for c in common]), np.array([b[c] for c in common])


def paired_comparison(rows: list[dict], method: str, baseline: str, rng: np.random.Generator,
                      n_boot: int = 1000) -> dict:
    """Success gain (points) and angular-rate-variance ratio of ``method`` over ``baseline``
    with paired 95 % CIs and whether each differs significantly (the CI excludes 0 or 1);
    where the rows hold ``distance``, also the metres walked further before a fall (or the
    course's end): progress on courses that neither method crosses, which success cannot show."""
    sa, sb = pairs(rows, method, baseline, "success")
    gain, glo, ghi = paired_bootstrap(sa, sb, success_gain_pts, rng, n_boot)
    va, vb = pairs(rows, method, baseline, "angular_rate_var")
    ratio, rlo, rhi = paired_bootstrap(va, vb, mean_ratio, rng, n_boot)
    out = {"courses": int(sa.size), "success_gain_pts": gain, "success_gain_ci95": [glo, ghi],
           "success_significant": bool(glo > 0 or ghi < 0),
           "rate_var_ratio": ratio, "rate_var_ratio_ci95": [rlo, rhi],
           "rate_var_significant": bool(rlo > 1 or rhi < 1)}
    if rows and all("distance" in r for r in rows):
        da, db = pairs(rows, method, baseline, "distance")
        dist, dlo, dhi = paired_bootstrap(da, db, mean_difference, rng, n_boot)
        out.update(distance_gain_m=dist, distance_gain_ci95=[dlo, dhi], distance_significant=bool(dlo > 0 or dhi < 0))
    return out


def verdict(cmp: dict, method: str, baseline: str) -> str:
    """One sentence for summary.md."""
    g, (glo, ghi) = cmp["success_gain_pts"], cmp["success_gain_ci95"]
    r, (rlo, rhi) = cmp["rate_var_ratio"], cmp["rate_var_ratio_ci95"]
    s = ("significantly higher" if glo > 0 else "significantly lower" if ghi < 0 else "not significantly different")
    v = ("significantly lower" if rhi < 1 else "significantly higher" if rlo > 1 else "not significantly different")
    text = (f"{method} vs {baseline} over {cmp['courses']} paired courses: success {g:+.1f} points "
            f"(95 % CI {glo:+.1f} to {ghi:+.1f}), {s}; angular-rate variance x{r:.2f} ({rlo:.2f}-{rhi:.2f}), {v}")
    if "distance_gain_m" in cmp:
        d, (dlo, dhi) = cmp["distance_gain_m"], cmp["distance_gain_ci95"]
        w = ("significantly further" if dlo > 0 else "significantly shorter" if dhi < 0
             else "not significantly different")
        text += f"; distance walked {d:+.2f} m ({dlo:+.2f} to {dhi:+.2f}), {w}"
    return text + "."
