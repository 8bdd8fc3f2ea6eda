"""Every env ever admitted, active or retired, with what was measured when it came in."""

from __future__ import annotations

import csv
import dataclasses
import os
from pathlib import Path

import numpy as np

from poet.curricula.parts.environment import Environment
from poet.curricula.parts.sources import dominant_type
from terrains import ENCODING_NAMES

ARCHIVE_COLUMNS = ("env_id", "name", *ENCODING_NAMES, "dominant_type", "parent", "created", "novelty",
                   "criterion_score", "status", "best_agent", "best_score")
# What an env was measured at when it came in: written only by the teachers that measure it (``archive_columns``).
MEASURED_COLUMNS = ("novelty", "criterion_score")


@dataclasses.dataclass
class ArchiveEntry:
    env: Environment
    novelty: float = float("nan")
    criterion_score: float = float("nan")
    status: str = "active"
    best_agent: str = ""
    best_score: float = float("nan")

    def to_json(self) -> dict:
        return {"env": self.env.to_json(), "novelty": self.novelty, "criterion_score": self.criterion_score,
                "status": self.status, "best_agent": self.best_agent, "best_score": self.best_score}

    @classmethod
    def from_json(cls, data: dict) -> "ArchiveEntry":
        return cls(Environment.from_json(data["env"]), float(data["novelty"]), float(data["criterion_score"]),
                   str(data["status"]), str(data["best_agent"]), float(data["best_score"]))


class Archive:
    """Envs by id in admission order.  Retiring an env keeps it here (and in the novelty reference set)."""

    def __init__(self, entries=()):
        self.entries: dict[int, ArchiveEntry] = {}
        self._unadded: set[int] = set()  # ids given by new_id to envs not added yet
        for entry in entries:
            self.entries[entry.env.id] = entry

    def __len__(self) -> int:
        return len(self.entries)

    def __contains__(self, env_id: int) -> bool:
        return env_id in self.entries

    def add(self, env: Environment, *, novelty: float = float("nan"), criterion_score: float = float("nan")) -> None:
        if env.id in self.entries:
            raise ValueError(f"env {env.id} is already in the archive")
        self.entries[env.id] = ArchiveEntry(env, float(novelty), float(criterion_score))
        self._unadded.discard(env.id)

    def env(self, env_id: int) -> Environment:
        return self.entries[env_id].env

    def retire(self, env_id: int) -> None:
        self.entries[env_id].status = "retired"

    def activate(self, env_id: int) -> None:
        self.entries[env_id].status = "active"

    def record_best(self, env_id: int, agent: str, score: float) -> None:
        entry = self.entries[env_id]
        entry.best_agent, entry.best_score = agent, float(score)

    def encodings(self) -> np.ndarray:
        """(n, 8): every archived encoding, active or retired."""
        return np.array([e.env.encoding for e in self.entries.values()]).reshape(-1, len(ENCODING_NAMES))

    def active_ids(self) -> list[int]:
        return [i for i, e in self.entries.items() if e.status == "active"]

    def new_id(self) -> int:
        """The id of a new env: above every archived env and every env given an id and not added yet, so
        that envs made before one is added differ."""
        env_id = max([*self.entries, *self._unadded], default=-1) + 1
        self._unadded.add(env_id)
        return env_id

    def release(self, env_id: int) -> None:
        """Give back the id of an env that will not be added (a rejected child), for the next new env."""
        self._unadded.discard(env_id)

    def release_unadded(self) -> None:
        """Give back every id of an env not added: the engine calls it between iterations, so the ids an
        iteration gives depend only on the archive, as they do when a run resumes from its checkpoint."""
        self._unadded.clear()

    def to_json(self) -> list:
        return [e.to_json() for e in self.entries.values()]

    @classmethod
    def from_json(cls, data: list) -> "Archive":
        return cls(ArchiveEntry.from_json(d) for d in data)

    def write_csv(self, path, *, measured=MEASURED_COLUMNS) -> None:
        """``archive.csv``, replaced atomically; of ``MEASURED_COLUMNS`` only those in ``measured`` (the teacher's
        ``archive_columns``)."""
        path = Path(path)
        columns = [c for c in ARCHIVE_COLUMNS if c not in MEASURED_COLUMNS or c in measured]
        temporary = path.with_name(f".{path.name}.tmp")
        with open(temporary, "w", newline="") as stream:
            writer = csv.writer(stream)
            writer.writerow(columns)
            for entry in self.entries.values():
                env = entry.env
                row = dict(zip(ARCHIVE_COLUMNS, [
                    env.id, env.name, *(round(v, 6) for v in env.encoding), dominant_type(env.encoding),
                    "" if env.parent is None else env.parent, env.created, _round(entry.novelty),
                    _round(entry.criterion_score), entry.status, entry.best_agent, _round(entry.best_score)]))
                writer.writerow([row[c] for c in columns])
        os.replace(temporary, path)


def _round(value: float):
    return "" if not np.isfinite(value) else round(float(value), 4)
