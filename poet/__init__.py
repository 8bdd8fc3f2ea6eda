"""poet: open-ended curriculum learning of legged locomotion (learning, curricula, CLI).

The code is in one-way layers, each importing only from its own and the ones before it (``LAYERS``, lowest
first; ``tests/unit/test_layout.py`` holds the code to it):

* ``poet`` itself (this module: the version and the layers), ``terrains`` (the encoding and height maps),
  ``envs`` (the A1 in PyBullet), ``policies`` (networks and policy files);
* ``poet.records``: what a run writes and reads (settings from JSON, run directories, event files, the budget,
  the success rule and test summaries);
* ``poet.learner``: rollouts, workers, ARS and pre-training;
* ``poet.curricula``: the parts teachers are built from (environments, agents, archives, ...), the teacher
  interface (what a teacher implements, its lessons and its state's codec), the engine that runs teachers (and
  the package's exports), the built-in teachers;
* ``poet.analysis``: reading run directories (statistics, curves, comparisons, plots);
* ``poet.commands``: the back-ends of the commands beyond training (evaluate, render, robustness, bench,
  sweeps, final tests, the report);
* ``poet.cli``: the ``poet`` command line.

Imports sit at the top of a module, where a reader looks for them.  One inside a function puts off a heavy
library (PyBullet, Ray, pandas, matplotlib, ...; ``HEAVY`` in the layout tests) that the module does not load
anyway, and ``poet.cli``'s modules import only the standard library at their top, their handlers importing the
back-ends when a command runs, so ``poet --help`` stays fast.
"""

__version__ = "0.1.0"

LAYERS = (
    ("poet",),
    ("terrains",),
    ("envs",),
    ("policies",),
    ("poet.records",),
    ("poet.learner",),
    ("poet.curricula.parts",),
    ("poet.curricula.interface",),
    ("poet.curricula.engine",),
    ("poet.curricula",),
    ("poet.curricula.teachers",),
    ("poet.analysis",),
    ("poet.commands",),
    ("poet.cli", "poet.__main__"),
)
