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
writes the smallest teacher out.  The names a teacher's module needs are importable from here.
"""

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
from poet.curricula.parts.environment import Environment
from poet.curricula.parts.population import Agent

__all__ = ["Agent", "Environment", "Lesson", "NoSettings", "Report", "Rollout", "ScoresAgents", "StepResult",
           "Teacher", "Trainee", "register", "teacher", "teachers"]
