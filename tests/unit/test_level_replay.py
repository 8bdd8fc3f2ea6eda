"""PLR's replay distribution and buffer admission on hand-made numbers."""

import numpy as np
import pytest

from poet.curricula.parts.level_replay import Level, admit, draw_replay, replay_distribution


def test_the_replay_distribution_mixes_rank_and_staleness():
    # Scores rank the levels 2, 1, 3; with temperature 1 the rank weights are 1/2, 1, 1/3 (sum 11/6).
    # Staleness at clock 10: 10 - (4, 8, 10) = (6, 2, 0), shares 3/4, 1/4, 0.  Coefficient 0.5.
    p = replay_distribution([0.2, 0.9, 0.1], [4, 8, 10], 10, temperature=1.0, staleness_coefficient=0.5)
    by_score = np.array([0.5, 1.0, 1 / 3]) / (11 / 6)
    assert p == pytest.approx(0.5 * by_score + 0.5 * np.array([0.75, 0.25, 0.0]))
    assert p.sum() == pytest.approx(1.0)
    # A low temperature puts the score part on the top level; no staleness part: the score part alone.
    cold = replay_distribution([0.2, 0.9, 0.1], [4, 8, 10], 10, temperature=0.1, staleness_coefficient=0.0)
    assert cold[1] == pytest.approx(1 / (1 + 2.0**-10 + 3.0**-10))
    # Ties rank in buffer order; every level as fresh as the clock: the staleness part is uniform.
    tied = replay_distribution([0.5, 0.5], [3, 3], 3, temperature=1.0, staleness_coefficient=1.0)
    assert tied == pytest.approx([0.5, 0.5])
    with pytest.raises(ValueError):
        replay_distribution([], [], 0, temperature=1.0, staleness_coefficient=0.5)


def test_a_new_level_enters_a_full_buffer_only_above_its_lowest():
    levels = [Level(1, 0.3, 0, 5.0), Level(2, 0.1, 0, 5.0)]
    assert admit(levels, Level(3, 0.05, 1, 1.0), capacity=3) == (True, None)  # room
    assert admit(levels, Level(4, 0.05, 1, 1.0), capacity=3) == (False, None)  # not above the lowest (0.05)
    assert admit(levels, Level(5, 0.2, 1, 1.0), capacity=3) == (True, 3)  # replaces the lowest
    assert [lv.env_id for lv in levels] == [1, 2, 5]


def test_replay_draws_distinct_levels_by_the_distribution_and_is_seeded():
    levels = [Level(i, score, 0, 0.0) for i, score in enumerate([0.1, 0.9, 0.5, 0.3])]
    draws = [draw_replay(levels, 2, 5, np.random.default_rng(s), temperature=0.1, staleness_coefficient=0.0)
             for s in range(200)]
    assert all(len(set(d)) == 2 for d in draws)
    assert sum(1 in d for d in draws) == 200  # the top level almost surely
    assert draw_replay(levels, 2, 5, np.random.default_rng(7), temperature=0.1, staleness_coefficient=0.5) == \
        draw_replay(levels, 2, 5, np.random.default_rng(7), temperature=0.1, staleness_coefficient=0.5)
    assert len(draw_replay(levels, 9, 5, np.random.default_rng(0), temperature=1.0, staleness_coefficient=0.5)) == 4
