from __future__ import annotations

import numpy as np
import pytest

from cart.eval import metrics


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
    assert metrics.average_improvement([0.5, 0.25], 0.2) == pytest.approx(40.0)
    assert metrics.average_improvement([1.0], 1.0) == 0.0
    assert metrics.average_improvement([1.0], 1.5) == pytest.approx(-50.0)  # worse than the baseline
    with pytest.raises(ValueError):
        metrics.average_improvement([], 1.0)
