"""Sampling for learnability (Rutherford et al. 2024, "No Regrets: Investigating and Improving Regret
Approximations for Curriculum Discovery"), for ARS.

Start: the pre-trained agent and an empty buffer.  Every iteration, each of
``population`` level slots is, once the buffer holds levels, one of the
buffer's (drawn uniformly, without repeats) with probability
``buffer_probability``, and otherwise a fresh level from the box
(``RandomBox``, or the config's ``region``); the agent trains on them in
``ars_steps`` batched ARS steps.  Every ``refresh_every`` iterations the
buffer is refilled with the ``keep`` levels of highest learnability p (1 -
p) (``poet.curricula.parts.level_scores``; p the success rate of a level's
rollouts, kicked ones left out) among the candidates scored since the last
refill and the buffer's own levels.  The candidates are, with
``score_from = "training"``, the fresh levels the agent trained on, scored
from the very ARS rollouts it learned from (an ES learner's rollouts are
perturbed policies' episodes, so scoring costs no step); with
``score_from = "rollouts"``, as the paper does, ``candidates`` levels drawn
at each refill and scored by ``scoring_steps`` ARS steps that do not
update the agent (charged to evaluation).

The paper's defaults (JaxNav: 5000 levels drawn, the top 100 kept, half of
each batch from them, a refill every 50 updates) scaled to a `quick` run of
some 24 iterations here: 32 candidates, the top 8 kept, half the slots from
them, a refill every 4 iterations; ``docs/curricula.md`` says more.
"""

from __future__ import annotations

import dataclasses

from poet.curricula.interface.teacher import Lesson, Report, Teacher, Trainee
from poet.curricula.parts.level_scores import learnability, level_numbers
from poet.curricula.parts.population import Agent
from poet.curricula.parts.sources import BoxSettings

SCORE_FROM = ("training", "rollouts")


@dataclasses.dataclass
class Settings(BoxSettings):
    population: int = 8  # levels per ARS step
    buffer_probability: float = 0.5  # the mix: a slot's chance of a buffer level
    refresh_every: int = 4  # iterations between refills of the buffer
    keep: int = 8  # levels kept in the buffer (the paper's k)
    score_from: str = "training"
    candidates: int = 32  # with score_from "rollouts": levels drawn and scored at each refill (the paper's N)
    scoring_steps: int = 2  # with score_from "rollouts": ARS steps that score them (no update)

    def __post_init__(self):
        if self.population < 1:
            raise ValueError("population must be at least 1")
        if not 0.0 <= self.buffer_probability <= 1.0:
            raise ValueError(f"buffer_probability must be in [0, 1], got {self.buffer_probability}")
        if self.refresh_every < 1:
            raise ValueError(f"refresh_every must be at least 1, got {self.refresh_every}")
        if self.keep < 1:
            raise ValueError(f"keep must be at least 1, got {self.keep}")
        if self.score_from not in SCORE_FROM:
            raise ValueError(f"unknown score_from {self.score_from!r}; choose from {', '.join(SCORE_FROM)}")
        if self.score_from == "rollouts" and self.keep > self.candidates:
            raise ValueError(f"keep ({self.keep}) cannot exceed the candidates drawn ({self.candidates})")
        if self.scoring_steps < 1:
            raise ValueError(f"scoring_steps must be at least 1, got {self.scoring_steps}")
        BoxSettings.__post_init__(self)


@dataclasses.dataclass
class State:
    generalist: Agent
    buffer: list[int]  # env ids of the kept levels, highest learnability first
    scored_ids: list[int]  # the candidates' and the buffer's env ids, with the learnability last measured:
    scored_values: list[float]
    candidates: list[int]  # env ids scored since the last refill
    iteration: int = 0
    refills: int = 0
    current: list[int] = dataclasses.field(default_factory=list)  # env ids trained on this iteration


def top_levels(scores: dict, pool: list[int], keep: int) -> list[int]:
    """The ``keep`` env ids of ``pool`` with the highest ``scores`` (env id -> score; ties: the earlier in ``pool``)."""
    ranked = sorted(range(len(pool)), key=lambda i: (-scores[pool[i]], i))
    return [pool[i] for i in ranked[:keep]]


def mix(buffer: list[int], slots: int, buffer_probability: float, rng) -> list[int | None]:
    """Per slot an env id of ``buffer`` (distinct, uniformly drawn) or None for a fresh level."""
    left, chosen = list(buffer), []
    for _ in range(slots):
        if left and rng.random() < buffer_probability:
            chosen.append(left.pop(int(rng.integers(len(left)))))
        else:
            chosen.append(None)
    return chosen


class SamplingForLearnability(Teacher):
    name = "sfl"
    description = "SFL: one agent on a mix of fresh levels and the levels of highest learnability p(1-p)"
    Settings = Settings
    State = State
    keeps_own_archive = True
    budget_scaled = ("population",)

    def start(self) -> None:
        self.state = State(self.school.init_agent("generalist"), [], [], [], [])

    def _fresh(self, box, rng):
        env = self.school.make_env(box.draw(rng))
        self.school.archive.add(env)
        return env

    def _refill_due(self) -> bool:
        return (self.state.iteration + 1) % self.settings.refresh_every == 0

    def _retire_the_rest(self, *also) -> None:
        """Retire every active env that is neither kept, nor a candidate, nor trained on now (nor in ``also``)."""
        state = self.state
        alive = set(state.buffer) | set(state.candidates) | set(state.current) | set(also)
        for env_id in self.school.archive.active_ids():
            if env_id not in alive:
                self.school.archive.retire(env_id)

    def ask(self, rng):
        state, settings, archive = self.state, self.settings, self.school.archive
        box = self.settings.box()
        state.current = []
        self._retire_the_rest()
        steps = []
        if settings.score_from == "rollouts" and self._refill_due():
            scored = [self._fresh(box, rng) for _ in range(settings.candidates)]
            steps += [[Trainee(state.generalist, scored, learn=False)] for _ in range(settings.scoring_steps)]
        envs = [archive.env(env_id) if env_id is not None else self._fresh(box, rng)
                for env_id in mix(state.buffer, settings.population, settings.buffer_probability, rng)]
        state.current = [env.id for env in envs]
        steps += [[Trainee(state.generalist, envs)] for _ in range(self.school.config.ars_steps)]
        return Lesson(steps)

    def tell(self, lesson, results) -> Report:
        state, settings = self.state, self.settings
        scores = dict(zip(state.scored_ids, state.scored_values))
        numbers = level_numbers([step[0] for step in results])
        scored = 0
        for env_id, measured in numbers.items():
            scores[env_id] = learnability(measured["success"])
            scored += 1
            fresh = env_id not in state.buffer and env_id not in state.candidates
            from_scoring = any(not step[0].learn and env_id in {e.id for e in step[0].envs} for step in lesson.steps)
            if fresh and (from_scoring or settings.score_from == "training"):
                state.candidates.append(env_id)
        refilled = False
        if self._refill_due():
            pool = [env_id for env_id in dict.fromkeys(state.buffer + state.candidates) if env_id in scores]
            state.buffer = top_levels(scores, pool, settings.keep)
            scores = {env_id: scores[env_id] for env_id in state.buffer}
            state.candidates, refilled = [], True
            state.refills += 1
        state.scored_ids, state.scored_values = list(scores), [float(v) for v in scores.values()]
        self._retire_the_rest()
        state.iteration += 1
        buffer_scores = [scores[env_id] for env_id in state.buffer]
        return Report(progress={"buffer_levels": len(state.buffer), "levels_scored": scored,
                                "refills": state.refills, "refilled": int(refilled),
                                "buffer_learnability_mean": (sum(buffer_scores) / len(buffer_scores)
                                                             if buffer_scores else float("nan"))})

    def agents(self):
        return [self.state.generalist]

    def active_env_ids(self):
        return list(dict.fromkeys(self.state.current + self.state.buffer))
