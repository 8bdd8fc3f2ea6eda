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
