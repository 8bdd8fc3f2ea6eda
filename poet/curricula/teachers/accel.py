"""ACCEL (Parker-Holder et al. 2022, "Evolving Curricula with Regret-Based Environment Design"), for ARS.

Robust PLR (``poet.curricula.teachers.plr``) whose replayed levels are edited: after
each replay step, every level it trained on is edited ``edits`` times by
the toolkit's mutation (``Mutation``: each entry moves with
``mutation_probability`` by U(-``mutation_scale``, ``mutation_scale``)), the
child keeping its parent's terrain seed; a scoring step (no update) then
scores the children, and each enters the buffer as a new level would (room,
or a score above the buffer's lowest).  New levels come from the easy end
of the box (``new_level_height_scale``), so the edits do the climbing.
Defaults are the reference code's BipedalWalker ones (facebookresearch/dcd:
replay 0.9, 3 edits, edit every replayed level, easy base levels), with
PLR's buffer.
"""

from __future__ import annotations

import dataclasses

from poet.curricula.interface.teacher import Trainee
from poet.curricula.parts.sources import MutationSettings
from poet.curricula.teachers import plr


@dataclasses.dataclass
class Settings(plr.Settings, MutationSettings):
    replay_probability: float = 0.9
    new_level_height_scale: float = 0.2
    edits: int = 3

    def __post_init__(self):
        plr.Settings.__post_init__(self)
        MutationSettings.__post_init__(self)
        if self.edits < 1:
            raise ValueError(f"edits must be at least 1, got {self.edits}")


class Accel(plr.PrioritisedLevelReplay):
    name = "accel"
    description = "ACCEL: robust PLR whose replayed levels are edited by mutation; children enter if they score"
    Settings = Settings
    State = plr.State
    keeps_own_archive = True
    budget_scaled = ("population",)

    def _after_step(self, trainee: Trainee, rng) -> list:
        if trainee.tag != "replay":
            return []
        mutation, children = self.settings.mutation(), []
        for parent in trainee.envs:
            encoding = parent.encoding
            for _ in range(self.settings.edits):
                encoding = mutation.mutate(encoding, rng)
            child = dataclasses.replace(self.school.make_env(encoding, parent=parent.id), terrain_seeds=parent.terrain_seeds)
            self.school.archive.add(child)
            children.append(child)
        return [[Trainee(self.state.generalist, children, learn=self.settings.new_levels_train, tag="new")]]
