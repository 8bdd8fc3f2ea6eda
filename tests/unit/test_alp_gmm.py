"""ALP-GMM's rules on hand-made numbers."""

import numpy as np

from poet.curricula.teachers.alp_gmm import Mixture, absolute_learning_progress, draw_from_mixture, fit_mixture


def test_alp_is_the_return_change_against_the_nearest_earlier_task():
    tasks = [[0.0] * 8, [0.5] * 8, [1.0] * 8, [0.2] * 8, [0.8] * 8, [0.6] * 8]
    returns = [10.0, 20.0, 30.0, 12.0, 28.0, 24.0]
    # Nearest to 0.53 everywhere is the 0.5 task (return 20): |26 - 20| = 6.
    assert absolute_learning_progress([0.53] * 8, 26.0, tasks, returns) == 6.0
    assert absolute_learning_progress([0.95] * 8, 25.0, tasks, returns) == 5.0  # against the 1.0 task (30)
    # With at most 5 earlier tasks there is no progress yet (the reference code's bootstrap).
    assert absolute_learning_progress([0.55] * 8, 26.0, tasks[:5], returns[:5]) == 0.0


def test_a_sequence_of_tasks_gives_its_alps():
    tasks, returns, alps = [], [], []
    sequence = [([0.1 * i] + [0.0] * 7, 5.0 + i) for i in range(6)] + [([0.52] + [0.0] * 7, 12.0),
                                                                      ([0.05] + [0.0] * 7, 4.0)]
    for task, r in sequence:
        alps.append(absolute_learning_progress(task, r, tasks, returns))
        tasks.append(task)
        returns.append(r)
    # The 7th task (0.52) is nearest the 0.5 task (return 10): ALP 2; the 8th (0.05) nearest 0.0 (return 5,
    # first on the tie with 0.1): ALP 1.
    assert alps == [0.0] * 6 + [2.0, 1.0]


def test_tasks_come_from_the_component_with_learning_progress():
    means = [[0.1] * 8 + [0.0], [0.9] * 8 + [3.0]]  # only the second has ALP
    covariances = [(np.eye(9) * 1e-4).tolist()] * 2
    mixture = Mixture([0.5, 0.5], means, covariances)
    rng = np.random.default_rng(0)
    draws = np.array([draw_from_mixture(mixture, rng) for _ in range(50)])
    assert draws.shape == (50, 8) and np.all(np.abs(draws - 0.9) < 0.1)
    # Components without positive ALP are drawn uniformly.
    flat = Mixture([0.5, 0.5], [[0.1] * 8 + [0.0], [0.9] * 8 + [-1.0]], covariances)
    draws = np.array([draw_from_mixture(flat, rng) for _ in range(200)])
    assert 50 < np.sum(draws[:, 0] < 0.5) < 150
    assert np.all((draws >= 0) & (draws <= 1))


def test_the_mixture_is_chosen_by_aic_and_is_seeded():
    rng = np.random.default_rng(1)
    blobs = np.vstack([rng.normal(0.2, 0.02, (60, 3)), rng.normal(0.8, 0.02, (60, 3))])
    mixture = fit_mixture(blobs, components=range(1, 3), seed=3)
    assert len(mixture.weights) == 2  # two blobs: AIC prefers 2 components to 1
    assert sorted(round(m[0], 1) for m in mixture.means) == [0.2, 0.8]
    one_blob = fit_mixture(blobs[:60], components=range(1, 3), seed=3)
    assert len(one_blob.weights) == 1  # one blob: a second component does not pay for its parameters
    assert fit_mixture(blobs, components=range(1, 5), seed=3) == fit_mixture(blobs, components=range(1, 5), seed=3)
