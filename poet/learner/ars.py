"""Augmented Random Search, V2-t (Mania, Guy and Recht, 2018), for one or many (policy, terrain) pairs.

One iteration for a pair with parameters theta:

1. draw N directions delta_k ~ N(0, I) from counter-based seeds;
2. run theta + nu delta_k and theta - nu delta_k, both with the same
   episode seed (same pushes, friction and terrain), with the observation
   normaliser frozen;
3. keep the b directions with the largest max(r+_k, r-_k);
4. theta += alpha / (b sigma_R) sum_k (r+_k - r-_k) delta_k, with sigma_R the
   standard deviation of the 2b rewards kept;
5. merge the observations the rollouts saw into the normaliser.

All pairs' rollouts go out in one batch, so POET can optimise all its pairs
at once.  Only seeds, indices and rewards cross the wire.

A pair may train on a list of envs (``Pair.envs``): each direction draws one
env (a seeded permutation, cycled, so a step with at least as many
directions as envs sees every env) and both of its rollouts run there.  The
rewards of each direction are then centred on its env's baseline (the mean
of all rollouts on that env in this step) before ranking and sigma_R, so the
kept directions are the ones that did well for their env, not the ones that
drew an easy env.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from envs import portable_math
from poet.learner.rollout import NO_SHAPING, Shaping
from poet.learner.workers import EpisodeSpec, PolicyBatch, perturbation
from policies.network import parameter_mask


@dataclasses.dataclass
class ARSConfig:
    """ARS hyperparameters; see docs/ars.md for why these defaults."""

    directions: int = 32
    top_directions: int = 16
    step_size: float = 0.02
    noise: float = 0.03
    step_size_decay: float = 1.0  # multiplied in once per iteration
    noise_decay: float = 1.0
    min_step_size: float = 0.0
    min_noise: float = 0.0
    # From zero parameters every layer's gradient is zero (each layer's output
    # is zero), so ARS's averaged step would only random-walk.  With
    # ``select_first`` the first iteration keeps just the best direction and
    # steps onto the better of its two probes: a (1, 2N) random search that
    # starts ARS from the best of N random networks of scale ``first_noise``.
    select_first: bool = False
    first_noise: float = 0.06
    first_directions: int = 64
    # Which parameters ARS perturbs and steps: "all", "target_direction" or
    # layer names (``policies.network.parameter_mask``).
    trainable: str = "all"
    # Episodes per direction and sign: each direction's + and - probes run on this many episodes (each pair of
    # probes on one episode seed and terrain), and its rewards are their means; 1 is ARS as published.
    episodes_per_direction: int = 1

    def __post_init__(self):
        if not 1 <= self.top_directions <= self.directions:
            raise ValueError("top_directions must be between 1 and directions")
        if self.episodes_per_direction < 1:
            raise ValueError("episodes_per_direction must be at least 1")
        if self.step_size <= 0 or self.noise <= 0:
            raise ValueError("step_size and noise must be positive")

        parameter_mask(self.trainable)  # ValueError for an unknown part

    def step_size_at(self, iteration: int) -> float:
        return max(self.min_step_size, self.step_size * self.step_size_decay**iteration)

    def noise_at(self, iteration: int) -> float:
        if self.select_first and iteration == 0:
            return self.first_noise
        return max(self.min_noise, self.noise * self.noise_decay**iteration)

    def directions_at(self, iteration: int) -> int:
        return self.first_directions if self.select_first and iteration == 0 else self.directions

    def top_at(self, iteration: int) -> int:
        return 1 if self.select_first and iteration == 0 else self.top_directions

    def step_at(self, iteration: int) -> float:
        """Step size alpha; in a selecting first iteration, the one that lands on the better probe."""
        if self.select_first and iteration == 0:
            # With one direction kept, sigma_R = |r+ - r-| / 2, so alpha = nu / 2 moves by exactly nu delta.
            return self.first_noise / 2
        return self.step_size_at(iteration)


@dataclasses.dataclass
class Pair:
    """A policy and the episodes it is optimised on.

    ``settings`` are env settings (pushes, friction, reward); ``shaping``
    turns the env reward into the optimised objective (``poet.learner.rollout.Shaping``).
    """

    params: np.ndarray
    stats: object  # policies.RunningStats
    encoding: tuple = (0.0,) * 8
    terrain_seed: int | None = 0
    settings: dict = dataclasses.field(default_factory=dict)
    shaping: Shaping = NO_SHAPING
    # Train on these envs instead of (encoding, terrain_seed): (encoding (8,),
    # terrain seeds) each; a direction's terrain seed is one of its env's.
    envs: tuple = ()

    def direction_terrains(self, run_seed: int, iteration: int, index: int, directions: int):
        """(env index, encoding, terrain seed or None) of each direction; env index 0 without ``envs``."""
        if not self.envs:
            return [(0, tuple(self.encoding), self.terrain_seed)] * directions
        order = np.arange(len(self.envs))
        if len(self.envs) > 1:
            order = np.random.default_rng([run_seed, iteration, index, 0xE4F]).permutation(len(self.envs))
        chosen = []
        for direction in range(directions):
            env = int(order[direction % len(order)])
            encoding, seeds = self.envs[env]
            # Which of the env's terrain seeds: its turn in the cycle over this env's directions.
            seed = int(seeds[(direction // len(order)) % len(seeds)]) if len(seeds) else None
            chosen.append((env, tuple(encoding), seed))
        return chosen


@dataclasses.dataclass(frozen=True)
class DirectionResult:
    """Both rollouts of one direction: the env (index in ``Pair.envs``) and terrain seed they ran on, and per
    sign (+, -) the optimised objective, the env reward, the distance walked, whether the robot fell and whether
    the strong push came."""

    env: int
    terrain_seed: int
    objective: tuple  # (plus, minus)
    reward: tuple
    distance: tuple
    fell: tuple
    kicked: tuple = (False, False)


@dataclasses.dataclass
class PairUpdate:
    params: np.ndarray
    stats: object
    mean_reward: float  # env reward of all 2N rollouts
    max_reward: float
    mean_objective: float
    env_steps: int
    falls: int
    reward_std: float  # sigma_R
    directions: tuple = ()  # DirectionResult per probe (a direction's episode), in probe order
    update_norm: float = 0.0  # |new params - params|: the size of the step the directions made
    # Per env (index in ``Pair.envs``): the size of the step its directions alone would make, all of them, kept
    # or not, at the step's scale (``update_size``).
    env_update_norms: tuple = ()


def episode_seed(run_seed: int, iteration: int, pair: int, direction: int) -> int:
    """The seed both rollouts of one direction share."""
    return int(np.random.SeedSequence([run_seed, iteration, pair, direction, 0xE915]).generate_state(1)[0])


def ars_step(params, deltas, rewards_plus, rewards_minus, *, top: int, step_size: float):
    """One ARS V2-t step.  ``deltas`` (N, P); rewards (N,).  Returns (new params (P,), sigma_R)."""
    rewards_plus = np.asarray(rewards_plus, dtype=np.float64)
    rewards_minus = np.asarray(rewards_minus, dtype=np.float64)
    # Stable sort: ties keep direction order, so the choice is deterministic.
    order = np.argsort(-np.maximum(rewards_plus, rewards_minus), kind="stable")[:top]
    kept = np.concatenate([rewards_plus[order], rewards_minus[order]])
    sigma = float(kept.std())
    if sigma < 1e-8:  # all kept rewards equal: no information, no step
        return np.array(params, dtype=np.float64), sigma
    differences = rewards_plus[order] - rewards_minus[order]
    step = (step_size / (top * sigma)) * portable_math.combine(differences, np.asarray(deltas)[order])
    return np.asarray(params, dtype=np.float64) + step, sigma


def center_per_env(rewards_plus, rewards_minus, envs):
    """Subtract from both rewards of each direction the mean of all rollouts on its env.  Arrays (N,)."""
    envs = np.asarray(envs)
    plus, minus = np.array(rewards_plus, dtype=np.float64), np.array(rewards_minus, dtype=np.float64)
    for env in np.unique(envs):
        mine = envs == env
        baseline = 0.5 * (plus[mine].mean() + minus[mine].mean())
        plus[mine] -= baseline
        minus[mine] -= baseline
    return plus, minus


def _settings_tuple(settings: dict) -> tuple:
    return tuple(sorted((name, tuple(v) if isinstance(v, list) else v) for name, v in settings.items()))


def ars_iteration(pool, pairs: list[Pair], *, config: ARSConfig, run_seed: int, iteration: int) -> list[PairUpdate]:
    """One ARS iteration for every pair, all rollouts in one batch; returns each pair's update."""
    noise = config.noise_at(iteration)
    batch = PolicyBatch(
        params=tuple(np.asarray(p.params, dtype=np.float64) for p in pairs),
        stats=tuple(p.stats for p in pairs),
        run_seed=run_seed,
        iteration=iteration,
        noise=noise,
        trainable=config.trainable,
    )
    # A probe is one direction on one episode: probe p is direction p // m's episode p % m, with m episodes per
    # direction (probe p = direction p when m = 1, ARS as published).
    directions, m = config.directions_at(iteration), config.episodes_per_direction
    probes = directions * m
    specs, assignments, terrain_seeds = [], [], []
    for index, pair in enumerate(pairs):
        settings = _settings_tuple(pair.settings)
        terrains = pair.direction_terrains(run_seed, iteration, index, probes)
        assignments.append([env for env, _, _ in terrains])
        terrain_seeds.append([])
        for probe, (_, encoding, terrain_seed) in enumerate(terrains):
            seed = episode_seed(run_seed, iteration, index, probe)
            terrain_seed = terrain_seed if terrain_seed is not None else seed
            terrain_seeds[-1].append(int(terrain_seed))
            for sign in (1, -1):
                specs.append(
                    EpisodeSpec(
                        policy=index, seed=seed, encoding=encoding, terrain_seed=int(terrain_seed),
                        direction=probe // m, sign=sign, settings=settings, shaping=pair.shaping,
                        collect_stats=True,
                    )
                )
    outcomes = pool.run(batch, specs)

    updates = []
    per_pair = 2 * probes
    for index, pair in enumerate(pairs):
        mine = outcomes[index * per_pair : (index + 1) * per_pair]
        probe_plus = np.array([o.objective for o in mine[0::2]])
        probe_minus = np.array([o.objective for o in mine[1::2]])
        if len(pair.envs) > 1:
            probe_plus, probe_minus = center_per_env(probe_plus, probe_minus, assignments[index])
        # A direction's rewards: the means over its episodes (with one episode, exactly the probe's values).
        objective_plus = probe_plus.reshape(directions, m).mean(axis=1)
        objective_minus = probe_minus.reshape(directions, m).mean(axis=1)
        deltas = np.stack([perturbation(run_seed, iteration, index, d, config.trainable, batch.params[index].size,
                                        batch.stats[index].size)
                           for d in range(directions)])
        new_params, sigma = ars_step(
            pair.params, deltas, objective_plus, objective_minus,
            top=config.top_at(iteration), step_size=config.step_at(iteration),
        )
        scale = config.step_at(iteration) / (config.top_at(iteration) * sigma) if sigma >= 1e-8 else 0.0
        chosen = np.asarray(assignments[index])
        probe_deltas = np.repeat(deltas, m, axis=0)
        env_norms = tuple(update_size(probe_deltas[chosen == env], probe_plus[chosen == env] / m,
                                      probe_minus[chosen == env] / m, scale=scale) if np.any(chosen == env) else 0.0
                          for env in range(len(pair.envs) or 1))
        stats = pair.stats.copy()
        for outcome in mine:  # merged in spec order: the same result for any number of workers
            stats.merge(outcome.stats)
        rewards = np.array([o.reward for o in mine])
        results = tuple(
            DirectionResult(env=int(env), terrain_seed=seed, objective=(plus.objective, minus.objective),
                            reward=(plus.reward, minus.reward), distance=(plus.distance, minus.distance),
                            fell=(bool(plus.fell), bool(minus.fell)), kicked=(bool(plus.kicked), bool(minus.kicked)))
            for env, seed, plus, minus in zip(assignments[index], terrain_seeds[index], mine[0::2], mine[1::2]))
        updates.append(
            PairUpdate(
                params=new_params,
                stats=stats,
                mean_reward=float(rewards.mean()),
                max_reward=float(rewards.max()),
                mean_objective=float(np.mean([o.objective for o in mine])),
                env_steps=int(sum(o.steps for o in mine)),
                falls=int(sum(o.fell for o in mine)),
                reward_std=sigma,
                directions=results,
                update_norm=portable_math.norm(new_params - np.asarray(pair.params, dtype=np.float64)),
                env_update_norms=env_norms,
            )
        )
    return updates


def evaluate_policies(pool, params_list, stats_list, episodes: list[dict]) -> list:
    """Unperturbed episodes (no learning, normaliser untouched).

    ``episodes``: dicts with ``policy`` (index), ``seed``, ``encoding``,
    ``terrain_seed`` and optional ``settings``.  Returns ``EpisodeOutcome``s in order.
    """
    batch = PolicyBatch(params=tuple(params_list), stats=tuple(stats_list))
    specs = [
        EpisodeSpec(
            policy=e["policy"], seed=int(e["seed"]), encoding=tuple(e["encoding"]), terrain_seed=int(e["terrain_seed"]),
            settings=_settings_tuple(e.get("settings", {})),
        )
        for e in episodes
    ]
    return pool.run(batch, specs)


def update_size(deltas, plus, minus, *, scale: float) -> float:
    """``scale`` |sum_k (plus_k - minus_k) deltas_k|: ``deltas`` (n, P), ``plus`` and ``minus`` (n,)."""
    deltas = np.asarray(deltas, dtype=np.float64).reshape(len(plus), -1)
    differences = np.asarray(plus, dtype=np.float64) - np.asarray(minus, dtype=np.float64)
    return float(abs(scale) * portable_math.norm(portable_math.combine(differences, deltas)))
