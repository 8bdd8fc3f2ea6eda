"""Sampling for learnability: its choice of levels and its mix, on hand-made numbers."""

import numpy as np
import pytest

from poet.curricula.teachers.sfl import Settings, mix, top_levels


def test_the_buffer_keeps_the_levels_of_highest_learnability_first_on_ties():
    # p(1 - p) of success rates 0.5, 0.9, 0.5, 0.0, 0.3: 0.25, 0.09, 0.25, 0, 0.21.
    scores = {10: 0.25, 11: 0.09, 12: 0.25, 13: 0.0, 14: 0.21}
    assert top_levels(scores, [10, 11, 12, 13, 14], 3) == [10, 12, 14]
    assert top_levels(scores, [12, 10], 1) == [12]  # a tie goes to the earlier in the pool
    assert top_levels(scores, [13], 5) == [13]  # fewer than keep: all of them


def test_the_mix_draws_distinct_buffer_levels_at_the_buffer_probability():
    rng = np.random.default_rng(0)
    slots = [mix([1, 2, 3, 4, 5, 6, 7, 8], 8, 0.5, rng) for _ in range(2000)]
    share = np.mean([sum(s is not None for s in slot) for slot in slots]) / 8
    assert share == pytest.approx(0.5, abs=0.02)
    assert all(len([s for s in slot if s is not None]) == len({s for s in slot if s is not None}) for slot in slots)
    assert mix([], 4, 1.0, rng) == [None] * 4  # nothing kept yet: all fresh
    assert mix([1, 2], 4, 1.0, rng).count(None) == 2  # the buffer runs out: the rest fresh
    assert mix([1, 2], 3, 0.0, rng) == [None] * 3


@pytest.mark.parametrize("options, message", [
    ({"score_from": "rollouts", "keep": 40, "candidates": 32}, "keep (40) cannot exceed the candidates drawn (32)"),
    ({"buffer_probability": 1.5}, "buffer_probability must be in [0, 1]"),
    ({"buffer_probability": -0.1}, "buffer_probability must be in [0, 1]"),
    ({"score_from": "critic"}, "unknown score_from 'critic'"),
    ({"refresh_every": 0}, "refresh_every must be at least 1"),
])
def test_options_out_of_range_are_refused(options, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)").replace("[", r"\[")):
        Settings(**options)
