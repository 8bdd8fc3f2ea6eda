"""What the analysis shows of a test episode: the x axes, the metrics and how each compares; the success rule
itself is ``poet.records.scores``'s, shared by the test sets, the comparisons and the teachers' level scores.
"""

from __future__ import annotations

from poet.records.scores import SUCCESS_DISTANCE_M, success  # noqa: F401 (the analysis's names)

X_AXES = {"env_steps": "env steps (charged)", "update_steps": "env steps in ARS updates",
          "iteration": "iteration", "wall_time": "wall time (s)"}

METRICS = {"reward": "test reward per episode", "distance": "test distance (m in 7 s)",
           "falls": "test falls (fraction of episodes)", "success": "test success (fraction of episodes)"}

# Per (iteration, terrain) one agent answers for a population (``answers``: chosen on held-out terrain seeds).
_VALUE_COLUMNS = {"reward": "reward", "distance": "distance_m", "falls": "fell", "success": "success"}

# (column of ``answers``, True when higher is better, label)
COMPARE_METRICS = {
    "distance": ("distance_m", True, "test distance (m in 7 s)"),
    "success": ("success", True, "success rate"),
    "falls": ("fell", False, "fall rate"),
}
