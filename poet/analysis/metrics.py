"""What a test episode scores: distance, falls, reward, and the one success rule (no fall and at least
``SUCCESS_DISTANCE_M`` in the 7-s episode), shared by the test sets, the comparisons and the teachers' level
scores.
"""

from __future__ import annotations

import numpy as np

SUCCESS_DISTANCE_M = 1.0  # m in the 7-s episode, without a fall


def success(distance_m, fell):
    """1.0 for an episode that did not fall and walked at least ``SUCCESS_DISTANCE_M``, else 0.0 (arrays too)."""
    return ((np.asarray(fell) == 0) & (np.asarray(distance_m, dtype=np.float64) >= SUCCESS_DISTANCE_M)).astype(np.float64)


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
