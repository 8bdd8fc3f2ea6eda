"""Interval estimates over runs (Agarwal et al. 2021, with ``rliable``): stratified bootstrap of any
aggregate, the interquartile mean per point, the probability of improvement.  Every random choice is seeded.
"""

from __future__ import annotations

import warnings

import numpy as np

IQM_REPS = 10_000  # rliable's default is 50000; a fifth of the time (docs/comparisons.md)

IMPROVEMENT_REPS = 2_000  # each replicate is one Mann-Whitney statistic per terrain


def bootstrap(score_dict: dict, func, *, reps: int, seed: int):
    """``rliable.library.get_interval_estimates`` (95% percentile intervals, runs resampled within each
    terrain), seeded.

    rliable 1.2.0's stratified bootstraps draw their indices from NumPy's
    global generator whatever ``random_state`` says, so the global generator
    is seeded for the call and put back as it was after it.
    """
    from rliable import library as rly

    saved = np.random.get_state()
    np.random.seed(seed)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FutureWarning)  # arch: RandomState is deprecated
            return rly.get_interval_estimates(score_dict, func, reps=reps, random_state=np.random.RandomState(seed))
    finally:
        np.random.set_state(saved)


def probability_of_improvement(scores_x, scores_y) -> float:
    """P(X > Y) + P(X = Y) / 2 over pairs of runs, averaged over terrains: rliable's
    ``metrics.probability_of_improvement`` (the Mann-Whitney U over runs per terrain), vectorised, since the
    bootstrap calls it thousands of times.  ``scores_x`` (runs_x, terrains), ``scores_y`` (runs_y, terrains)."""
    x, y = np.asarray(scores_x)[:, None, :], np.asarray(scores_y)[None, :, :]
    return float(np.mean((x > y) + 0.5 * (x == y)))


def iqm(scores) -> float:
    """The interquartile mean of all of ``scores``: rliable's ``metrics.aggregate_iqm`` (SciPy's
    ``trim_mean(scores, 0.25, axis=None)``), the same partition and the same mean, without SciPy's per-call
    checks, which cost more than the mean itself when the bootstrap calls it 10,000 times per algorithm."""
    flat = np.asarray(scores, dtype=np.float64).ravel()
    cut = int(0.25 * flat.size)
    return float(np.mean(np.partition(flat, (cut, flat.size - cut - 1))[cut:flat.size - cut]))


def iqm_per_point(scores):
    """The IQM of (runs, terrains, points) scores at each point: an array (points,).

    rliable's ``metrics.aggregate_iqm`` of ``scores[..., point]`` for every
    point, in one call (the bootstrap calls it once per replicate)."""
    from scipy.stats import trim_mean

    scores = np.asarray(scores)
    return trim_mean(scores.reshape(-1, scores.shape[-1]), proportiontocut=0.25, axis=0)
