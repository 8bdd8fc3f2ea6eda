"""ALP-GMM (Portelas et al. 2019, "Teacher algorithms for curriculum learning of Deep RL in continuously
parameterized environments"), for ARS.

A task is an encoding (8,).  Each iteration: ``population`` tasks, each
drawn uniformly from the domain-randomisation box (``RandomBox``) during
the first ``fit_every`` tasks, with probability ``random_task_ratio``, or
before any fit; otherwise from the Gaussian mixture: a component chosen
in proportion to its mean absolute learning progress (ALP), a point drawn
from it, its ALP coordinate dropped and the rest clipped to [0, 1].  Then
``ars_steps`` batched ARS steps over the tasks.  Each task's return is the
mean ARS objective of its rollouts in the iteration; its ALP is |return -
return of the nearest earlier task| (``absolute_learning_progress``; 0
while there are at most 5 earlier tasks, as the reference code).  Every
``fit_every`` tasks, mixtures of ``min_components``..``max_components``
components (full covariance, ``poet.curricula.parts.gaussian_mixture``: EM in an
order of operations no CPU changes) are fitted on the last ``fit_every``
(task, ALP) points and the one with the lowest AIC is kept.  Defaults are the
paper's and its reference code's (20% random tasks, AIC, 2 to 9
components), except ``fit_every``: 250 episodes there, 64 tasks here (a
`medium` run sees about 800 tasks).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from poet.curricula.interface.teacher import Lesson, Report, Teacher, Trainee
from poet.curricula.parts import gaussian_mixture
from poet.curricula.parts.level_scores import level_numbers
from poet.curricula.parts.population import Agent
from poet.curricula.parts.sources import RandomBox
from terrains import ENCODING_SIZE

EARLIER_TASKS_BEFORE_ALP = 5  # the reference code computes ALP once it has more than 5 earlier tasks


@dataclasses.dataclass
class Settings:
    population: int = 8  # tasks per iteration
    random_task_ratio: float = 0.2
    fit_every: int = 64  # tasks between fits; the first fit after this many random tasks
    min_components: int = 2
    max_components: int = 9
    random_type_probability: float = 0.5  # the box random tasks come from: domain randomisation's

    def __post_init__(self):
        if self.population < 1:
            raise ValueError("population must be at least 1")
        if not 0.0 <= self.random_task_ratio <= 1.0:
            raise ValueError(f"random_task_ratio must be in [0, 1], got {self.random_task_ratio}")
        if not 1 <= self.min_components <= self.max_components:
            raise ValueError("min_components must be at least 1 and at most max_components")
        if self.fit_every <= self.max_components:
            raise ValueError(f"fit_every must exceed max_components ({self.max_components}), got {self.fit_every}")
        RandomBox(self.random_type_probability)


@dataclasses.dataclass
class Mixture:
    """A fitted Gaussian mixture over (task (8,), ALP): ``weights`` (k,), ``means`` (k, 9), ``covariances``
    (k, 9, 9)."""

    weights: list[float]
    means: list[list[float]]
    covariances: list[list[list[float]]]


@dataclasses.dataclass
class State:
    generalist: Agent
    tasks: list[list[float]]  # every task so far, (n, 8)
    returns: list[float]
    alps: list[float]
    mixture: Mixture | None = None
    fitted_at: int = 0  # tasks seen at the last fit
    current: list[int] = dataclasses.field(default_factory=list)  # env ids of this iteration's tasks


def absolute_learning_progress(task, task_return: float, earlier_tasks, earlier_returns) -> float:
    """|``task_return`` - the return of the earlier task nearest to ``task``| (Euclidean, first on ties);
    0 with at most ``EARLIER_TASKS_BEFORE_ALP`` earlier tasks."""
    if len(earlier_tasks) <= EARLIER_TASKS_BEFORE_ALP:
        return 0.0
    earlier = np.asarray(earlier_tasks, dtype=np.float64)
    squared = np.add.reduce((earlier - np.asarray(task, dtype=np.float64)) ** 2, axis=1)
    return float(abs(task_return - earlier_returns[int(np.argmin(squared))]))


def fit_mixture(points, *, components: range, seed: int) -> Mixture:
    """The Gaussian mixture (full covariance) with the lowest AIC on ``points`` (n, d) among ``components``."""
    points = np.asarray(points, dtype=np.float64)
    best, best_aic = None, np.inf
    for k in components:
        model = gaussian_mixture.fit(points, k, seed=seed)
        if model.aic() < best_aic:
            best, best_aic = model, model.aic()
    return Mixture(best.weights.tolist(), best.means.tolist(), best.covariances.tolist())


def draw_from_mixture(mixture: Mixture, rng: np.random.Generator) -> tuple:
    """A task (8,): a component drawn in proportion to its mean ALP (uniformly if none is positive), a point
    from it without its ALP coordinate, clipped to [0, 1]."""
    alp = np.maximum(np.array([mean[-1] for mean in mixture.means]), 0.0)
    p = alp / alp.sum() if alp.sum() > 0 else np.full(len(alp), 1.0 / len(alp))
    k = int(rng.choice(len(alp), p=p))
    low = gaussian_mixture.cholesky(mixture.covariances[k])
    point = np.array(mixture.means[k]) + gaussian_mixture.transform(low, rng.standard_normal(len(low)))
    return tuple(float(v) for v in np.clip(point[:ENCODING_SIZE], 0.0, 1.0))


class AlpGmm(Teacher):
    name = "alp-gmm"
    description = "ALP-GMM: one agent on tasks drawn where a Gaussian mixture finds absolute learning progress"
    Settings = Settings
    State = State
    keeps_own_archive = True
    budget_scaled = ("population",)

    def start(self) -> None:
        self.state = State(self.school.init_agent("generalist"), [], [], [])

    def ask(self, rng):
        state, settings, archive = self.state, self.settings, self.school.archive
        seen = len(state.tasks)
        if seen >= settings.fit_every and seen - state.fitted_at >= settings.fit_every:
            window = np.column_stack([state.tasks[-settings.fit_every:], state.alps[-settings.fit_every:]])
            state.mixture = fit_mixture(window, components=range(settings.min_components, settings.max_components + 1),
                                        seed=int(rng.integers(2**31)))
            state.fitted_at = seen
        for env_id in state.current:
            archive.retire(env_id)
        box, envs = RandomBox(settings.random_type_probability), []
        for _ in range(settings.population):
            uniform = state.mixture is None or rng.random() < settings.random_task_ratio
            env = self.school.make_env(box.draw(rng) if uniform else draw_from_mixture(state.mixture, rng))
            archive.add(env)
            envs.append(env)
        state.current = [env.id for env in envs]
        return Lesson.repeated([Trainee(state.generalist, envs)], self.school.config.ars_steps)

    def tell(self, lesson, results) -> Report:
        state = self.state
        numbers = level_numbers([step[0] for step in results])
        alps = []
        for env in lesson.steps[0][0].envs:
            if env.id not in numbers:  # no direction reached it (more tasks than directions)
                continue
            task_return = float(np.mean(numbers[env.id]["returns"]))
            alp = absolute_learning_progress(env.encoding, task_return, state.tasks, state.returns)
            state.tasks.append(list(env.encoding))
            state.returns.append(task_return)
            state.alps.append(alp)
            alps.append(alp)
        mixture = state.mixture
        return Report(progress={"tasks": len(state.tasks), "alp_mean": float(np.mean(alps)) if alps else float("nan"),
                                "mixture_components": len(mixture.weights) if mixture else 0})

    def agents(self):
        return [self.state.generalist]

    def active_env_ids(self):
        return list(self.state.current)
