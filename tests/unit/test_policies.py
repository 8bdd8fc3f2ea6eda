import json
import zipfile

import numpy as np
import pytest

from envs import OBSERVATION_SIZE
from poet.learner.rollout import run_episode
from policies import PRETRAINED_FLAT, GRUPolicy, Normalizer, PolicyFileError, RunningStats, load_policy, save_policy
from policies.files import atomic_save_npz
from policies.network import (
    NUM_PARAMETERS,
    POLICY_LAYOUT,
    add_foot_contacts,
    grow_hidden,
    hidden_size_of,
    layout_as_json,
    num_parameters,
    unflatten,
)
from tests.helpers import rewrite


def test_parameter_count_and_layout():
    assert NUM_PARAMETERS == 9272
    shapes = dict(POLICY_LAYOUT)
    assert shapes["gru_input"] == (24, 29) and shapes["gru_hidden"] == (24, 8)
    assert shapes["mlp_0"] == (64, 51) and shapes["mlp_1"] == (64, 64) and shapes["mlp_2"] == (16, 64)
    params = np.arange(NUM_PARAMETERS, dtype=np.float64)
    weights = unflatten(params)
    assert weights["gru_input"][0, 0] == 0 and weights["mlp_2"][-1, -1] == NUM_PARAMETERS - 1


def test_the_parameter_count_says_the_hidden_size():
    assert [num_parameters(h) for h in (1, 8, 16)] == [29 * 3 + 3 + 64 * 44 + 64 * 64 + 16 * 64, 9272, 11056]
    assert hidden_size_of(11056) == 16 and hidden_size_of(9272) == 8
    assert dict(zip(("gru_input", "gru_hidden", "mlp_0"), (w.shape for w in unflatten(np.zeros(11056)).values()))) \
        == {"gru_input": (48, 29), "gru_hidden": (48, 16), "mlp_0": (64, 59)}
    for count in (9271, 9273, 0):
        with pytest.raises(ValueError, match="must number 9272"):
            hidden_size_of(count)
    # With foot contacts the first MLP layer reads 4 more values: the count alone no longer says the size.
    assert num_parameters(8, 47) == 9272 + 4 * 64 and hidden_size_of(9528, 47) == 8
    assert num_parameters(18) == num_parameters(17, 47) and hidden_size_of(num_parameters(17, 47), 47) == 17
    with pytest.raises(ValueError, match="43 or 47 values, not 44"):
        num_parameters(8, 44)


@pytest.mark.parametrize("compiled", [True, False])
def test_a_grown_gru_acts_bit_for_bit_as_before_and_its_new_units_stay_silent(compiled):
    params, stats, _ = load_policy(PRETRAINED_FLAT)
    grown = grow_hidden(params, 16)
    assert grown.size == num_parameters(16) and np.count_nonzero(grown) == np.count_nonzero(params)
    old, new = GRUPolicy(params, Normalizer(stats), compiled=compiled), GRUPolicy(grown, Normalizer(stats), compiled=compiled)
    rng = np.random.default_rng(4)
    for _ in range(50):
        observation = stats.mean + rng.normal(size=OBSERVATION_SIZE)
        assert old.act(observation).tobytes() == new.act(observation).tobytes()
    np.testing.assert_array_equal(new.hidden[:8], old.hidden)
    assert np.all(new.hidden[8:] == 0) and np.any(old.hidden != 0)
    with pytest.raises(ValueError, match="can grow from its 16 units up to 64, not to 8"):
        grow_hidden(grown, 8)


def test_the_compiled_step_equals_the_numpy_one_at_another_hidden_size():
    rng = np.random.default_rng(5)
    params = rng.normal(0, 0.3, num_parameters(12))
    compiled, portable = GRUPolicy(params, Normalizer()), GRUPolicy(params, Normalizer(), compiled=False)
    assert compiled.compiled and not portable.compiled
    for _ in range(20):
        x = rng.normal(size=OBSERVATION_SIZE)
        assert compiled.act(x).tobytes() == portable.act(x).tobytes()
    assert compiled.hidden.tobytes() == portable.hidden.tobytes() and compiled.hidden.shape == (12,)


@pytest.mark.parametrize("compiled", [True, False])
def test_foot_contact_inputs_start_silent_and_the_policy_acts_bit_for_bit_as_before(compiled):
    params, stats, _ = load_policy(PRETRAINED_FLAT)
    wide, wide_stats = add_foot_contacts(grow_hidden(params, 12), stats)
    assert wide.size == num_parameters(12, 47) and wide_stats.size == 47 and wide_stats.count == stats.count
    np.testing.assert_array_equal(wide_stats.mean[:43], stats.mean)
    normalizer = Normalizer(wide_stats)
    np.testing.assert_allclose(normalizer.normalize(np.r_[stats.mean, 0, 1, 1, 0])[43:], [-1, 1, 1, -1])
    old = GRUPolicy(grow_hidden(params, 12), Normalizer(stats), compiled=compiled)
    new = GRUPolicy(wide, Normalizer(wide_stats), compiled=compiled)
    assert (old.observation_size, new.observation_size) == (43, 47)
    rng = np.random.default_rng(7)
    for _ in range(50):
        observation = stats.mean + rng.normal(size=OBSERVATION_SIZE)
        contacts = rng.integers(0, 2, size=4).astype(np.float64)
        assert old.act(observation).tobytes() == new.act(np.concatenate([observation, contacts])).tobytes()
    with pytest.raises(ValueError, match="reads 47 observation values, not the 43"):
        add_foot_contacts(wide, wide_stats)


def test_the_compiled_step_equals_the_numpy_one_with_foot_contacts():
    rng = np.random.default_rng(8)
    params, stats = rng.normal(0, 0.3, num_parameters(5, 47)), RunningStats(47)
    compiled, portable = GRUPolicy(params, Normalizer(stats)), GRUPolicy(params, Normalizer(stats), compiled=False)
    for _ in range(20):
        x = rng.normal(size=47)
        assert compiled.act(x).tobytes() == portable.act(x).tobytes()
    with pytest.raises(ValueError, match="must number"):
        GRUPolicy(params, Normalizer())  # 47 values' parameters with a 43-value normaliser


def test_a_compiled_step_built_before_the_foot_contacts_is_left_for_the_numpy_one_with_a_warning():
    import subprocess
    import sys

    # A fresh interpreter whose policies._forward is an old build's: no MAX_OBS, so it knows only 43 values.
    code = ("import sys, types; old = types.ModuleType('policies._forward'); old.MAX_HIDDEN = 64; "
            "sys.modules['policies._forward'] = old; import policies.network as n; print(n._forward is None)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0 and done.stdout.strip() == "True", done.stderr
    assert "built from older source" in done.stderr and "pip install -e ." in done.stderr


def test_zero_parameters_give_the_zero_action():
    policy = GRUPolicy(np.zeros(NUM_PARAMETERS), Normalizer())
    rng = np.random.default_rng(0)
    for _ in range(5):
        assert np.all(policy.act(rng.normal(size=OBSERVATION_SIZE)) == 0.0)
    assert np.all(policy.hidden == 0.0)


def test_gru_state_carries_history_and_resets():
    rng = np.random.default_rng(1)
    policy = GRUPolicy(rng.normal(0, 0.3, NUM_PARAMETERS), Normalizer())
    a, b = rng.normal(size=OBSERVATION_SIZE), rng.normal(size=OBSERVATION_SIZE)
    policy.reset()
    first = policy.act(a)
    after_b = (policy.act(b), policy.act(a))[1]
    assert not np.allclose(first, after_b)  # the same observation after another history acts differently
    policy.reset()
    np.testing.assert_array_equal(policy.act(a), first)
    assert np.all(np.abs(first) < 1)


def test_gru_matches_the_textbook_equations():
    rng = np.random.default_rng(2)
    params = rng.normal(0, 0.3, NUM_PARAMETERS)
    w = unflatten(params)
    policy = GRUPolicy(params, Normalizer())
    x = rng.normal(size=OBSERVATION_SIZE)
    sig = lambda v: 1 / (1 + np.exp(-v))
    h = np.zeros(8)
    wz, wr, wh = np.split(w["gru_input"], 3)
    uz, ur, uh = np.split(w["gru_hidden"], 3)
    z = sig(wz @ x[:29] + uz @ h)
    r = sig(wr @ x[:29] + ur @ h)
    h = (1 - z) * h + z * np.tanh(wh @ x[:29] + uh @ (r * h))
    y = np.tanh(w["mlp_2"] @ np.tanh(w["mlp_1"] @ np.tanh(w["mlp_0"] @ np.concatenate([h, x]))))
    np.testing.assert_allclose(policy.act(x), y, rtol=1e-12)


def test_normaliser_merge_equals_pooled_statistics():
    rng = np.random.default_rng(3)
    chunks = [rng.normal(loc=i, scale=1 + i, size=(n, OBSERVATION_SIZE)) for i, n in enumerate((5, 300, 1, 80))]
    merged = RunningStats()
    for chunk in chunks:
        part = RunningStats()
        part.push_batch(chunk)
        merged.merge(part)
    pooled = np.concatenate(chunks)
    assert merged.count == len(pooled)
    np.testing.assert_allclose(merged.mean, pooled.mean(axis=0), rtol=1e-12)
    np.testing.assert_allclose(merged.variance, pooled.var(axis=0), rtol=1e-10)


def test_normaliser_floors_the_variance():
    stats = RunningStats()
    samples = np.ones((10, OBSERVATION_SIZE))
    samples[:, 0] = np.arange(10)
    stats.push_batch(samples)
    normalizer = Normalizer(stats)
    observation = np.full(OBSERVATION_SIZE, 1.0)
    out = normalizer.normalize(observation)
    assert np.all(np.isfinite(out)) and np.all(out[1:40] == 0.0)
    assert normalizer.std[1] == pytest.approx(0.01)
    # The command and the target direction pass through as they are: the command is a constant input
    # for the bias-free network, and the target direction is a unit vector already.
    np.testing.assert_array_equal(out[40:], observation[40:])


def make_file(tmp_path, name="policy.npz", **metadata):
    rng = np.random.default_rng(4)
    params = rng.normal(size=NUM_PARAMETERS)
    stats = RunningStats()
    stats.push_batch(rng.normal(size=(20, OBSERVATION_SIZE)))
    path = tmp_path / name
    save_policy(path, params, stats, {"seed": 3, "config": {"a": 1}, **metadata})
    return path, params, stats


def test_policy_file_round_trip(tmp_path):
    path, params, stats = make_file(tmp_path)
    loaded, loaded_stats, metadata = load_policy(path)
    np.testing.assert_array_equal(loaded, params)
    np.testing.assert_array_equal(loaded_stats.mean, stats.mean)
    np.testing.assert_array_equal(loaded_stats.m2, stats.m2)
    assert loaded_stats.count == stats.count
    assert metadata["observation_version"] == "a1-pmtg-obs-v3"
    assert metadata["seed"] == 3 and metadata["config"] == {"a": 1}
    assert "project_version" in metadata and metadata["layout"][0] == ["gru_input", [24, 29]]
    assert not list(tmp_path.glob(".*.tmp"))  # the atomic write left no temporary file


def test_a_policy_file_of_another_hidden_size_round_trips_and_says_its_layout(tmp_path):
    params = np.random.default_rng(6).normal(size=num_parameters(16))
    save_policy(tmp_path / "h16.npz", params, RunningStats(), {})
    loaded, _, metadata = load_policy(tmp_path / "h16.npz")
    np.testing.assert_array_equal(loaded, params)
    assert metadata["layout"][1] == ["gru_hidden", [48, 16]]
    rewrite(tmp_path / "h16.npz", layout=layout_as_json(8))
    with pytest.raises(PolicyFileError, match="11056 parameters: this code has no such layout"):
        load_policy(tmp_path / "h16.npz")  # the 8-unit layout does not fit 16 units' parameters


def test_a_policy_file_with_foot_contacts_round_trips_and_says_its_layout(tmp_path):
    params, stats = add_foot_contacts(np.random.default_rng(9).normal(size=NUM_PARAMETERS), RunningStats())
    save_policy(tmp_path / "contacts.npz", params, stats, {})
    loaded, loaded_stats, metadata = load_policy(tmp_path / "contacts.npz")
    np.testing.assert_array_equal(loaded, params)
    assert loaded_stats.size == 47 and metadata["observation_version"] == "a1-pmtg-obs-v3-contacts"
    assert metadata["layout"][2] == ["mlp_0", [64, 55]]
    rewrite(tmp_path / "contacts.npz", observation_version="a1-pmtg-obs-v3")
    with pytest.raises(PolicyFileError, match="9528 parameters: this code has no such layout"):
        load_policy(tmp_path / "contacts.npz")  # 43 values' layout does not fit its parameters


def test_a_policy_trained_with_a_wider_stance_says_so_and_every_episode_of_it_stands_so(tmp_path):
    from envs import A1TerrainEnv
    from policies.files import controller_metadata, env_settings_of

    params, stats, _ = load_policy(PRETRAINED_FLAT)
    save_policy(tmp_path / "wide.npz", params, stats, controller_metadata(0.02))
    save_policy(tmp_path / "plain.npz", params, stats, controller_metadata(0.0))
    plain_metadata, wide_metadata = load_policy(tmp_path / "plain.npz")[2], load_policy(tmp_path / "wide.npz")[2]
    assert "stance_widening" not in plain_metadata  # a default policy's file is as before
    assert env_settings_of(plain_metadata) == {"stance_widening": 0.0}
    assert env_settings_of(wide_metadata) == {"stance_widening": 0.02}
    env = A1TerrainEnv(max_steps=60)  # the default stance, until a policy says otherwise
    from_file = run_episode(env, GRUPolicy(params, Normalizer(stats), env_settings=env_settings_of(wide_metadata)),
                            seed=1, keep_observations=True)
    assert env.stance_widening == 0.02
    direct = run_episode(A1TerrainEnv(max_steps=60, stance_widening=0.02), GRUPolicy(params, Normalizer(stats)),
                         seed=1, keep_observations=True)
    np.testing.assert_array_equal(from_file.observations, direct.observations)
    narrow = run_episode(env, GRUPolicy(params, Normalizer(stats), env_settings=env_settings_of(plain_metadata)),
                         seed=1, keep_observations=True)
    assert env.stance_widening == 0.0 and not np.array_equal(narrow.observations, direct.observations)
    env.close()
    for bad in (0.2, "wide", True, None):
        save_policy(tmp_path / "bad.npz", params, stats, {"stance_widening": bad})
        with pytest.raises(PolicyFileError, match="has stance_widening"):
            load_policy(tmp_path / "bad.npz")


def test_a_json_string_is_stored_compressed_not_four_bytes_a_character(tmp_path):
    # numpy keeps a str array as UTF-32; a checkpoint's archive document is hundreds of kB of JSON
    document = json.dumps({"archive": [{"encoding": [0.123456789] * 8, "status": "retired"}] * 2000})
    path = tmp_path / "state.npz"
    atomic_save_npz(path, state=np.array(document))
    assert path.stat().st_size < len(document)
    with np.load(path, allow_pickle=False) as data:
        assert str(data["state"]) == document


@pytest.mark.parametrize(
    "damage,message",
    [
        ("missing", "does not exist"),
        ("garbage", "not a readable .npz"),
        ("truncated", "not a readable .npz"),
        ("observation_version", "observation layout 'a1-pmtg-obs-v0'"),
        ("layout", "parameter layout"),
        ("pickle", "not a readable .npz"),
        ("nan", "non-finite"),
        ("no_metadata", "lacks"),
    ],
)
def test_bad_policy_files_are_named(tmp_path, damage, message):
    path, params, _ = make_file(tmp_path)
    if damage == "missing":
        path = tmp_path / "nothing.npz"
    elif damage == "garbage":
        path.write_bytes(b"this is not a zip file at all")
    elif damage == "truncated":
        path.write_bytes(path.read_bytes()[:200])
    elif damage == "observation_version":
        rewrite(path, observation_version="a1-pmtg-obs-v0")
    elif damage == "layout":
        rewrite(path, layout=[["mlp", [9272]]])
    elif damage == "pickle":
        np.savez(path, params=np.array([{"evil": 1}], dtype=object), metadata=np.array("{}"))
    elif damage == "nan":
        bad = params.copy()
        bad[5] = np.nan
        rewrite(path, params=bad)
    elif damage == "no_metadata":
        with zipfile.ZipFile(path, "w") as archive:
            archive.writestr("params.npy", b"")
        np.savez(path, params=params)
    with pytest.raises(PolicyFileError) as error:
        load_policy(path)
    assert message in str(error.value)
    assert "\n" not in str(error.value)


def test_nan_policy_output_ends_the_episode_as_a_fall():
    from envs import A1TerrainEnv

    params = np.zeros(NUM_PARAMETERS)
    params[-1] = np.nan  # poisons one output of the last layer
    env = A1TerrainEnv()
    result = run_episode(env, GRUPolicy(params, Normalizer()), seed=0)
    env.close()
    assert result.fell and result.steps == 0 and result.reward == 0.0  # the NaN action is never applied


def _chain(metadata):
    """(training phases, migrations, the first phase's metadata) of a policy's provenance."""
    phases, migrations, entry = 1, 0, metadata
    while entry.get("init_policy") or entry.get("migrated_from"):
        if entry.get("migrated_from"):
            entry, migrations = entry["migrated_from"]["metadata"], migrations + 1
        else:
            entry, phases = entry["init_policy"]["metadata"], phases + 1
    return phases, migrations, entry


def test_policy_before_steering_is_the_old_one_migrated_exactly():
    from policies import PRETRAINED_FLAT_NO_STEERING, load_policy
    from policies.network import input_column

    params, _, metadata = load_policy(PRETRAINED_FLAT_NO_STEERING)
    assert metadata["migrated_from"]["observation_version"] == "a1-pmtg-obs-v2" and metadata["migrated_from"]["exact"]
    assert np.all(params[input_column(42)] == 0.0)  # it ignores the yaw-rate command
    phases, migrations, first = _chain(metadata)
    assert (phases, migrations) == (4, 2)  # four phases from zero, migrated v1 -> v2 -> v3
    assert first["trained_by"] == "poet pretrain" and not first["config"].get("init_policy")


def test_shipped_pretrained_policy_loads_walks_and_turns_on_command():
    from envs import A1TerrainEnv
    from poet.learner.rollout import run_episode
    from policies import PRETRAINED_FLAT, PRETRAINED_FLAT_NO_STEERING, GRUPolicy, Normalizer, load_policy

    params, stats, metadata = load_policy(PRETRAINED_FLAT)
    assert metadata["observation_version"] == "a1-pmtg-obs-v3"
    # Its metadata leads back, phase by phase, to the policy before steering (through the distilled steering
    # term) and on to a run from zero parameters.
    distilled = metadata["init_policy"]["metadata"]
    assert metadata["trained_by"] == "poet pretrain" and distilled["kind"] == "distilled"
    assert distilled["init_policy"]["metadata"] == load_policy(PRETRAINED_FLAT_NO_STEERING)[2]
    phases, migrations, first = _chain(metadata)
    assert (phases, migrations) == (6, 2)
    assert first["trained_by"] == "poet pretrain" and not first["config"].get("init_policy")
    env = A1TerrainEnv(randomize_friction=True)
    policy = GRUPolicy(params, Normalizer(stats))
    # It falls in about 3% of these episodes (7 of seeds 0-239, seed 0 among them), so one fall in ten may happen.
    results = [run_episode(env, policy, seed=seed) for seed in range(10)]
    assert sum(r.fell for r in results) <= 1 and min(r.distance for r in results) > 1.0
    env.configure(heading_gain=0.0, yaw_rate_command=0.5)
    left = run_episode(env, policy, seed=0)
    env.configure(yaw_rate_command=-0.5)
    right = run_episode(env, policy, seed=0)
    env.close()
    # It turns the way it is told (the policy before steering turns left at about +0.2 rad/s whatever the command).
    assert not left.fell and not right.fell and left.mean_yaw_rate > 0.15 and right.mean_yaw_rate < -0.15


def test_shipped_open_generalist_comes_from_the_flagship_run_and_walks_on_stairs():
    from envs import A1TerrainEnv
    from poet.learner.rollout import run_episode
    from policies import PRETRAINED_FLAT_NO_STEERING, PRETRAINED_OPEN_GENERALIST, GRUPolicy, Normalizer, load_policy
    from terrains.test_set import default_test_set

    params, stats, metadata = load_policy(PRETRAINED_OPEN_GENERALIST)
    assert metadata["migrated_from"]["observation_version"] == "a1-pmtg-obs-v2"
    trained = metadata["migrated_from"]["metadata"]
    assert trained["trained_by"] == "poet run open-generalist" and trained["budget"] == "long"
    assert trained["env_steps"] >= 20_000_000
    # Started from the pre-trained policy of its time: the one kept, migrated, as a1_flat_no_steering.npz.
    assert trained["init_policy"]["metadata"] == load_policy(PRETRAINED_FLAT_NO_STEERING)[2]["migrated_from"]["metadata"]
    stairs = next(t for t in default_test_set() if t["name"] == "stairs")
    env = A1TerrainEnv(encoding=stairs["encoding"], terrain_seed=stairs["seed"])
    result = run_episode(env, GRUPolicy(params, Normalizer(stats)), seed=0)
    env.close()
    assert not result.fell and result.distance > 1.0


def make_old_file(tmp_path, version, name="old.npz"):
    """A policy file as an older observation layout wrote it (random weights on every input)."""
    path, params, stats = make_file(tmp_path, name)
    rewrite(path, observation_version=version)
    return path, params, stats


@pytest.mark.parametrize("version", ["a1-pmtg-obs-v1", "a1-pmtg-obs-v2"])
def test_old_observation_layout_is_refused_with_what_to_do(tmp_path, version):
    path, _, _ = make_old_file(tmp_path, version)
    with pytest.raises(PolicyFileError) as error:
        load_policy(path)
    message = str(error.value)
    assert f"'{version}'" in message and "poet policy migrate" in message and "retrain" in message
    assert "yaw-rate command" in message and "\n" not in message


def _acts_alike(old_params, old_stats, new_params, new_stats, old_inputs, new_inputs, seed=9, tolerance=0.0):
    """Whether the old policy fed ``old_inputs`` (40-42) and the new one fed ``new_inputs()`` act the same for 20
    steps (within ``tolerance`` on every action value; 0: the same bits)."""
    from envs import OBSERVATION_SLICES

    rng = np.random.default_rng(seed)
    old_policy, new_policy = GRUPolicy(old_params, Normalizer(old_stats)), GRUPolicy(new_params, Normalizer(new_stats))
    command = OBSERVATION_SLICES["command"]
    for _ in range(20):
        observation = rng.normal(size=OBSERVATION_SIZE)
        old_observation, new_observation = observation.copy(), observation.copy()
        old_observation[command], new_observation[command] = old_inputs, new_inputs(rng)
        if not np.all(np.abs(new_policy.act(new_observation) - old_policy.act(old_observation)) <= tolerance):
            return False
    return True


def any_command(rng):
    return (1.0, 0.0, rng.uniform(-0.6, 0.6))


def test_migration_from_v1_acts_exactly_as_before_whatever_the_yaw_rate_command(tmp_path):
    from policies.migrate import migrate_policy_file

    old, params, stats = make_old_file(tmp_path, "a1-pmtg-obs-v1")
    new = tmp_path / "new.npz"
    metadata = migrate_policy_file(old, new)
    assert metadata["observation_version"] == "a1-pmtg-obs-v3"
    assert metadata["migrated_from"]["metadata"]["seed"] == 3
    assert metadata["migrated_from"]["observation_version"] == "a1-pmtg-obs-v1" and metadata["migrated_from"]["exact"]
    new_params, new_stats, _ = load_policy(new)
    np.testing.assert_array_equal(new_stats.mean, stats.mean)
    changed = np.flatnonzero(new_params != params)
    assert 0 < len(changed) <= 2 * 64 and np.all(new_params[changed] == 0.0)  # mlp_0's columns on 41-42
    # v1 saw (1, 0, 0) there; the migrated policy acts so at any yaw-rate command.
    assert _acts_alike(params, stats, new_params, new_stats, (1.0, 0.0, 0.0), any_command)
    # The old weights there were not zero: unmigrated, the policy would react to the command.
    assert not _acts_alike(params, stats, params, stats, (1.0, 0.0, 0.0), any_command)


def test_migration_from_v2_acts_as_before_on_course(tmp_path):
    from policies.migrate import migrate_policy_file

    old, params, stats = make_old_file(tmp_path, "a1-pmtg-obs-v2")
    metadata = migrate_policy_file(old, tmp_path / "new.npz")
    assert metadata["migrated_from"]["observation_version"] == "a1-pmtg-obs-v2"
    assert not metadata["migrated_from"]["exact"]  # the old policy used its heading: off course it acted otherwise
    new_params, new_stats, _ = load_policy(tmp_path / "new.npz")
    # On course v2 saw (1, cos 0, sin 0) = (1, 1, 0).  The migration adds two weights into one, and the step adds
    # its terms in order, so the two round apart in the last bits only.
    assert _acts_alike(params, stats, new_params, new_stats, (1.0, 1.0, 0.0), any_command, tolerance=1e-14)
    assert not _acts_alike(params, stats, new_params, new_stats, (1.0, np.cos(0.5), -np.sin(0.5)), any_command,
                           tolerance=1e-6)


def test_migration_from_v2_is_exact_for_a_policy_that_never_used_its_heading(tmp_path):
    from policies.migrate import migrate_policy_file
    from policies.network import input_column

    path, params, stats = make_file(tmp_path, "old.npz")
    params = params.copy()
    params[input_column(41)] = params[input_column(42)] = 0.0
    save_policy(path, params, stats, {"seed": 3})
    rewrite(path, observation_version="a1-pmtg-obs-v2")
    metadata = migrate_policy_file(path, tmp_path / "new.npz")
    assert metadata["migrated_from"]["exact"]
    np.testing.assert_array_equal(load_policy(tmp_path / "new.npz")[0], params)


def test_migration_refuses_what_it_cannot_migrate(tmp_path):
    from policies.migrate import migrate_policy_file

    old, _, _ = make_old_file(tmp_path, "a1-pmtg-obs-v1")
    current, _, _ = make_file(tmp_path, "current.npz")
    with pytest.raises(PolicyFileError, match="already has observation layout"):
        migrate_policy_file(current, tmp_path / "out.npz")
    with pytest.raises(PolicyFileError, match="exists"):
        migrate_policy_file(old, current)
    assert load_policy(current)[2]["observation_version"] == "a1-pmtg-obs-v3"  # untouched
    broken = tmp_path / "broken.npz"
    broken.write_bytes(b"not a policy")
    with pytest.raises(PolicyFileError, match="not a readable"):
        migrate_policy_file(broken, tmp_path / "out.npz")
    unknown, _, _ = make_old_file(tmp_path, "a1-pmtg-obs-v0", "unknown.npz")
    with pytest.raises(PolicyFileError, match="'a1-pmtg-obs-v0'"):
        migrate_policy_file(unknown, tmp_path / "out.npz")
    assert not (tmp_path / "out.npz").exists()
