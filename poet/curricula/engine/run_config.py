"""A curriculum run's settings: the engine's own (``CurriculumConfig``) and the teacher's (its section).

A config (a budget's preset, a ``--config`` file, a stored ``run.json``)
is a JSON object whose keys are

* the engine's settings (``CurriculumConfig``: budget, ARS, test sets,
  env settings and shaping), shared by every algorithm;
* a teacher's setting (e.g. ``children``): it applies to every algorithm
  that has a setting of that name (so a sweep's ``{"population": 4}`` sizes
  them all); in a budget's preset, only to the teachers that list it in
  ``budget_scaled``;
* an algorithm's name (e.g. ``"levels": {"levels_promote_m": 1.0}``): that
  algorithm's own section, applied after the keys above; its keys are
  checked against that teacher's ``Settings``.

Anything else is an unknown key.  ``resolve`` builds and checks the
settings of the algorithms asked for (a run: its own), so a bad value fails
before anything is written and another teacher's settings never stop it.
A run stores the engine's settings and its own section.
"""

from __future__ import annotations

import dataclasses

from envs.rewards import REWARDS
from poet.curricula.interface.registry import teacher, teachers
from poet.learner.ars import ARSConfig
from poet.learner.training_settings import TrainingSettings
from poet.records.budget import BUDGETS
from poet.records.config import ConfigError, from_dict, layered, to_dict


@dataclasses.dataclass
class CurriculumConfig(TrainingSettings):
    """The engine's settings, the same for every algorithm; ``docs/curricula.md`` lists each teacher's own.  The
    settings it shares with pre-training (pushes, friction, the strong push, shaping, ARS, evaluation) are
    ``TrainingSettings``'."""

    ars: ARSConfig = dataclasses.field(
        # 32 directions, top 16 (the thesis's): with 8 the quick open generalist's test score fell where with
        # 32 it rose (docs/curricula.md, first trials).
        default_factory=lambda: ARSConfig(directions=32, top_directions=16, step_size=0.003, noise=0.01))
    budget_env_steps: int = 1_300_000  # charged env steps (all purposes but the test set)
    ars_steps: int = 2  # ARS steps per pair per outer iteration (the thesis: 10 for POET, M = 20 for the grid)
    grid_file: str = ""  # "" = runs/grid.json
    # A file, or a shipped set's name (terrains.test_set.SHIPPED_SETS: the validation sets `poet tune` uses).
    test_set_file: str = ""  # "" = runs/test_set.json, the hand-made hard frontier
    broad_test_set_file: str = ""  # "" = runs/test_set_broad.json, 60 terrains drawn over the whole encoding space
    terrain_seeds_per_env: int = 4
    # The test sets, not charged to the budget: every ``test_every`` iterations the hand-made set on
    # ``test_terrain_seeds`` terrain seeds and the broad set's first ``broad_test_terrains`` terrains on their
    # own seed; at the budget (the last iteration that ends within it) both sets whole (``CurriculumRun.run``).
    test_every: int = 5
    test_episodes: int = 1
    test_terrain_seeds: int = 2
    broad_test_terrains: int = 12
    # "per_terrain_seed": each terrain seed has its own episode seeds.  "shared": episode i has one seed on every
    # terrain seed, so on plain stairs (one map whatever the seed) the second seed's episodes are copies; the
    # runs made before the per-seed episodes existed were tested so.
    test_episode_seeds: str = "per_terrain_seed"
    reward: str = "thesis"
    # Training as the pre-trained policy's last phase (pushes, friction, fall penalty, progress, tilt), less its
    # 4000 N kick: the policy comes with kick recovery, continuing to kick did not keep more of it
    # (results/kick_ablation), and a kicked rollout tells a teacher nothing about the terrain.
    fall_penalty: float = 10.0
    tilt_weight: float = 0.2
    # eval_episodes: per (agent, env), for the criterion, transfers, grid scores and level checks.

    def __post_init__(self):
        self.check_training_settings()
        if self.budget_env_steps < 1 or self.ars_steps < 1:
            raise ValueError("budget_env_steps and ars_steps must be at least 1")
        if self.test_every < 1 or self.test_episodes < 1 or self.test_terrain_seeds < 1:
            raise ValueError("test_every, test_episodes and test_terrain_seeds must be at least 1")

        if self.reward not in REWARDS:
            raise ValueError(f"unknown reward {self.reward!r}; choose from {sorted(REWARDS)}")
        if self.broad_test_terrains < 0:
            raise ValueError("broad_test_terrains must be at least 0")
        if self.test_episode_seeds not in ("shared", "per_terrain_seed"):
            raise ValueError("test_episode_seeds must be 'shared' or 'per_terrain_seed'")
        if self.terrain_seeds_per_env < 1:
            raise ValueError("terrain_seeds_per_env must be at least 1")

    def training_settings(self) -> dict:
        return {"reward": self.reward, "random_pushes": self.random_pushes, "push_std": self.push_std,
                "randomize_friction": self.randomize_friction, "strong_push_probability": self.strong_push_probability,
                "strong_push_force": self.strong_push_force, "start_yaw_range": self.start_yaw_range,
                "heading_gain": self.heading_gain, "max_steps": self.episode_steps,
                "stance_widening": self.stance_widening}

    def evaluation_settings(self) -> dict:
        """Evaluation, criterion, transfers and the test set: no pushes, facing the target, random friction."""
        return {"reward": self.reward, "random_pushes": False, "randomize_friction": True,
                "strong_push_probability": 0.0, "start_yaw_range": 0.0, "heading_gain": self.heading_gain,
                "max_steps": self.episode_steps, "stance_widening": self.stance_widening}


def resolve(budget: str, overrides: dict | None = None, algorithms=None) -> tuple[CurriculumConfig, dict]:
    """(the engine's config, the settings of each of ``algorithms`` by name: every registered one if None) of
    budget ``budget`` with ``overrides`` on top; ConfigError (one line) for an unknown budget, key or section, or
    a bad value of the engine's or of one of ``algorithms``' settings.

    Only the teachers asked for are built and validated, so one teacher's settings never stop another's run.
    A budget's preset sets a teacher's setting only if the teacher lists it in ``budget_scaled``; a config's
    flat key sets it in every teacher that has it.  Other teachers' sections are checked for unknown keys only.
    """
    if budget not in BUDGETS:
        raise ConfigError(f"unknown budget {budget!r}; choose from {sorted(BUDGETS)}")
    if not isinstance(overrides or {}, dict):
        raise ConfigError("a config must be a JSON object")
    known_teachers = teachers()
    chosen = {name: teacher(name) for name in (known_teachers if algorithms is None else algorithms)}
    fields = {name: {f.name for f in dataclasses.fields(cls.Settings)} for name, cls in known_teachers.items()}
    common = to_dict(CurriculumConfig())
    sections = {name: to_dict(cls.Settings()) for name, cls in chosen.items()}
    for layer, from_budget in ((BUDGETS[budget], True), (overrides or {}, False)):
        for key, value in layer.items():
            if key in known_teachers:
                continue
            if key in common:
                if isinstance(common[key], dict):
                    if not isinstance(value, dict):
                        raise ConfigError(f"config key {key!r} must be an object")
                    unknown = sorted(set(value) - set(common[key]))
                    if unknown:
                        raise ConfigError(f"unknown config key(s) {key}.{unknown}; known: {sorted(common[key])}")
                common = layered(common, {key: value})
                continue
            if not from_budget and not any(key in names for names in fields.values()):
                known = sorted(set(common) | {k for names in fields.values() for k in names} | set(known_teachers))
                raise ConfigError(f"unknown config key {key!r}; known: {known}")
            for name, cls in chosen.items():
                if key in fields[name] and (not from_budget or key in cls.budget_scaled):
                    sections[name] = layered(sections[name], {key: value})
        for name, section in layer.items():
            if name not in known_teachers:
                continue
            if not isinstance(section, dict):
                raise ConfigError(f"config section {name!r} must be an object")
            unknown = sorted(set(section) - fields[name])
            if unknown:
                raise ConfigError(f"unknown key(s) {unknown} in config section {name!r}; known: {sorted(fields[name])}")
            if name in sections:
                sections[name] = layered(sections[name], section)
    config = from_dict(CurriculumConfig, common, where="config")
    settings = {name: from_dict(cls.Settings, sections[name], where=f"config section {name!r}")
                for name, cls in chosen.items()}
    return config, settings


def budget_config(name: str, overrides: dict | None = None) -> CurriculumConfig:
    """The engine's config of budget ``name`` with ``overrides`` on top (no teacher's settings built)."""
    return resolve(name, overrides, algorithms=())[0]


def stored_config(config: CurriculumConfig, algorithm: str, settings) -> dict:
    """What ``run.json`` keeps: the engine's settings and the run's own section."""
    return {**to_dict(config), algorithm: to_dict(settings)}
