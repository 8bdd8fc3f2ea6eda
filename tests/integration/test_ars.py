import numpy as np
import pytest

from poet.learner.ars import ARSConfig, Pair, ars_iteration, ars_step, episode_seed
from poet.learner.rollout import Shaping
from poet.learner.workers import LocalPool, perturbation
from policies import RunningStats
from policies.network import NUM_PARAMETERS

SHORT = {"random_pushes": True, "randomize_friction": True, "max_steps": 25}


def test_ars_step_improves_a_quadratic():
    rng = np.random.default_rng(0)
    target = rng.normal(size=50)
    objective = lambda theta: -float(np.sum((theta - target) ** 2))
    theta = np.zeros(50)
    noise = 0.1
    start = objective(theta)
    for iteration in range(300):
        deltas = rng.standard_normal((16, 50))
        plus = [objective(theta + noise * d) for d in deltas]
        minus = [objective(theta - noise * d) for d in deltas]
        theta, sigma = ars_step(theta, deltas, plus, minus, top=8, step_size=0.05)
        assert sigma > 0
    assert objective(theta) > 0.05 * start  # lost over 95% of the distance
    assert objective(theta) < 0


def test_ars_step_keeps_the_best_directions_and_guards_a_zero_spread():
    deltas = np.eye(3)
    theta, _ = ars_step(np.zeros(3), deltas, [1.0, 5.0, 0.0], [0.0, 1.0, 0.0], top=1, step_size=1.0)
    # Only direction 1 (max reward 5) is kept; sigma_R = std([5, 1]) = 2.
    np.testing.assert_allclose(theta, [0.0, (5.0 - 1.0) / 2.0, 0.0])
    same, sigma = ars_step(np.ones(3), deltas, [2.0] * 3, [2.0] * 3, top=2, step_size=1.0)
    assert sigma == 0.0 and np.all(same == 1.0)


def test_perturbations_and_seeds_are_counter_based():
    a = perturbation(1, 2, 0, 3)
    assert a.shape == (NUM_PARAMETERS,)
    np.testing.assert_array_equal(a, perturbation(1, 2, 0, 3))
    assert not np.array_equal(a, perturbation(1, 2, 0, 4))
    assert not np.array_equal(a, perturbation(1, 3, 0, 3))
    assert episode_seed(1, 2, 0, 3) == episode_seed(1, 2, 0, 3) != episode_seed(1, 2, 0, 4)


def run_iterations(pool, iterations=2, pairs=1):
    config = ARSConfig(directions=3, top_directions=2, step_size=0.05, noise=0.05)
    state = [Pair(np.zeros(NUM_PARAMETERS), RunningStats(), settings=SHORT, shaping=Shaping(fall_penalty=1.0))
             for _ in range(pairs)]
    for iteration in range(iterations):
        updates = ars_iteration(pool, state, config=config, run_seed=5, iteration=iteration)
        state = [Pair(u.params, u.stats, settings=SHORT, shaping=Shaping(fall_penalty=1.0)) for u in updates]
    return state, updates


def test_two_pairs_in_one_batch_equal_separate_runs():
    pool = LocalPool()
    together, _ = run_iterations(pool, iterations=1, pairs=2)
    alone, _ = run_iterations(pool, iterations=1, pairs=1)
    pool.close()
    np.testing.assert_array_equal(together[0].params, alone[0].params)
    assert not np.array_equal(together[0].params, together[1].params)  # pair 1 has its own directions


def listening_sockets() -> set:
    import subprocess

    listing = subprocess.run(["ss", "-tlnpH"], capture_output=True, text=True).stdout
    return {line.split()[3] + " " + (line.split()[5] if len(line.split()) > 5 else "") for line in listing.splitlines()}


@pytest.fixture(scope="module")
def ray_session():
    import ray

    from poet.learner.workers import start_ray

    before = listening_sockets()
    start_ray(num_workers=2)
    ray.get(ray.remote(lambda: 1).remote())
    yield ray, before
    ray.shutdown()


@pytest.mark.slow
def test_same_seed_same_parameters_with_one_and_two_workers(ray_session):
    from poet.learner.workers import RayPool

    local = LocalPool()
    reference, updates = run_iterations(local)
    local.close()
    assert np.linalg.norm(reference[0].params) > 0 and updates[0].env_steps > 0
    for workers in (1, 2):
        pool = RayPool(workers)
        state, _ = run_iterations(pool)
        pool.close()
        np.testing.assert_array_equal(state[0].params, reference[0].params)
        np.testing.assert_array_equal(state[0].stats.mean, reference[0].stats.mean)
        np.testing.assert_array_equal(state[0].stats.m2, reference[0].stats.m2)


@pytest.mark.slow
def test_killed_worker_gives_the_same_iteration(ray_session):
    from poet.learner.workers import RayPool

    ray, _ = ray_session
    pool = RayPool(2)
    clean, _ = run_iterations(pool, iterations=1)
    # Ask for the pid before the round: asked inside it, the call would queue behind the
    # actor's episodes, which could then all finish before the kill and lose nothing.
    killed_pids = [ray.get(pool.actors[0].pid.remote())]

    def kill_first_actor(p):  # right after submission, so the actor dies holding episodes
        ray.kill(p.actors[0], no_restart=True)

    original_run = pool.run
    pool.run = lambda batch, specs: original_run(batch, specs, on_submitted=kill_first_actor)
    faulty, _ = run_iterations(pool, iterations=1)
    assert pool.replaced_actors == 1
    pool.run = original_run
    assert ray.get(pool.actors[0].pid.remote()) not in killed_pids  # a fresh process took over
    pool.close()
    np.testing.assert_array_equal(faulty[0].params, clean[0].params)
    np.testing.assert_array_equal(faulty[0].stats.m2, clean[0].stats.m2)


def test_ray_listens_on_loopback_only(ray_session):
    _, before = ray_session
    opened = listening_sockets() - before
    assert any("raylet" in line or "gcs_server" in line for line in opened), opened
    for line in opened:
        address = line.split()[0].rsplit(":", 1)[0]
        assert address.startswith(("127.", "[::ffff:127.", "[::1]")), line


def test_an_episode_does_not_depend_on_what_its_worker_ran_before():
    from poet.learner.workers import EpisodeSpec, PolicyBatch, RolloutWorker

    batch = PolicyBatch(params=(np.zeros(NUM_PARAMETERS),), stats=(RunningStats(),), noise=0.05)
    plain = EpisodeSpec(policy=0, seed=3, encoding=(0.0,) * 8, terrain_seed=0, direction=1, settings=(("max_steps", 40),))
    pushed = EpisodeSpec(policy=0, seed=3, encoding=(0.0,) * 8, terrain_seed=0, direction=1,
                         settings=(("max_steps", 40), ("push_force", 3000.0), ("push_time", 0.1), ("payload", 2.0)))
    fresh = RolloutWorker(pin_threads=False).run(batch, plain)
    used = RolloutWorker(pin_threads=False)
    assert used.run(batch, pushed).distance != fresh.distance
    again = used.run(batch, plain)
    assert (again.reward, again.distance, again.steps) == (fresh.reward, fresh.distance, fresh.steps)


def test_trainable_yaw_rate_command_changes_only_those_weights():
    from policies import load_policy
    from policies.network import HIDDEN_SIZE, parameter_mask, unflatten

    mask = parameter_mask("yaw_rate_command")
    assert mask.sum() == 64
    views = unflatten(np.arange(NUM_PARAMETERS, dtype=np.float64))
    assert set(np.flatnonzero(mask)) == set(views["mlp_0"][:, HIDDEN_SIZE + 42].astype(int))
    bias = parameter_mask("command_bias")
    assert bias.sum() == 64 and set(np.flatnonzero(bias)) == set(views["mlp_0"][:, HIDDEN_SIZE + 40].astype(int))
    assert parameter_mask("yaw_rate_command,command_bias").sum() == 128
    assert parameter_mask("mlp_2").sum() == 16 * 64 and parameter_mask("all").all()
    with pytest.raises(ValueError, match="unknown trainable"):
        ARSConfig(trainable="mlp_9")
    from policies import PRETRAINED_FLAT

    params, stats, _ = load_policy(PRETRAINED_FLAT)
    pool = LocalPool()
    try:
        config = ARSConfig(directions=3, top_directions=2, step_size=0.05, noise=0.05, trainable="yaw_rate_command")
        settings = {**SHORT, "heading_gain": 0.0, "yaw_rate_command": 0.5}
        update = ars_iteration(pool, [Pair(params, stats, settings=settings, shaping=Shaping(tracking_weight=1.0))],
                               config=config, run_seed=0, iteration=0)[0]
    finally:
        pool.close()
    changed = np.flatnonzero(update.params != params)
    assert len(changed) > 0 and mask[changed].all()


def test_ray_workers_run_at_the_niceness_of_the_command_that_started_them(ray_session):
    import os

    ray, _ = ray_session
    # Ray's default would start them at 15: beside any busy process they would get a small share of a core.
    worker_niceness = ray.get(ray.remote(lambda: os.nice(0)).remote())
    assert worker_niceness == os.nice(0)
