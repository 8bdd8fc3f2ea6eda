"""The teacher interface: what every curriculum implements (``start``, ``ask``, ``tell``), and what it is told.

A run is a loop of iterations.  In each, the engine

1. asks the teacher for a ``Lesson``: this iteration's ARS steps, each a
   list of ``Trainee`` (an agent and the env list it trains on); the
   trainees of one step go out in one batch;
2. runs the steps in order, updating the trainees' agents in place;
3. tells the teacher what happened (``StepResult`` per step and trainee:
   every rollout with the env it ran on, its return, distance and fall,
   and a copy of the agent after the step), and the teacher answers with
   a ``Report``;
4. tests the teacher's ``agents()``, logs and checkpoints.

The teacher keeps what it needs in ``self.state``, an instance of its
``State`` dataclass, which the checkpoint saves and restores exactly
(``poet.curricula.interface.state``); its options are an instance of its
``Settings`` dataclass, read from its own config section.  Whatever it
needs to decide (score agents, make envs, the archive of every env the run
trained on, the grid) comes through the ``School`` it is built with
(``poet.curricula.engine.school``).  ``docs/adding-a-curriculum.md`` writes the
smallest one out.
"""

from __future__ import annotations

import abc
import dataclasses
from typing import ClassVar

import numpy as np

from poet.curricula.interface.state import StateError, check_state_type
from poet.curricula.parts.archive import MEASURED_COLUMNS
from poet.curricula.parts.environment import Environment
from poet.curricula.parts.population import Agent


@dataclasses.dataclass
class Trainee:
    """One ARS pair of a step: ``agent`` (updated in place) and the envs its directions are spread over.

    ``learn=False``: a scoring step (robust PLR's "no exploratory updates"):
    the step's rollouts run and are reported, but the agent is left as it was
    and the steps are charged to evaluation.  ``tag``: the teacher's own name
    for the step (PLR's "replay" and "new"), handed back with the results.
    """

    agent: Agent
    envs: list[Environment]
    learn: bool = True
    tag: str = ""


@dataclasses.dataclass
class Lesson:
    """This iteration's training: ``steps[k]`` is the k-th ARS step, one ``Trainee`` per pair.

    A lesson of one step is run the budget's ``ars_steps`` times (the same trainees on the same envs) unless
    ``repeat`` is False; a lesson of several steps runs as it is.  ``Lesson.step(trainees)`` is the one-step
    lesson.
    """

    steps: list[list[Trainee]]
    repeat: bool = True

    @classmethod
    def step(cls, trainees: list[Trainee]) -> "Lesson":
        """One ARS step of ``trainees``, repeated for the budget's ``ars_steps``."""
        return cls([list(trainees)])

    @classmethod
    def repeated(cls, trainees: list[Trainee], steps: int) -> "Lesson":
        """``steps`` ARS steps of the same trainees on the same env lists."""
        return cls([list(trainees) for _ in range(steps)])


@dataclasses.dataclass(frozen=True)
class Rollout:
    """One training episode: the env (id) and terrain seed it ran on, the objective ARS optimised, the env
    reward, the distance walked (m) and whether the robot fell; ``direction`` and ``sign`` (+1, -1) say which
    ARS probe it was (-1 and 0 for a learner without directions); ``kicked``, whether the strong push came,
    which a level's score then leaves out (it would read the kick, not the terrain)."""

    env_id: int
    terrain_seed: int
    objective: float
    reward: float
    distance: float
    fell: bool
    direction: int = -1
    sign: int = 0
    kicked: bool = False


@dataclasses.dataclass
class StepResult:
    """What one trainee's ARS step did: its rollouts (2 per direction: +, -), the size of the update it made
    to the parameters (or would have made, for a scoring step), the env steps it took, ``agent``, a copy of
    the agent after the step, and ``env_update_norms``, per env id the size of the update its directions alone
    make (``poet.curricula.parts.level_scores.update_size``)."""

    agent: Agent
    rollouts: tuple
    update_norm: float = 0.0
    env_steps: int = 0
    env_update_norms: dict = dataclasses.field(default_factory=dict)

    def per_env(self) -> dict[int, dict]:
        """Per env id: ``episodes``, mean ``objective``, mean ``distance`` and ``falls`` of its rollouts."""
        out: dict[int, dict] = {}
        for env_id in dict.fromkeys(r.env_id for r in self.rollouts):
            mine = [r for r in self.rollouts if r.env_id == env_id]
            out[env_id] = {"episodes": len(mine), "objective": float(np.mean([r.objective for r in mine])),
                           "distance": float(np.mean([r.distance for r in mine])),
                           "falls": int(sum(r.fell for r in mine))}
        return out


@dataclasses.dataclass
class Report:
    """A teacher's answer to ``tell``.

    ``agents_replaced``: agents of the run replaced by another agent chosen
    by score (a transfer taken, a grid cell's or the generalist's agent
    replaced by its better-scoring trained copy); None (the default): the
    engine counts the agents of ``agents()`` that are other objects than
    before the lesson under the same name.  ``progress``: named
    numbers for ``progress.csv`` (ladder levels, ramp positions, cell
    scores).  ``logs``: rows for the teacher's own CSV logs, by log name
    (``Teacher.logs`` gives each log's columns).
    """

    agents_replaced: int | None = None
    progress: dict = dataclasses.field(default_factory=dict)
    logs: dict = dataclasses.field(default_factory=dict)


@dataclasses.dataclass
class NoSettings:
    """A teacher without options of its own."""


class Teacher(abc.ABC):
    """A curriculum.  Subclasses set ``name``, ``description``, ``Settings`` and ``State`` and implement
    ``start``, ``ask``, ``tell`` and ``agents``; ``register`` checks that they do.

    ``uses_grid``: it reads the hand-made grid (``school.grid``).
    ``keeps_own_archive``: it retires archived envs itself (a replay buffer, POET's active pairs); by default
    the engine does, retiring every active env the lesson does not train on.  Either way the engine adds
    the lesson's envs that are not archived yet (``School.admit``).
    ``archive_columns``: what it measures of an env when adding it (``archive.add(env, novelty=...,
    criterion_score=...)``), written as ``archive.csv``'s columns of those names; POET's, not every archive's.
    ``budget_scaled``: the settings a budget's preset may set (``poet.records.budget.BUDGETS``: ``population``,
    ``children``, ``transfer_every``); the others keep the teacher's defaults at every budget.
    ``logs``: its own CSV logs beside ``progress.csv``, name -> columns.
    A teacher that scores agents itself subclasses ``ScoresAgents`` instead.
    """

    name: ClassVar[str] = ""
    description: ClassVar[str] = ""
    Settings: ClassVar[type] = NoSettings
    State: ClassVar[type] = type(None)
    uses_grid: ClassVar[bool] = False
    budget_scaled: ClassVar[tuple] = ()
    keeps_own_archive: ClassVar[bool] = False
    archive_columns: ClassVar[tuple] = ()
    logs: ClassVar[dict] = {}

    def __init__(self, school, settings=None):
        self.school = school
        self.settings = self.Settings() if settings is None else settings
        self.state = None

    @abc.abstractmethod
    def start(self) -> None:
        """Set ``self.state`` to the state at iteration 0 (it may score the init agent)."""

    @abc.abstractmethod
    def ask(self, rng: np.random.Generator) -> Lesson:
        """This iteration's lesson; ``rng`` is the iteration's generator (a function of run seed and iteration)."""

    @abc.abstractmethod
    def tell(self, lesson: Lesson, results: list[list[StepResult]]) -> Report:
        """What the lesson did: ``results[k][i]`` is step k's trainee i."""

    @abc.abstractmethod
    def agents(self) -> list[Agent]:
        """The run's agents now, the ones the test set scores and the run directory keeps."""

    def active_env_ids(self) -> list[int]:
        """The envs the teacher trains on now (``metrics.csv``'s ``active_envs``); default the archive's active."""
        return self.school.archive.active_ids()


class ScoresAgents(Teacher, abc.ABC):
    """A teacher that scores agents itself, on fixed evaluation episodes (``school.score``,
    ``school.score_pairs``): the minimal criterion, transfers, grid cells, a ladder's promotions.  It needs this
    toolkit's learner, so the gymnasium wrapper (``poet.curricula.engine.gym_wrapper``) refuses it, and the
    school refuses to score for a teacher that is not one."""


REQUIRED = ("start", "ask", "tell", "agents")


def check_teacher(cls) -> None:
    """ValueError (one line) naming what ``cls`` lacks to be a teacher."""
    label = getattr(cls, "__name__", repr(cls))
    if not isinstance(cls, type) or not issubclass(cls, Teacher):
        missing = [m for m in REQUIRED if not callable(getattr(cls, m, None))]
        raise ValueError(f"{label} is not a poet.curricula.interface.teacher.Teacher subclass"
                         + (f" (it lacks {', '.join(missing)})" if missing else ""))
    missing = sorted(getattr(cls, "__abstractmethods__", ()))
    if missing:
        raise ValueError(f"teacher {label} does not implement {', '.join(missing)}")
    problems = []
    if not cls.name:
        problems.append("a name")
    if not dataclasses.is_dataclass(cls.Settings):
        problems.append("a Settings dataclass")
    if not dataclasses.is_dataclass(cls.State):
        problems.append("a State dataclass")
    if problems:
        raise ValueError(f"teacher {label} lacks {', '.join(problems)}")
    strange = [name for name in cls.archive_columns if name not in MEASURED_COLUMNS]
    if strange:
        raise ValueError(f"teacher {label}: archive_columns names {strange}; choose from {', '.join(MEASURED_COLUMNS)}")
    fields = {f.name for f in dataclasses.fields(cls.Settings)}
    unknown = [name for name in cls.budget_scaled if name not in fields]
    if unknown:
        raise ValueError(f"teacher {label}: budget_scaled names {unknown}, which are not among its settings")
    try:
        check_state_type(cls.State, f"teacher {label}'s State")
    except StateError as error:
        raise ValueError(str(error)) from None
