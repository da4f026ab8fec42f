from __future__ import annotations

import numpy as np
import pytest

from cart.eval.statistics import average_improvement
from cart.sim import metrics


def test_mean_var_and_tracking():
    x = np.array([[0.0, 1.0, 2.0], [2.0, 1.0, 4.0]])
    mean, var = metrics.mean_var(x)
    np.testing.assert_allclose(mean, [1.0, 1.0, 3.0])
    np.testing.assert_allclose(var, [1.0, 0.0, 1.0])
    assert metrics.tracking_error(np.array([[1.0, 0.0]]), np.array([[0.0, 0.0]])) == 1.0


def test_slip_distance_and_completion():
    assert metrics.stance_slip(np.full((50, 4), 0.1), dt=0.02) == pytest.approx(0.4)  # 4 feet, 1 s, 0.1 m/s
    assert metrics.distance_in_time(np.array([0.0, 1.0, 2.0]), np.array([0.0, 0.5, 1.5]), 1.0) == 0.5
    assert np.isnan(metrics.completion_time(False, 3.0)) and metrics.completion_time(True, 3.0) == 3.0


def test_average_improvement_matches_the_paper_formula_on_a_hand_example():
    # Baselines 0.50 and 0.25, CART 0.20: ((0.5-0.2)/0.5 + (0.25-0.2)/0.25) / 2 * 100 = (60 + 20) / 2 = 40 %
    assert average_improvement([0.5, 0.25], 0.2) == pytest.approx(40.0)
    assert average_improvement([1.0], 1.0) == 0.0
    assert average_improvement([1.0], 1.5) == pytest.approx(-50.0)  # worse than the baseline
    with pytest.raises(ValueError):
        average_improvement([], 1.0)


def test_episode_metrics_on_a_synthetic_trajectory():
    """A 10 s walk at 0.5 m/s rolling as 0.1 sin(2 pi t): the numbers follow by hand."""
    dt = 0.02
    t = np.arange(500) * dt
    roll = 0.1 * np.sin(2 * np.pi * t)
    roll_rate = 0.2 * np.pi * np.cos(2 * np.pi * t)
    zeros = np.zeros_like(t)
    log = {"t": t, "x": 0.5 * t, "rpy": np.stack([roll, zeros, zeros + 0.3], axis=1),
           "angvel": np.stack([roll_rate, zeros, zeros], axis=1), "slip": np.full((500, 4), 0.05),
           "v_cmd": np.tile([0.5, 0.0], (500, 1)), "v_base": np.tile([0.4, 0.0], (500, 1)),
           "effort": np.full(500, 100.0)}
    m = metrics.episode_metrics(log, dt, success=True, fell=False, distance_horizon=4.0)
    assert m["roll_var"] == pytest.approx(0.1**2 / 2, rel=1e-3)  # whole periods: A^2 / 2
    assert m["roll_rate_var"] == pytest.approx((0.2 * np.pi) ** 2 / 2, rel=1e-3)
    assert m["yaw_mean"] == pytest.approx(0.3) and m["yaw_var"] == pytest.approx(0.0, abs=1e-12)
    assert m["angular_rate_var"] == pytest.approx((0.2 * np.pi) ** 2 / 2 / 3, rel=1e-3)
    assert m["distance"] == pytest.approx(0.5 * t[-1]) and m["distance_in_time"] == pytest.approx(2.0)
    assert m["slip"] == pytest.approx(0.05 * 4 * 500 * dt)  # 4 feet x 10 s x 0.05 m/s
    assert m["tracking_error"] == pytest.approx(0.1) and m["effort"] == 100.0
    assert m["completion_time"] == pytest.approx(t[-1]) and m["success"] and not m["fell"]
