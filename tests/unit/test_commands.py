import math

import numpy as np
import pytest

from envs.commands import HEADING_GAIN, MAX_YAW_RATE_COMMAND, command_inputs, draw_command, heading_loop_command
from envs.rewards import THESIS_WEIGHTS, thesis_reward_parts


@pytest.mark.parametrize("error,gain,expected", [
    (0.0, 2.0, 0.0),
    (0.1, 2.0, -0.2),  # left of the course: turn right
    (-0.05, 3.0, 0.15),
    (1.0, 2.0, -0.5),  # clipped at the bound
    (-1.0, 2.0, 0.5),
    (2 * math.pi + 0.1, 2.0, -0.2),  # wrapped first
])
def test_heading_loop_command_for_a_known_heading_error(error, gain, expected):
    assert heading_loop_command(error, gain=gain, max_rate=0.5) == pytest.approx(expected)


def test_heading_loop_defaults_are_the_documented_ones():
    assert heading_loop_command(0.01) == pytest.approx(-HEADING_GAIN * 0.01)
    assert heading_loop_command(3.0) == pytest.approx(-MAX_YAW_RATE_COMMAND)


def test_command_inputs_are_forward_no_sideways_and_the_yaw_rate():
    assert command_inputs(0.25) == (1.0, 0.0, 0.25)


def _parts(yaw_rate, command):
    zeros = np.zeros((4, 3))
    return thesis_reward_parts(np.zeros(3), np.array([0.0, 0.0, yaw_rate]), zeros, zeros, zeros, 0.0, 0.0, command)


@pytest.mark.parametrize("yaw_rate,command", [(0.0, 0.0), (0.3, 0.0), (0.5, 0.5), (0.2, 0.5), (-0.4, 0.1)])
def test_yaw_rate_term_tracks_the_command(yaw_rate, command):
    expected = THESIS_WEIGHTS["angular_velocity"] * math.exp(-15 * (yaw_rate - command) ** 2)
    assert _parts(yaw_rate, command)["angular_velocity"] == pytest.approx(expected)


def test_yaw_rate_term_is_the_thesis_one_without_a_command_and_best_on_it():
    assert _parts(0.3, 0.0)["angular_velocity"] == pytest.approx(0.05 * math.exp(-15 * 0.09))
    assert _parts(0.5, 0.5)["angular_velocity"] == pytest.approx(0.05)  # on the command: the full weight
    assert _parts(0.0, 0.5)["angular_velocity"] < _parts(0.4, 0.5)["angular_velocity"]


def test_draw_command_is_seeded_and_covers_every_mode():
    draws = [draw_command(np.random.default_rng(seed), turn_probability=0.5, loop_probability=0.25, max_turn_rate=0.6)
             for seed in range(200)]
    again = [draw_command(np.random.default_rng(seed), turn_probability=0.5, loop_probability=0.25, max_turn_rate=0.6)
             for seed in range(200)]
    assert draws == again
    counts = {mode: sum(m == mode for m, _ in draws) for mode in ("turn", "loop", "straight")}
    assert 70 < counts["turn"] < 130 and 25 < counts["loop"] < 75 and 25 < counts["straight"] < 75
    rates = [rate for mode, rate in draws if mode == "turn"]
    assert max(rates) <= 0.6 and min(rates) >= -0.6 and max(rates) > 0.4 and min(rates) < -0.4


@pytest.mark.parametrize("settings,message", [
    ({"heading_gain": -1.0}, "at least 0"),
    ({"turn_probability": 0.7, "loop_probability": 0.5}, "sum to at most 1"),
    ({"heading_gain": 0.0, "loop_probability": 0.5}, "needs heading_gain"),
])
def test_bad_command_settings_are_refused_by_the_env_and_the_pretraining_config(settings, message):
    from envs import A1TerrainEnv
    from poet.learner.pretrain import PretrainConfig

    with pytest.raises(ValueError, match=message):
        PretrainConfig(**settings)
    env = A1TerrainEnv(max_steps=5)
    try:
        with pytest.raises(ValueError, match=message):
            env.configure(**settings)
    finally:
        env.close()
