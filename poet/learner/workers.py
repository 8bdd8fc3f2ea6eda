"""Rollout workers: one simulation each, fed episodes one at a time, in-process or as Ray actors.

A batch is a ``PolicyBatch`` (the policies of this round and how to perturb
them, sent once per round) and a list of ``EpisodeSpec`` (a few integers and
settings each).  Workers regenerate perturbations from their counter-based
seeds, so no perturbation vector ever crosses the wire.  Results come back
in the order of the specs whatever order they finish in, so the learner's
arithmetic, and its result, does not depend on the number of workers.
"""

from __future__ import annotations

import dataclasses
import os
import socket
import time

import numpy as np

from envs import OBSERVATION_SIZE, A1TerrainEnv, libm
from poet.learner.rollout import NO_SHAPING, Shaping, run_episode
from policies.network import NUM_PARAMETERS, GRUPolicy, hidden_size_of, parameter_mask
from policies.normalizer import Normalizer, RunningStats

THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS")
# Ray reads this when it is imported: a local instance then binds 127.0.0.1
# only, instead of the host's address and all interfaces.  Set it here, before
# anything of ours imports ray; ``start_ray`` also fixes it up if ray came first.
os.environ.setdefault("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")
os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")


class ClusterError(ValueError):
    """A Ray cluster address that is malformed or where nothing answers; the message is one line."""


def perturbation(run_seed: int, iteration: int, pair: int, direction: int, trainable: str = "all",
                 size: int = NUM_PARAMETERS, observation_size: int = OBSERVATION_SIZE) -> np.ndarray:
    """The ARS search direction for (run, iteration, pair, direction): N(0, 1) of shape (size,), the policy's
    parameter count (``policies.network.num_parameters``) for a policy reading ``observation_size`` values.

    Zero outside the ``trainable`` parameters (``policies.network.parameter_mask``).
    """
    delta = np.random.default_rng([run_seed, iteration, pair, direction, 0xA55]).standard_normal(size)
    if trainable != "all":
        delta *= _mask(trainable, size, observation_size)
    return delta


_MASKS: dict = {}


def _mask(trainable: str, size: int, observation_size: int) -> np.ndarray:
    key = trainable, size, observation_size
    if key not in _MASKS:
        _MASKS[key] = parameter_mask(trainable, hidden_size_of(size, observation_size), observation_size)
    return _MASKS[key]


@dataclasses.dataclass(frozen=True)
class PolicyBatch:
    """What is sent once per round: ``params[i]`` and ``stats[i]`` of each policy ``i``."""

    params: tuple
    stats: tuple
    run_seed: int = 0
    iteration: int = 0
    noise: float = 0.0
    trainable: str = "all"


@dataclasses.dataclass(frozen=True)
class EpisodeSpec:
    """One episode: which policy, which perturbation (``direction`` None = none), where, how."""

    policy: int
    seed: int
    encoding: tuple
    terrain_seed: int
    direction: int | None = None
    sign: int = 1
    settings: tuple = ()  # env settings as sorted (name, value) pairs
    shaping: Shaping = NO_SHAPING
    collect_stats: bool = False


@dataclasses.dataclass
class EpisodeOutcome:
    reward: float
    objective: float
    distance: float
    fell: bool
    steps: int
    stats: RunningStats | None
    final_heading_deg: float = 0.0
    mean_yaw_rate: float = 0.0
    mean_yaw_rate_command: float = 0.0
    kicked: bool = False  # the strong push came


class RolloutWorker:
    """Owns one ``A1TerrainEnv`` (one PyBullet client, one terrain cache) and runs episodes."""

    def __init__(self, pin_threads: bool = True):
        if pin_threads:
            for name in THREAD_VARIABLES:
                os.environ[name] = "1"

        self.env = A1TerrainEnv()
        # Settings a spec leaves out take these defaults, so an episode never
        # depends on what this worker ran before.
        self._default_settings = {name: getattr(self.env, name) for name in self.env.SETTINGS if name != "reward"}
        self._default_settings["reward"] = self.env.reward_name
        self.reset_timings()

    def reset_timings(self) -> None:
        self._timing_start, self._episode_seconds = time.perf_counter(), 0.0
        self.env.terrain_switch_seconds = 0.0

    def timings(self) -> dict:
        """Seconds since ``reset_timings``: in all, in episodes, and in terrain changes (within episodes)."""
        return {"wall_s": time.perf_counter() - self._timing_start, "episode_s": self._episode_seconds,
                "terrain_switch_s": self.env.terrain_switch_seconds}

    def _policy(self, batch: PolicyBatch, spec: EpisodeSpec) -> GRUPolicy:
        params = np.asarray(batch.params[spec.policy], dtype=np.float64)
        if spec.direction is not None:
            delta = perturbation(batch.run_seed, batch.iteration, spec.policy, spec.direction, batch.trainable,
                                 params.size, batch.stats[spec.policy].size)
            params = params + spec.sign * batch.noise * delta
        return GRUPolicy(params, Normalizer(batch.stats[spec.policy]))

    def run(self, batch: PolicyBatch, spec: EpisodeSpec) -> EpisodeOutcome:
        started = time.perf_counter()
        self.env.configure(**{**self._default_settings, **dict(spec.settings)})
        result = run_episode(
            self.env,
            self._policy(batch, spec),
            seed=spec.seed,
            options={"encoding": spec.encoding, "terrain_seed": spec.terrain_seed},
            shaping=spec.shaping,
            keep_observations=spec.collect_stats,
        )
        stats = None
        if spec.collect_stats:
            stats = RunningStats(result.observations.shape[1])
            stats.push_batch(result.observations)
        self._episode_seconds += time.perf_counter() - started
        return EpisodeOutcome(result.reward, result.objective, result.distance, result.fell, result.steps, stats,
                              result.final_heading_deg, result.mean_yaw_rate, result.mean_yaw_rate_command,
                              result.kicked)

    def pid(self) -> int:
        return os.getpid()

    def arithmetic(self) -> dict:
        """What this process computes with (``envs.libm.describe``) and where it runs."""
        return {**libm.describe(), "host": socket.gethostname(), "pid": os.getpid()}


def terrain_order(specs: list[EpisodeSpec]) -> list[int]:
    """Spec indices grouped by terrain (stable within a terrain): a worker then changes terrain rarely.

    Results are still returned in spec order, and each episode is a pure
    function of its spec, so the order changes no result.
    """
    return sorted(range(len(specs)), key=lambda i: (specs[i].encoding, specs[i].terrain_seed))


class LocalPool:
    """Runs every episode in this process, one after another (no Ray)."""

    def __init__(self):
        self.worker = RolloutWorker(pin_threads=False)
        self.num_workers = 1

    def run(self, batch: PolicyBatch, specs: list[EpisodeSpec]) -> list[EpisodeOutcome]:
        results = [None] * len(specs)
        for index in terrain_order(specs):
            results[index] = self.worker.run(batch, specs[index])
        return results

    def reset_timings(self) -> None:
        self.worker.reset_timings()

    def timings(self) -> list[dict]:
        return [self.worker.timings()]

    def close(self) -> None:
        self.worker.env.close()


class RayPool:
    """Persistent Ray actors, one episode handed to each as soon as it is free.

    Falling robots end episodes early, so episodes are queued and dealt out
    as results arrive (``ray.wait``) rather than split evenly in advance.  If
    an actor dies, a new one replaces it and its unfinished episodes run
    again; episodes are pure functions of their spec, so the round's result
    is the same as without the fault.
    """

    def __init__(self, num_workers: int, *, in_flight_per_worker: int = 2):
        import ray

        self._ray = ray
        self._actor_class = ray.remote(num_cpus=1, max_restarts=0)(RolloutWorker)
        self.num_workers = num_workers
        self.in_flight_per_worker = in_flight_per_worker
        self.actors = [self._actor_class.remote() for _ in range(num_workers)]
        self.replaced_actors = 0
        self._check_arithmetic(self.actors)  # also waits until all are up

    def run(self, batch: PolicyBatch, specs: list[EpisodeSpec], *, on_submitted=None) -> list[EpisodeOutcome]:
        """Outcomes of ``specs``, in their order.  ``on_submitted(pool)`` runs once the first episodes are out."""
        ray = self._ray
        batch_ref = ray.put(batch)
        queue = terrain_order(specs)  # spec indices not yet handed out, grouped by terrain
        rank = {index: position for position, index in enumerate(queue)}
        results: list[EpisodeOutcome | None] = [None] * len(specs)
        pending: dict = {}  # object ref -> (spec index, actor slot)

        def submit(slot: int) -> None:
            index = queue.pop(0)
            pending[self.actors[slot].run.remote(batch_ref, specs[index])] = (index, slot)

        for _ in range(self.in_flight_per_worker):
            for slot in range(self.num_workers):
                if queue:
                    submit(slot)
        if on_submitted is not None:
            on_submitted(self)
        while pending:
            (ref,), _ = ray.wait(list(pending), num_returns=1)
            index, slot = pending.pop(ref)
            try:
                results[index] = ray.get(ref)
            except (ray.exceptions.RayActorError, ray.exceptions.WorkerCrashedError):
                # The actor died: requeue this episode and the others it held, start a new actor.
                lost = [index]
                for other_ref, (other_index, other_slot) in list(pending.items()):
                    if other_slot == slot:
                        del pending[other_ref]
                        lost.append(other_index)
                queue[:0] = sorted(lost, key=rank.__getitem__)
                ray.kill(self.actors[slot], no_restart=True)
                self.actors[slot] = self._actor_class.remote()
                self._check_arithmetic([self.actors[slot]])
                self.replaced_actors += 1
                for _ in range(self.in_flight_per_worker):
                    if queue:
                        submit(slot)
                continue
            if queue:
                submit(slot)
        return results

    def _check_arithmetic(self, actors) -> None:
        """LibmMismatch (one line) if a worker's C library computes otherwise than this process's."""
        expected = libm.fingerprint()
        for found in self._ray.get([actor.arithmetic.remote() for actor in actors]):
            if found["libm_fingerprint"] != expected:
                pinned = "pinned" if found["libm_pinned"] else "not pinned"
                raise libm.LibmMismatch(
                    f"the Ray worker on {found['host']} ({found['libc']}, {pinned}) computes the C library's maths "
                    f"differently from this process (fingerprint {found['libm_fingerprint']}, here {expected}): "
                    f"its results would differ; use nodes with this glibc, started with "
                    f"GLIBC_TUNABLES={libm.PINNED_TUNABLE}")

    def reset_timings(self) -> None:
        self._ray.get([actor.reset_timings.remote() for actor in self.actors])

    def timings(self) -> list[dict]:
        """Each actor's ``RolloutWorker.timings``."""
        return self._ray.get([actor.timings.remote() for actor in self.actors])

    def close(self) -> None:
        for actor in self.actors:
            self._ray.kill(actor, no_restart=True)
        self.actors = []


def check_cluster_address(address: str, *, timeout: float = 5.0) -> None:
    """ClusterError (one line) unless something accepts connections at ``address`` (HOST:PORT).

    Without this, ``ray.init`` waits for minutes on an address where no
    cluster runs, printing its internal log lines.  "auto" is left to Ray.
    """
    if address == "auto":
        return
    host, _, port = address.removeprefix("ray://").rpartition(":")
    if not host or not port.isdigit():
        raise ClusterError(f"--address {address!r} must be HOST:PORT")
    try:
        socket.create_connection((host, int(port)), timeout=timeout).close()
    except OSError as error:
        raise ClusterError(f"no Ray cluster answers at {address} ({error.strerror or error})") from None


def start_ray(*, address: str | None = None, num_workers: int | None = None) -> int:
    """Start Ray on this machine (loopback only, no dashboard) or join ``address``; returns the worker count.

    Locally, Ray is told to stay on 127.0.0.1: by default it listens on the
    host's network address and on all interfaces.
    """
    import ray
    from ray._private import ray_constants

    if ray.is_initialized():
        return num_workers or int(ray.cluster_resources().get("CPU", 1))

    worker_env = {name: "1" for name in THREAD_VARIABLES}
    if libm.is_pinned():
        # A worker starts with this environment, on this machine or a node that joined elsewhere, so glibc
        # chooses its maths functions as this process did; ``RayPool`` checks that each one does.
        worker_env["GLIBC_TUNABLES"] = libm.pinned_tunables(os.environ.get("GLIBC_TUNABLES"))
    common = dict(include_dashboard=False, log_to_driver=False, runtime_env={"env_vars": worker_env})
    if address:
        check_cluster_address(address)
        ray.init(address=address, **common)
        return num_workers or max(1, int(ray.cluster_resources().get("CPU", 1)))
    num_workers = num_workers or os.cpu_count() or 1
    # If ray was imported before our environment variable was set, apply it now.
    ray_constants.ENABLE_RAY_CLUSTER = False
    os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"
    # Ray starts its workers at niceness 15 so that they yield to its own daemons; here the workers are the
    # computation, and beside any other busy process they would get a twentieth of a core. They run at the
    # niceness of this command instead (``nice -n 19 poet run ...`` then lowers all of it).
    ray.init(num_cpus=num_workers, _node_ip_address="127.0.0.1", _system_config={"worker_niceness": 0}, **common)
    return num_workers


def make_pool(*, workers: int | None = None, address: str | None = None, local: bool = False):
    """A ``LocalPool`` if ``local``, else a ``RayPool`` with one actor per core (or per cluster CPU)."""
    if local:
        return LocalPool()
    count = start_ray(address=address, num_workers=workers)
    return RayPool(count)
