"""Policies Modulating Trajectory Generators: four phase integrators, one per leg.

Each generator only lifts its foot: during swing (phase in [0, pi)) the foot
rises smoothly to ``LIFT_HEIGHT`` and comes down again (a cubic in the phase,
as in Lee et al. 2020); during stance (phase in [pi, 2 pi)) it adds nothing.
Everything else, including forward motion, comes from the policy's residuals.
The residuals are added to nominal foot positions under the hips (``nominal_feet``), or a
``stance_widening`` further out sideways: the policy (``policies.network``) has no bias terms to
shift its mean action with, so the stance's width is a setting of the controller.
"""

from __future__ import annotations

import numpy as np

from envs import portable_math
from envs.a1 import ABDUCTION_OFFSET, LEG_SIDE, STANCE_HEIGHT

BASE_FREQUENCY = 1.25  # Hz
LIFT_HEIGHT = 0.1  # m
TROT_PHASE_OFFSETS = np.array([0.0, np.pi, np.pi, 0.0])  # FR, FL, RR, RL: diagonal pairs together
RESIDUAL_SCALE = np.array([0.12, 0.10, 0.10])  # m, per axis (x, y, z)
FREQUENCY_SCALE = 0.5  # Hz
NOMINAL_FEET = np.stack([np.zeros(4), LEG_SIDE * ABDUCTION_OFFSET, np.full(4, STANCE_HEIGHT)], axis=1)
MAX_STANCE_WIDENING = 0.05  # m, either way: the legs' reach with the residuals on top
TWO_PI = 2 * np.pi


def nominal_feet(stance_widening: float = 0.0) -> np.ndarray:
    """Foot targets (4, 3) in the hip frames with zero residuals: each foot ``stance_widening`` m further out
    sideways than under its hip (inwards if negative). ValueError (one line) beyond +-MAX_STANCE_WIDENING."""
    try:
        widening = float(stance_widening)
    except (TypeError, ValueError):
        widening = float("nan")
    if isinstance(stance_widening, bool) or not abs(widening) <= MAX_STANCE_WIDENING:  # also refuses NaN
        raise ValueError(f"stance_widening must be a number in [-{MAX_STANCE_WIDENING}, {MAX_STANCE_WIDENING}] m")
    feet = NOMINAL_FEET.copy()
    feet[:, 1] += LEG_SIDE * widening
    return feet


def lift(phase: np.ndarray) -> np.ndarray:
    """Vertical foot offset (m) for each phase in [0, 2 pi): shape of ``phase``."""
    t = phase * (2 / np.pi)  # 0..2 over the swing
    # The rise 3t^2 - 2t^3 on [0, 1] and the fall 2t^3 - 9t^2 + 12t - 4 on
    # [1, 2] are one smoothstep of the distance to the nearer end.
    u = np.minimum(t, 2.0 - t)
    return np.where(phase < np.pi, LIFT_HEIGHT * u * u * (3.0 - 2.0 * u), 0.0)


class TrajectoryGenerators:
    """The four integrators and the mapping from a 16-value action to foot targets."""

    def __init__(self, dt: float, *, stance_widening: float = 0.0):
        self.dt = dt
        self.nominal = nominal_feet(stance_widening)
        self.stance_widening = float(stance_widening)
        self.phase = TROT_PHASE_OFFSETS.copy()

    def reset(self) -> None:
        self.phase = TROT_PHASE_OFFSETS.copy()

    def step(self, action: np.ndarray) -> np.ndarray:
        """Advance the phases and return foot targets in the hip frames, shape (4, 3).

        ``action`` has 16 values in [-1, 1]: 12 foot residuals (leg-major,
        x y z) then 4 frequency offsets.
        """
        frequency = BASE_FREQUENCY + FREQUENCY_SCALE * action[12:16]
        self.phase = (self.phase + (TWO_PI * self.dt) * frequency) % TWO_PI
        feet = self.nominal + action[:12].reshape(4, 3) * RESIDUAL_SCALE
        feet[:, 2] += lift(self.phase)
        return feet

    def features(self) -> np.ndarray:
        """cos and sin of each leg's phase, interleaved per leg: shape (8,)."""
        features = np.empty(8)
        features[0::2] = portable_math.cos(self.phase)  # the C library's, not NumPy's vectorised ones
        features[1::2] = portable_math.sin(self.phase)
        return features
