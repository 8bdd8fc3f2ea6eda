"""Curricula: the thesis's five outer loops, baselines and the teachers of the automatic-curriculum literature,
all behind one teacher interface.

* ``interface``  what a teacher implements (``teacher``) and the registry of teachers by name (``registry``:
  built-in, from the ``poet.teachers`` entry points of installed packages, or registered in-process);
* ``engine``     what runs a teacher: the loop, the learner and services it is given, the budget, the
  checkpointed state, the held-out tests and the settings;
* ``parts``      what teachers are built from: environments, the archive, populations, sources of terrains,
  the minimal criterion, novelty, transfers, level replay and scores, ...;
* ``teachers``   the built-in teachers, one module per registered name.

``docs/curricula.md`` has the table of which parts make each algorithm; ``docs/adding-a-curriculum.md``
writes the smallest teacher out.  The names a teacher's module needs, and the engine's and parts' names that
experiment scripts use, are importable from here.
"""

from poet.curricula.engine.loop import CurriculumRun
from poet.curricula.engine.run_config import BUDGETS, CurriculumConfig, budget_config
from poet.curricula.engine.school import School
from poet.curricula.engine.scoring import score_agents
from poet.curricula.interface.registry import register, teacher, teachers
from poet.curricula.interface.teacher import (
    Lesson,
    NoSettings,
    Report,
    Rollout,
    ScoresAgents,
    StepResult,
    Teacher,
    Trainee,
)
from poet.curricula.parts.archive import Archive
from poet.curricula.parts.environment import Environment
from poet.curricula.parts.level_scores import level_numbers
from poet.curricula.parts.population import Agent
from poet.curricula.parts.sources import Mutation, load_grid, load_region
from poet.records.budget import PURPOSES, Budget
from poet.records.scores import answers

# The teacher interface, and the engine and parts that experiments build on.
__all__ = ["Agent", "Archive", "BUDGETS", "Budget", "CurriculumConfig", "CurriculumRun", "Environment", "Lesson",
           "Mutation", "NoSettings", "PURPOSES", "Report", "Rollout", "School", "ScoresAgents", "StepResult", "Teacher",
           "Trainee", "answers", "budget_config", "level_numbers", "load_grid", "load_region", "register",
           "score_agents", "teacher", "teachers"]
