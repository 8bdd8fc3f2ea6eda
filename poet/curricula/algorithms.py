"""The curricula by name, as ``poet run`` knows them."""

from __future__ import annotations

from poet.curricula import (close_poet, generalist, levels, open_generalist, open_poet, ramp, random_terrains,
                            specialists)

ALGORITHMS = {module.name: module for module in (specialists, generalist, open_poet, close_poet, open_generalist,
                                                    random_terrains, levels, ramp)}

DESCRIPTIONS = {
    "specialists": "Alg. 1: one agent per grid cell, MAP-Elites style",
    "generalist": "Alg. 2: one agent trained on sampled grid cells",
    "open-poet": "Alg. 3: POET, envs and agents coevolve (mutation, minimal criterion, novelty, transfers)",
    "close-poet": "Alg. 4: POET's pairs and transfers on the fixed grid",
    "open-generalist": "Alg. 5: one agent, POET-style terrain generation",
    "random": "baseline: one agent on terrains drawn at random each iteration (domain randomisation)",
    "levels": "baseline: one agent, four ladders of terrain levels, promoted and demoted",
    "ramp": "baseline: one agent, from flat ground towards target terrains, a step on each success",
}
