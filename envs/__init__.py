"""Simulation: the Unitree A1 in PyBullet with PMTG control over procedural terrain."""

import gymnasium

from envs.errors import EnvSettingsError
from envs.locomotion import A1TerrainEnv
from envs.observation import (
    ACTION_SIZE,
    FOOT_CONTACT_SLICE,
    FOOT_CONTACTS_VERSION,
    OBSERVATION_SIZE,
    OBSERVATION_SLICES,
    OBSERVATION_VERSION,
    PROPRIOCEPTIVE_SIZE,
    YAW_RATE_COMMAND_INDEX,
)
from envs.pmtg import RESIDUAL_SCALE, nominal_feet

ENV_ID = "poet/A1Terrain-v0"
if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="envs.locomotion:A1TerrainEnv")

__all__ = [
    "ACTION_SIZE",
    "A1TerrainEnv",
    "ENV_ID",
    "EnvSettingsError",
    "FOOT_CONTACTS_VERSION",
    "FOOT_CONTACT_SLICE",
    "OBSERVATION_SIZE",
    "OBSERVATION_SLICES",
    "OBSERVATION_VERSION",
    "PROPRIOCEPTIVE_SIZE",
    "RESIDUAL_SCALE",
    "YAW_RATE_COMMAND_INDEX",
    "nominal_feet",
]
