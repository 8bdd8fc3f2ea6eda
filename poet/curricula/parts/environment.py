"""A training env: an encoding (8,) plus the few fixed terrain seeds its episodes are drawn on.

Training and evaluation episodes on an env use one of its ``terrain_seeds``
(4 by default): an agent does not learn one height map, and a worker's
terrain cache holds every map it meets.  Evaluation episodes use fixed
episode seeds, so two agents scored on one env meet the same episodes.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from terrains import validate_encoding

TERRAIN_SEEDS_PER_ENV = 4


def derived_seed(*words: int) -> int:
    """A 32-bit seed that is a pure function of the integers ``words``."""
    return int(np.random.SeedSequence([int(w) for w in words]).generate_state(1)[0])


@dataclasses.dataclass(frozen=True)
class Environment:
    """``encoding`` (8,) in [0, 1]; ``terrain_seeds`` (k,); ``parent`` the env it was mutated from."""

    id: int
    encoding: tuple
    terrain_seeds: tuple
    parent: int | None = None
    created: int = 0
    name: str = ""

    def __post_init__(self):
        object.__setattr__(self, "encoding", tuple(float(v) for v in validate_encoding(self.encoding)))
        object.__setattr__(self, "terrain_seeds", tuple(int(s) for s in self.terrain_seeds))
        if not self.terrain_seeds:
            raise ValueError(f"env {self.id} has no terrain seeds")

    @classmethod
    def make(cls, id: int, encoding, *, run_seed: int, parent=None, created: int = 0, name: str = "",
             seeds_per_env: int = TERRAIN_SEEDS_PER_ENV) -> "Environment":
        """An env whose terrain seeds are drawn from (run seed, env id)."""
        seeds = tuple(derived_seed(run_seed, id, 0x7E5, k) % 100_000 for k in range(seeds_per_env))
        return cls(id, tuple(encoding), seeds, parent, created, name)

    def evaluation_episodes(self, run_seed: int, episodes: int, *, purpose: int = 0) -> list[tuple[int, int]]:
        """(episode seed, terrain seed) of ``episodes`` fixed evaluation episodes, cycling over the terrain seeds."""
        return [(derived_seed(run_seed, self.id, 0xE7A, purpose, j), self.terrain_seeds[j % len(self.terrain_seeds)])
                for j in range(episodes)]

    def to_json(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_json(cls, data: dict) -> "Environment":
        return cls(int(data["id"]), tuple(data["encoding"]), tuple(data["terrain_seeds"]),
                   None if data.get("parent") is None else int(data["parent"]), int(data.get("created", 0)),
                   str(data.get("name", "")))
