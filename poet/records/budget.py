"""Env steps counted by what they were for; a run stops when the charged ones reach its budget.

Test-set episodes are recorded but not charged, so a run's budget buys the
same learning whatever its test schedule.
"""

from __future__ import annotations

import dataclasses

PURPOSES = ("optimisation", "evaluation", "criterion", "transfer", "test")
CHARGED = PURPOSES[:-1]


@dataclasses.dataclass
class Budget:
    limit: int
    steps: dict = dataclasses.field(default_factory=lambda: {p: 0 for p in PURPOSES})

    def add(self, purpose: str, steps: int) -> None:
        if purpose not in PURPOSES:
            raise ValueError(f"unknown purpose {purpose!r}; choose from {PURPOSES}")
        self.steps[purpose] += int(steps)

    @property
    def charged(self) -> int:
        return sum(self.steps[p] for p in CHARGED)

    @property
    def exhausted(self) -> bool:
        return self.charged >= self.limit

    def to_json(self) -> dict:
        return {"limit": self.limit, "steps": dict(self.steps)}

    @classmethod
    def from_json(cls, data: dict) -> "Budget":
        return cls(int(data["limit"]), {p: int(data["steps"].get(p, 0)) for p in PURPOSES})


# Budgets: what a run may spend, and the scale of the algorithms that fits it (keys as in a config).
BUDGETS = {
    "smoke": {"budget_env_steps": 60_000, "population": 2, "children": 4, "ars_steps": 1, "eval_episodes": 1,
              "ars": {"directions": 4, "top_directions": 2}, "test_every": 2, "test_episodes": 1,
              "test_terrain_seeds": 1, "transfer_every": 2},
    "quick": {"budget_env_steps": 1_300_000},
    # The long settings with the budget that experiments/scripts/medium_budget.py chose (docs/curricula.md).
    "medium": {"budget_env_steps": 4_000_000, "population": 16, "children": 16, "ars_steps": 3,
               "test_every": 5, "test_episodes": 2},
    "long": {"budget_env_steps": 20_000_000, "population": 16, "children": 16, "ars_steps": 3,
             "test_every": 5, "test_episodes": 2},
    "thesis": {"budget_env_steps": 900_000_000, "population": 32, "children": 32, "ars_steps": 10,
               "ars": {"directions": 32, "top_directions": 16}, "test_every": 10, "test_episodes": 2,
               "transfer_every": 1},
}
