"""Robust prioritised level replay (Jiang et al. 2021, "Replay-Guided Adversarial Environment Design"), for ARS.

Start: the pre-trained agent and an empty buffer of levels
(``poet.curricula.parts.level_replay``).  Each of an iteration's ``ars_steps``
ARS steps is, once the buffer is ``minimum_fill`` full, a replay step with
probability ``replay_probability`` and otherwise an exploration step:

* replay: ``population`` distinct levels drawn from the buffer by the
  replay distribution; the agent trains on them (a batched ARS step) and
  their scores are updated from that step's rollouts;
* exploration: ``population`` new levels from the domain-randomisation box
  (``RandomBox``), each with ``terrain_seeds_per_level`` terrain seeds (1,
  PLR's one terrain per level); the step's rollouts only score them (no
  update from them: robust PLR's point), and each enters the buffer if
  there is room or it scores above the buffer's lowest.  With
  ``new_levels_train`` the agent also learns from that step: an ES
  learner's rollouts are perturbed policies' episodes, so the levels are
  scored from the very rollouts it trains on and no step goes to scoring
  alone (ACCEL's edited children likewise).

A level's score is one of ``poet.curricula.parts.level_scores`` (``level_score``),
read from the ARS rollouts on it, which stand in for the critic PLR ranks
levels with.  Defaults are the reference code's BipedalWalker ones
(facebookresearch/dcd: replay 0.5, temperature 0.1, staleness 0.5, fill
0.5) except the buffer, 1000 there, which a 4 M-step run would spend a
fifth of its steps filling; ``docs/curricula.md`` says why each was chosen.
"""

from __future__ import annotations

import dataclasses

from poet.curricula.interface.teacher import Lesson, Report, Teacher, Trainee
from poet.curricula.parts.level_replay import Level, admit, draw_replay
from poet.curricula.parts.level_scores import check_level_score, level_numbers, score_level
from poet.curricula.parts.population import Agent
from poet.curricula.parts.sources import RandomBox


@dataclasses.dataclass
class Settings:
    population: int = 8  # levels per ARS step
    level_score: str = "regret"  # of the three, the one ahead at quick (results/level_scores)
    replay_probability: float = 0.5
    buffer_size: int = 128
    minimum_fill: float = 0.5  # replay only once the buffer is this full (dcd's rho)
    temperature: float = 0.1
    staleness_coefficient: float = 0.5
    random_type_probability: float = 0.5  # the box new levels come from: domain randomisation's
    new_level_height_scale: float = 1.0
    terrain_seeds_per_level: int = 1  # PLR's level is one terrain; more makes a level's score a mean over terrains
    new_levels_train: bool = False  # robust PLR scores new levels without an update; True trains on them too

    def __post_init__(self):
        if self.population < 1:
            raise ValueError("population must be at least 1")
        if self.terrain_seeds_per_level < 1:
            raise ValueError(f"terrain_seeds_per_level must be at least 1, got {self.terrain_seeds_per_level}")
        check_level_score(self.level_score)
        if not 0.0 <= self.replay_probability <= 1.0:
            raise ValueError(f"replay_probability must be in [0, 1], got {self.replay_probability}")
        if self.buffer_size < self.population:
            raise ValueError(f"buffer_size must be at least population ({self.population}), got {self.buffer_size}")
        if not 0.0 <= self.minimum_fill <= 1.0:
            raise ValueError(f"minimum_fill must be in [0, 1], got {self.minimum_fill}")
        if self.temperature <= 0.0:
            raise ValueError(f"temperature must be above 0, got {self.temperature}")
        if not 0.0 <= self.staleness_coefficient <= 1.0:
            raise ValueError(f"staleness_coefficient must be in [0, 1], got {self.staleness_coefficient}")
        self.box()

    def box(self) -> RandomBox:
        return RandomBox(self.random_type_probability, self.new_level_height_scale)


@dataclasses.dataclass
class State:
    generalist: Agent
    levels: list[Level]
    clock: int = 0  # ARS steps planned so far
    replays: int = 0  # replay steps taken so far
    explorations: int = 0


class PrioritisedLevelReplay(Teacher):
    name = "plr"
    description = "robust PLR: one agent replays a buffer of levels ranked by score; new levels only scored"
    Settings = Settings
    State = State
    keeps_own_archive = True
    budget_scaled = ("population",)

    def start(self) -> None:
        self.state = State(self.school.init_agent("generalist"), [])

    # ------------------------------------------------------------ lessons
    def _replay_ready(self) -> bool:
        return len(self.state.levels) >= max(1, self.settings.minimum_fill * self.settings.buffer_size)

    def _replay_step(self, rng) -> Trainee:
        state, settings = self.state, self.settings
        chosen = draw_replay(state.levels, settings.population, state.clock, rng, temperature=settings.temperature,
                             staleness_coefficient=settings.staleness_coefficient)
        for index in chosen:
            state.levels[index].last_played = state.clock
        return Trainee(state.generalist, [self.school.archive.env(state.levels[i].env_id) for i in chosen],
                       tag="replay")

    def _new_level(self, encoding, *, parent=None):
        env = self.school.make_env(encoding, parent=parent, terrain_seeds=self.settings.terrain_seeds_per_level)
        self.school.archive.add(env)
        return env

    def _exploration_step(self, rng) -> Trainee:
        box = self.settings.box()
        envs = [self._new_level(box.draw(rng)) for _ in range(self.settings.population)]
        return Trainee(self.state.generalist, envs, learn=self.settings.new_levels_train, tag="new")

    def ask(self, rng):
        steps = []
        for _ in range(self.school.config.ars_steps):
            replay = self._replay_ready() and rng.random() < self.settings.replay_probability
            steps.append([self._replay_step(rng) if replay else self._exploration_step(rng)])
            steps.extend(self._after_step(steps[-1][0], rng))
            self.state.clock += 1
        return Lesson(steps)

    def _after_step(self, trainee: Trainee, rng) -> list:
        """Extra steps after ``trainee``'s (ACCEL edits its replayed levels here); none for PLR."""
        return []

    # ------------------------------------------------------------ what happened
    def tell(self, lesson, results) -> Report:
        state = self.state
        by_id = {level.env_id: level for level in state.levels}
        admitted = rejected = 0
        for step, (result,) in zip(lesson.steps, results):
            trainee = step[0]
            numbers = level_numbers([result])
            if trainee.tag == "replay":
                state.replays += 1
                for env_id, measured in numbers.items():
                    level = by_id.get(env_id)
                    if level is None:  # replaced earlier in this lesson by a level that scored higher
                        continue
                    level.score = score_level(self.settings.level_score, measured, level.best_return)
                    level.best_return = max(level.best_return, max(measured["returns"]))
                continue
            state.explorations += 1
            for env in trainee.envs:
                if env.id not in numbers:  # no direction reached it (more levels than directions)
                    self.school.archive.retire(env.id)
                    continue
                level = Level(env.id, score_level(self.settings.level_score, numbers[env.id], float("-inf")),
                              state.clock, max(numbers[env.id]["returns"]))
                entered, evicted = admit(state.levels, level, self.settings.buffer_size)
                if evicted is not None:
                    self.school.archive.retire(evicted)
                    by_id.pop(evicted, None)
                if entered:
                    by_id[env.id] = level
                    admitted += 1
                else:
                    self.school.archive.retire(env.id)
                    rejected += 1
        scores = [level.score for level in state.levels]
        return Report(progress={"buffer_levels": len(state.levels), "levels_admitted": admitted,
                                "levels_rejected": rejected, "replay_steps": state.replays,
                                "exploration_steps": state.explorations,
                                "buffer_score_mean": sum(scores) / len(scores) if scores else float("nan"),
                                "buffer_score_max": max(scores) if scores else float("nan")})

    def agents(self):
        return [self.state.generalist]

    def active_env_ids(self):
        return [level.env_id for level in self.state.levels]
