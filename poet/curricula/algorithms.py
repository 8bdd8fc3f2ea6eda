"""The teachers by name, as ``poet run`` knows them; ``register`` adds one (``docs/adding-a-curriculum.md``)."""

from __future__ import annotations

from poet.curricula.teacher import check_teacher

TEACHERS: dict[str, type] = {}


def register(cls):
    """Add the teacher class ``cls`` under ``cls.name``; ValueError (one line) if it is not a whole teacher or
    its name is taken.  Usable as a class decorator."""
    check_teacher(cls)
    if cls.name in TEACHERS and TEACHERS[cls.name] is not cls:
        raise ValueError(f"a teacher named {cls.name!r} is already registered ({TEACHERS[cls.name].__name__})")
    TEACHERS[cls.name] = cls
    return cls


def _register_builtin() -> None:
    from poet.curricula.accel import Accel
    from poet.curricula.adr import AutomaticDomainRandomisation
    from poet.curricula.alp_gmm import AlpGmm
    from poet.curricula.close_poet import ClosePoet
    from poet.curricula.generalist import Generalist
    from poet.curricula.levels import TerrainLevels
    from poet.curricula.open_generalist import OpenGeneralist
    from poet.curricula.open_poet import OpenPoet
    from poet.curricula.plr import PrioritisedLevelReplay
    from poet.curricula.ramp import Ramp
    from poet.curricula.random_terrains import DomainRandomisation
    from poet.curricula.sfl import SamplingForLearnability
    from poet.curricula.specialists import Specialists

    for cls in (Specialists, Generalist, OpenPoet, ClosePoet, OpenGeneralist, DomainRandomisation, TerrainLevels,
                Ramp, AlpGmm, AutomaticDomainRandomisation, PrioritisedLevelReplay, Accel, SamplingForLearnability):
        register(cls)


_register_builtin()
ALGORITHMS = TEACHERS  # the name the CLI and sweeps use
DESCRIPTIONS = {name: cls.description for name, cls in TEACHERS.items()}
