"""poet.analysis.statistics and the bootstrapped aggregates of poet.analysis.comparisons, against rliable's own
functions on seeded random scores: the fast versions must give the same numbers, bit for bit."""

import numpy as np
import pytest
from rliable import metrics

from poet.analysis.comparisons import interval_estimates, performance_profiles
from poet.analysis.statistics import bootstrap, iqm, probability_of_improvement


@pytest.mark.parametrize("shape", [(1,), (2, 3), (3, 12), (5, 60), (3, 432)])
def test_the_iqm_is_rliables_bit_for_bit(shape):
    rng = np.random.default_rng(sum(shape))
    for trial in range(50):
        scores = rng.normal(1.0, 0.5, shape)
        if trial % 3 == 0:  # ties, as distances rounded in test.csv have
            scores = np.round(scores, 1)
        assert iqm(scores) == metrics.aggregate_iqm(scores)


def test_interval_estimates_are_rliables_with_its_own_iqm():
    rng = np.random.default_rng(7)
    matrices = {"a": rng.normal(1.0, 0.3, (3, 12)), "b": rng.normal(1.2, 0.3, (3, 12))}
    ours = interval_estimates(matrices, reps=300, seed=4)
    points, intervals = bootstrap(matrices, lambda x: np.array([metrics.aggregate_iqm(x)]), reps=300, seed=4)
    assert ours == {k: (float(points[k][0]), float(intervals[k][0][0]), float(intervals[k][1][0])) for k in matrices}


def test_performance_profiles_are_the_share_above_each_tau():
    rng = np.random.default_rng(8)
    matrices = {"a": rng.normal(1.0, 0.3, (3, 12)), "b": np.round(rng.normal(1.2, 0.3, (3, 12)), 1)}
    taus = np.linspace(0.0, 2.0, 41)
    ours = performance_profiles(matrices, taus, reps=200, seed=2)
    points, intervals = bootstrap(matrices, lambda s: np.array([np.mean(s > tau) for tau in taus]), reps=200, seed=2)
    for label in matrices:
        np.testing.assert_array_equal(ours[label][0], points[label])
        np.testing.assert_array_equal(ours[label][1], intervals[label][0])
        np.testing.assert_array_equal(ours[label][2], intervals[label][1])
    assert ours["a"][0][0] == 1.0 and ours["a"][0][-1] == np.mean(matrices["a"] > 2.0)


def test_probability_of_improvement_is_rliables():
    rng = np.random.default_rng(9)
    x, y = np.round(rng.normal(1.0, 0.3, (3, 12)), 1), np.round(rng.normal(1.1, 0.3, (4, 12)), 1)
    assert probability_of_improvement(x, y) == pytest.approx(metrics.probability_of_improvement(x, y), abs=1e-12)
