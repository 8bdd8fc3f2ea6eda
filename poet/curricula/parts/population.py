"""Agents, and (env, agent) pairs with a capacity: when full, the oldest pair leaves (its env stays archived)."""

from __future__ import annotations

import dataclasses

import numpy as np

from policies.normalizer import RunningStats


@dataclasses.dataclass
class Agent:
    """``params`` (NUM_PARAMETERS,) and observation statistics; ``origin`` says where it came from."""

    name: str
    params: np.ndarray
    stats: RunningStats
    origin: str = ""

    def copy(self, name: str | None = None, origin: str | None = None) -> "Agent":
        return Agent(name or self.name, np.array(self.params, dtype=np.float64), self.stats.copy(),
                     self.origin if origin is None else origin)

    def fingerprint(self) -> bytes:
        """Equal for agents that act identically (same parameters and statistics)."""
        return (np.asarray(self.params).tobytes() + np.asarray(self.stats.mean).tobytes()
                + np.asarray(self.stats.m2).tobytes() + np.float64(self.stats.count).tobytes())


@dataclasses.dataclass
class Member:
    env_id: int
    agent: Agent | None  # None for a generalist's env list


@dataclasses.dataclass
class Population:
    """Members in admission order; ``add`` retires and returns the oldest member when over ``capacity``."""

    capacity: int
    members: list[Member] = dataclasses.field(default_factory=list)

    def __post_init__(self):
        if self.capacity < 1:
            raise ValueError("population capacity must be at least 1")
        self.members = list(self.members)

    def __len__(self) -> int:
        return len(self.members)

    def add(self, member: Member) -> Member | None:
        self.members.append(member)
        if len(self.members) > self.capacity:
            return self.members.pop(0)
        return None

    def env_ids(self) -> list[int]:
        return [m.env_id for m in self.members]

    def agents(self) -> list[Agent]:
        return [m.agent for m in self.members if m.agent is not None]
