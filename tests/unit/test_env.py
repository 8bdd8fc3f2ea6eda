import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import envs
from envs import (
    FOOT_CONTACT_SLICE,
    FOOT_CONTACTS_VERSION,
    OBSERVATION_SIZE,
    OBSERVATION_SLICES,
    OBSERVATION_VERSION,
    PROPRIOCEPTIVE_SIZE,
    A1TerrainEnv,
)
from envs.a1 import EPISODE_STEPS
from envs.commands import HEADING_GAIN
from envs.rewards import THESIS_WEIGHTS
from poet.learner.rollout import ZeroPolicy, run_episode

ROUGH = [0.5, 0.5, 0.3, 0.4, 0.4, 0.5, 0.2, 0.5]


def rollout_observations(env, seed, steps=150, options=None):
    observation, _ = env.reset(seed=seed, options=options)
    rng = np.random.default_rng(seed)
    observations = [observation]
    for _ in range(steps):
        observation, _, terminated, _, _ = env.step(rng.uniform(-0.3, 0.3, 16))
        observations.append(observation)
        if terminated:
            break
    return np.array(observations)


def test_gymnasium_env_checker():
    env = A1TerrainEnv()
    check_env(env, skip_render_check=True)
    env.close()


def test_gymnasium_env_checker_with_foot_contacts():
    env = A1TerrainEnv(foot_contacts=True)
    assert env.observation_space.shape == (47,) and env.observation_version == FOOT_CONTACTS_VERSION
    check_env(env, skip_render_check=True)
    env.close()


def test_foot_contacts_follow_the_other_values_and_change_none_of_them():
    plain, touching = A1TerrainEnv(encoding=ROUGH), A1TerrainEnv(encoding=ROUGH)
    touching.configure(foot_contacts=True)
    without, with_contacts = rollout_observations(plain, 3), rollout_observations(touching, 3)
    assert with_contacts.shape == (without.shape[0], 47)
    np.testing.assert_array_equal(with_contacts[:, :OBSERVATION_SIZE], without)  # the same episode, bit for bit
    assert set(np.unique(with_contacts[:, FOOT_CONTACT_SLICE])) == {0.0, 1.0}
    assert np.all(with_contacts[0, FOOT_CONTACT_SLICE] == 0.0)  # spawned above the ground
    # Stepping in place on flat ground (the generators alone), the feet touch down in diagonal pairs: a trot.
    touching.reset(seed=0, options={"encoding": (0.0,) * 8, "terrain_seed": 0})
    patterns = [tuple(touching.step(np.zeros(16))[0][FOOT_CONTACT_SLICE]) for _ in range(240)]
    common = sorted(set(patterns), key=patterns.count)[-2:]
    assert sorted(common) == [(0, 1, 1, 0), (1, 0, 0, 1)] and sum(map(patterns.count, common)) > 0.6 * len(patterns)
    touching.configure(foot_contacts=False)
    assert touching.reset(seed=0)[0].shape == (OBSERVATION_SIZE,) and touching.observation_version == OBSERVATION_VERSION
    plain.close()
    touching.close()


def test_a_wider_stance_moves_every_foot_out_alone_and_a_bad_one_changes_nothing():
    from envs import EnvSettingsError
    from envs.pmtg import NOMINAL_FEET, nominal_feet

    wide = nominal_feet(0.02)
    np.testing.assert_array_equal(nominal_feet(0.0), NOMINAL_FEET)
    np.testing.assert_allclose(np.abs(wide[:, 1]) - np.abs(NOMINAL_FEET[:, 1]), 0.02)  # out, on both sides
    np.testing.assert_array_equal(wide[:, [0, 2]], NOMINAL_FEET[:, [0, 2]])
    plain, widened = A1TerrainEnv(encoding=ROUGH), A1TerrainEnv(encoding=ROUGH)
    widened.configure(stance_widening=0.02)
    narrow, wider = rollout_observations(plain, 3), rollout_observations(widened, 3)
    assert not np.array_equal(narrow[0], wider[0])  # it stands on other joint angles from the start
    built = A1TerrainEnv(encoding=ROUGH, stance_widening=0.02)
    np.testing.assert_array_equal(rollout_observations(built, 3), wider)
    for bad in (0.2, float("nan"), "wide", True):
        with pytest.raises(EnvSettingsError, match="stance_widening must be a number"):
            widened.configure(stance_widening=bad)
        assert widened.stance_widening == 0.02
    np.testing.assert_array_equal(rollout_observations(widened, 3), wider)
    widened.configure(stance_widening=0.0)
    np.testing.assert_array_equal(rollout_observations(widened, 3), narrow)
    with pytest.raises(EnvSettingsError, match="stance_widening"):
        A1TerrainEnv(stance_widening=-0.06)
    for env in (plain, widened, built):
        env.close()


def test_registered_with_gymnasium():
    import gymnasium

    env = gymnasium.make(envs.ENV_ID, max_steps=5)
    observation, _ = env.reset(seed=0)
    assert observation.shape == (OBSERVATION_SIZE,)
    env.close()


def test_observation_layout_and_version(flat_env):
    assert OBSERVATION_VERSION == "a1-pmtg-obs-v3"
    assert OBSERVATION_SIZE == 43 and PROPRIOCEPTIVE_SIZE == 29
    sizes = {name: s.stop - s.start for name, s in OBSERVATION_SLICES.items()}
    assert sizes == {
        "joint_angles": 12, "joint_velocities": 12, "roll": 1, "pitch": 1, "roll_rate": 1,
        "pitch_rate": 1, "yaw_rate": 1, "phase": 8, "base_velocity": 3, "command": 3,
    }
    observation, _ = flat_env.reset(seed=0)
    # Forward, no sideways speed, and the heading loop's yaw rate: 0 when facing the target.
    np.testing.assert_allclose(observation[OBSERVATION_SLICES["command"]], [1, 0, 0])
    np.testing.assert_allclose(observation[OBSERVATION_SLICES["joint_angles"]], flat_env.nominal_angles, atol=1e-6)
    phase = observation[OBSERVATION_SLICES["phase"]].reshape(4, 2)
    np.testing.assert_allclose(np.hypot(phase[:, 0], phase[:, 1]), 1.0, atol=1e-6)
    np.testing.assert_allclose(phase[:, 0], [1, -1, -1, 1], atol=1e-6)  # trot: diagonal legs in phase
    for _ in range(30):
        observation, _, _, _, info = flat_env.step(np.zeros(16))
    client, robot = flat_env.client, flat_env.robot
    roll, pitch, _ = client.getEulerFromQuaternion(client.getBasePositionAndOrientation(robot)[1])
    assert observation[OBSERVATION_SLICES["roll"]][0] == pytest.approx(roll, abs=1e-6)
    assert observation[OBSERVATION_SLICES["pitch"]][0] == pytest.approx(pitch, abs=1e-6)
    joint_states = client.getJointStates(robot, flat_env.joint_ids)
    np.testing.assert_allclose(observation[12:24], [s[1] for s in joint_states], rtol=1e-5, atol=1e-5)


def test_zero_action_stands_for_a_whole_episode_on_flat(flat_env):
    result = run_episode(flat_env, ZeroPolicy(), seed=0)
    assert result.steps == EPISODE_STEPS == 420
    assert not result.fell
    assert abs(result.distance) < 0.5  # steps in place
    assert set(result.reward_parts) == set(THESIS_WEIGHTS)
    assert result.reward == pytest.approx(sum(result.reward_parts.values()))
    assert 0.02 * 420 < result.reward < 0.125 * 420  # every step earns part of the 0.115 maximum


def test_swapped_taller_terrain_holds_the_robot():
    env = A1TerrainEnv()  # the shape starts as flat ground
    env.reset(seed=0)
    stairs = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.6]  # 5 cm risers, 0.675 m treads
    env.reset(seed=0, options={"encoding": stairs, "terrain_seed": 0})
    client = env.client
    heights = env.terrain_cache.get(stairs, 0)
    # Ray casts find the swapped-in heights where they are, not re-centred.
    profile = heights[0]
    inside_treads = [c for c in range(1, 255) if profile[c - 1] == profile[c] == profile[c + 1]]
    for column in inside_treads[::20]:
        x = (column - 127.5) * 0.025
        hit = client.rayTest([x, 0.3, 5.0], [x, 0.3, -5.0])[0]
        assert hit[0] == env.terrain_body
        assert hit[3][2] == pytest.approx(float(profile[column]), abs=1e-5)
    # Stand the robot on the fourth tread up (0.2 m) and step in place for a whole episode.
    top = (128 + 4 * 27 - 127.5) * 0.025
    ground = float(env.terrain_height(np.array([top - 0.3, top, top + 0.3]), 0.0).max())
    assert env.terrain_height(top, 0.0) == pytest.approx(0.2)
    client.resetBasePositionAndOrientation(env.robot, [top, 0.0, ground + 0.3], [0, 0, 0, 1])
    env._previous_position = np.array([top, 0.0, ground + 0.3])
    lowest_clearance = np.inf
    for _ in range(EPISODE_STEPS):
        _, _, terminated, _, info = env.step(np.zeros(16))
        x, y, z = info["base_position"]
        lowest_clearance = min(lowest_clearance, z - float(env.terrain_height(x, y)))
        assert not terminated
    assert lowest_clearance > 0.15
    env.close()


def test_episode_is_a_function_of_its_seed():
    env = A1TerrainEnv(random_pushes=True, randomize_friction=True)
    first = rollout_observations(env, seed=1)
    rollout_observations(env, seed=2, options={"encoding": ROUGH, "terrain_seed": 3})
    again = rollout_observations(env, seed=1, options={"encoding": [0.0] * 8, "terrain_seed": 0})
    assert np.array_equal(first, again)
    other = rollout_observations(env, seed=3, options={"encoding": [0.0] * 8})
    assert not np.array_equal(first[: len(other)], other[: len(first)])
    env.close()
    fresh = A1TerrainEnv(random_pushes=True, randomize_friction=True)
    assert np.array_equal(first, rollout_observations(fresh, seed=1))
    fresh.close()


def test_terrain_seed_none_comes_from_the_episode_seed():
    env = A1TerrainEnv(encoding=ROUGH, terrain_seed=None)
    env.reset(seed=5)
    key_5 = env._terrain_key
    env.reset(seed=6)
    assert env._terrain_key != key_5
    env.reset(seed=5)
    assert env._terrain_key == key_5
    env.close()


def test_friction_randomisation_range_and_fixed_friction():
    env = A1TerrainEnv(randomize_friction=True, max_steps=1)
    frictions = []
    for seed in range(20):
        _, info = env.reset(seed=seed)
        frictions.append(info["foot_friction"])
        toe_friction = env.client.getDynamicsInfo(env.robot, env.toe_ids[0])[1]
        assert toe_friction == pytest.approx(info["foot_friction"])
    assert 0.4 <= min(frictions) and max(frictions) <= 0.8 and np.std(frictions) > 0.05
    _, info = env.reset(seed=0, options={"foot_friction": 0.55})
    assert info["foot_friction"] == 0.55
    env.close()


def test_strong_push_moves_the_robot_sideways():
    quiet = A1TerrainEnv(max_steps=120)
    pushed = A1TerrainEnv(max_steps=120, push_force=2000.0, push_time=1.0)
    quiet_result = run_episode(quiet, ZeroPolicy(), seed=0)
    quiet_y = quiet.client.getBasePositionAndOrientation(quiet.robot)[0][1]
    pushed.reset(seed=0)
    velocity_y = []
    for _ in range(120):
        _, _, terminated, _, info = pushed.step(np.zeros(16))
        velocity_y.append(pushed.client.getBaseVelocity(pushed.robot)[0][1])
        if terminated:
            break
    # 2000 N for 1/240 s on ~12 kg is ~0.7 m/s of sideways velocity at t = 1 s.
    assert max(velocity_y[58:64]) > 0.3
    assert abs(quiet_y) < 0.1 and not quiet_result.fell
    quiet.close()
    pushed.close()


def test_random_strong_push_is_drawn_from_the_episode_seed():
    env = A1TerrainEnv(strong_push_probability=1.0)
    draws = []
    for seed in range(6):
        env.reset(seed=seed)
        draws.append((env._push_step, tuple(env._strong_push)))
        # At least 1 s from either end of the 7 s episode, sideways, full force.
        assert 240 <= env._push_step <= 6 * 240
        assert env._strong_push[0] == 0 and abs(env._strong_push[1]) == 4000.0 and env._strong_push[2] == 0
    env.reset(seed=2)
    assert (env._push_step, tuple(env._strong_push)) == draws[2]
    assert len({step for step, _ in draws}) > 1 and len({push[1] for _, push in draws}) == 2
    # The kick happens: the base gets over 1 m/s of sideways speed right after it.
    env.reset(seed=0)
    push_action = env._push_step // 4
    speeds = []
    for _ in range(push_action + 3):
        env.step(np.zeros(16))
        speeds.append(abs(env.client.getBaseVelocity(env.robot)[0][1]))
    assert max(speeds[:push_action - 1]) < 0.5 and max(speeds[push_action:]) > 1.0
    # Probability 0 (the default) leaves the episode exactly as before.
    env.configure(strong_push_probability=0.0)
    np.testing.assert_array_equal(rollout_observations(env, seed=3, steps=30),
                                  rollout_observations(A1TerrainEnv(), seed=3, steps=30))
    env.close()


def test_random_pushes_and_payload_change_the_motion():
    plain = rollout_observations(A1TerrainEnv(), seed=4, steps=60)
    pushed = rollout_observations(A1TerrainEnv(random_pushes=True), seed=4, steps=60)
    heavy_env = A1TerrainEnv(payload=3.0)
    heavy = rollout_observations(heavy_env, seed=4, steps=60)
    assert heavy_env.client.getDynamicsInfo(heavy_env.robot, -1)[0] == pytest.approx(heavy_env.base_mass + 3.0)
    common = min(len(plain), len(pushed), len(heavy))
    assert not np.allclose(plain[:common], pushed[:common]) and not np.allclose(plain[:common], heavy[:common])


def test_nan_action_ends_the_episode_as_a_fall(flat_env):
    flat_env.reset(seed=0)
    action = np.zeros(16)
    action[3] = np.nan
    _, reward, terminated, truncated, info = flat_env.step(action)
    assert terminated and not truncated and info["fell"] and reward == 0.0
    flat_env.reset(seed=0)
    action[3] = np.inf
    assert flat_env.step(action)[2]


def test_falling_over_terminates(flat_env):
    flat_env.reset(seed=0)
    client = flat_env.client
    client.resetBasePositionAndOrientation(
        flat_env.robot, [0, 0, 0.4], client.getQuaternionFromEuler([1.3, 0, 0])
    )
    _, _, terminated, truncated, info = flat_env.step(np.zeros(16))
    assert terminated and info["fell"] and not truncated


def test_energy_reward_parts():
    env = A1TerrainEnv(reward="energy", max_steps=30)
    result = run_episode(env, ZeroPolicy(), seed=0)
    assert set(result.reward_parts) == {"velocity_tracking", "survival", "energy"}
    assert result.reward_parts["energy"] < 0 < result.reward_parts["survival"]
    env.close()


@pytest.mark.parametrize(
    "kwargs,message",
    [
        ({"reward": "speed"}, "unknown reward"),
        ({"encoding": [0.0] * 7}, "must have 8 values"),
        ({"push_force": 10.0}, "go together"),
    ],
)
def test_bad_constructor_arguments(kwargs, message):
    with pytest.raises(ValueError, match=message):
        A1TerrainEnv(**kwargs)


def test_bad_reset_options(flat_env):
    with pytest.raises(ValueError, match="unknown reset options"):
        flat_env.reset(seed=0, options={"terrain": 1})
    with pytest.raises(ValueError, match="entry 0"):
        flat_env.reset(seed=0, options={"encoding": [float("nan")] + [0.0] * 7})


def test_render_frame(flat_env):
    flat_env.reset(seed=0)
    frame = flat_env.render(width=64, height=48)
    assert frame.shape == (48, 64, 3) and frame.dtype == np.uint8 and frame.std() > 1


def test_spawn_stands_clear_of_the_terrain():
    from terrains import default_test_set, layer_parameters

    env = A1TerrainEnv()
    for terrain in default_test_set():
        env.reset(seed=0, options={"encoding": terrain["encoding"], "terrain_seed": terrain["seed"]})
        touching = env.client.getClosestPoints(env.robot, env.terrain_body, distance=0.0)
        assert not touching, terrain["name"]
        # But close: the robot stands on it, not dropped from a height (the spawn footprint reaches past
        # the feet, so on stairs the next tread up may lift it by one rise).
        rise = layer_parameters(terrain["encoding"])["stairs_rise_m"]
        near = env.client.getClosestPoints(env.robot, env.terrain_body, distance=0.05 + rise)
        assert near, terrain["name"]
    env.close()


@pytest.mark.parametrize("yaw,target,command", [
    (0.1, 0.0, -0.2),  # 0.1 rad left of the course: turn right at gain 2 x 0.1
    (-0.2, 0.0, 0.4),
    (0.4, 0.0, -0.5),  # clipped at the loop's bound
    (0.3, 0.5, 0.4),
    (3.0, -3.0, 0.5),  # 6 rad wraps to 6 - 2 pi = -0.28: turn left, clipped
])
def test_heading_loop_command_in_the_observation_at_a_yaw_set_at_reset(flat_env, yaw, target, command):
    flat_env.configure(target_heading=target, heading_gain=2.0, max_yaw_rate_command=0.5)
    try:
        observation, info = flat_env.reset(seed=0, options={"yaw": yaw})
        client = flat_env.client
        assert client.getEulerFromQuaternion(client.getBasePositionAndOrientation(flat_env.robot)[1])[2] == pytest.approx(yaw)
        error = (yaw - target + np.pi) % (2 * np.pi) - np.pi
        assert info["heading_error"] == pytest.approx(error, abs=1e-9)
        assert abs(info["heading_error"]) <= np.pi
        assert observation[OBSERVATION_SLICES["command"]][2] == pytest.approx(command, abs=1e-6)
        assert info["yaw_rate_command"] == pytest.approx(command, abs=1e-9) and info["command_mode"] == "loop"
    finally:
        flat_env.configure(target_heading=0.0)


def test_a_constant_yaw_rate_command_turns_the_commanded_heading(flat_env):
    flat_env.configure(heading_gain=0.0, yaw_rate_command=0.3)
    try:
        observation, info = flat_env.reset(seed=0)
        assert info["command_mode"] == "turn"
        for _ in range(60):
            observation, _, _, _, info = flat_env.step(np.zeros(16))
    finally:
        flat_env.configure(heading_gain=HEADING_GAIN, yaw_rate_command=0.0)
    np.testing.assert_allclose(observation[OBSERVATION_SLICES["command"]], [1, 0, 0.3], atol=1e-6)
    # After 1 s the commanded heading is 0.3 rad: a robot stepping in place lags it by 0.3 minus its own turn.
    assert flat_env.commanded_heading(60) == pytest.approx(0.3)
    assert info["unwrapped_heading_error"] == pytest.approx(info["yaw"] - 0.3, abs=1e-9)


def test_training_command_draws_come_from_the_episode_seed(flat_env):
    plain = rollout_observations(flat_env, seed=5, steps=20)
    flat_env.configure(turn_probability=0.5, loop_probability=0.25, max_turn_rate=0.6)
    try:
        draws = []
        for seed in range(40):
            flat_env.reset(seed=seed)
            draws.append((flat_env.command_mode, flat_env._constant_rate))
        again = [(flat_env.reset(seed=seed), flat_env.command_mode)[1] for seed in range(5)]
    finally:
        flat_env.configure(turn_probability=0.0, loop_probability=0.0)
    modes = [mode for mode, _ in draws]
    assert set(modes) == {"turn", "loop", "straight"} and again == modes[:5]
    assert all(abs(rate) <= 0.6 for _, rate in draws) and all(rate == 0 for mode, rate in draws if mode != "turn")
    np.testing.assert_array_equal(rollout_observations(flat_env, seed=5, steps=20), plain)


def test_distance_is_measured_along_the_target_heading(flat_env):
    heading = 0.7
    flat_env.configure(target_heading=heading)
    try:
        flat_env.reset(seed=0)
        for _ in range(40):
            _, _, _, _, info = flat_env.step(np.full(16, 0.2))
    finally:
        flat_env.configure(target_heading=0.0)
    moved = info["base_position"][:2] - flat_env.start_position[:2]
    assert info["distance"] == pytest.approx(moved[0] * np.cos(heading) + moved[1] * np.sin(heading))


def test_start_yaw_range_draws_from_the_episode_seed_and_leaves_other_episodes_alone(flat_env):
    plain = rollout_observations(flat_env, seed=5, steps=20)
    flat_env.configure(start_yaw_range=0.5)
    try:
        yaws = []
        for seed in (1, 2, 1):
            flat_env.reset(seed=seed)
            yaws.append(flat_env.start_yaw)
    finally:
        flat_env.configure(start_yaw_range=0.0)
    assert yaws[0] == yaws[2] != yaws[1] and all(abs(y) <= 0.5 for y in yaws)
    np.testing.assert_array_equal(rollout_observations(flat_env, seed=5, steps=20), plain)


def test_info_carries_the_mechanical_power(flat_env):
    flat_env.reset(seed=0)
    powers = [flat_env.step(np.zeros(16))[4]["power_w"] for _ in range(30)]
    assert all(p >= 0 for p in powers) and max(powers) > 0  # the generators lift the feet: the motors work
