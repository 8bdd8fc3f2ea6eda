"""The teachers by name, as ``poet run`` knows them: the built-in ones, those that installed packages declare
in the entry-point group ``poet.teachers``, and those added in this process with ``register``
(``docs/adding-a-curriculum.md``).

A package declares a teacher with one line in its metadata, named as the teacher's ``name``::

    [project.entry-points."poet.teachers"]
    my-teacher = "my_package.my_module:MyTeacher"

Teachers are loaded when first asked for, so every process that asks (a sweep's runs, a run on a cluster)
finds the same ones.  An entry point that fails to load or is not a whole teacher leaves the others
working: ``teacher(name)`` refuses it in one line, ``broken()`` says why for each.
"""

from __future__ import annotations

import importlib
from importlib import metadata

from poet.curricula.interface.teacher import check_teacher

GROUP = "poet.teachers"
# The built-in teachers as "module:class", imported when first asked for (not at import: a run imports one).
BUILTIN = {
    "specialists": "poet.curricula.teachers.specialists:Specialists",
    "generalist": "poet.curricula.teachers.generalist:Generalist",
    "open-poet": "poet.curricula.teachers.open_poet:OpenPoet",
    "close-poet": "poet.curricula.teachers.close_poet:ClosePoet",
    "open-generalist": "poet.curricula.teachers.open_generalist:OpenGeneralist",
    "random": "poet.curricula.teachers.random:DomainRandomisation",
    "levels": "poet.curricula.teachers.levels:TerrainLevels",
    "ramp": "poet.curricula.teachers.ramp:Ramp",
    "alp-gmm": "poet.curricula.teachers.alp_gmm:AlpGmm",
    "adr": "poet.curricula.teachers.adr:AutomaticDomainRandomisation",
    "plr": "poet.curricula.teachers.plr:PrioritisedLevelReplay",
    "accel": "poet.curricula.teachers.accel:Accel",
    "sfl": "poet.curricula.teachers.sfl:SamplingForLearnability",
}

_registered: dict[str, type] = {}  # by register(), in this process
_loaded: dict[str, type] | None = None  # built-in and entry-point teachers, once loaded
_broken: dict[str, str] = {}  # entry-point name -> why it cannot be used


class TeacherUnavailable(ValueError):
    """A teacher asked for by name is unknown, or its package's entry point is broken (one line)."""


def register(cls):
    """Add the teacher class ``cls`` under ``cls.name``; ValueError (one line) if it is not a whole teacher or
    its name is taken.  Usable as a class decorator."""
    check_teacher(cls)
    taken = {**_load(), **_registered}.get(cls.name)
    if taken is not None and taken is not cls:
        raise ValueError(f"a teacher named {cls.name!r} is already registered ({taken.__name__})")
    _registered[cls.name] = cls
    return cls


def teachers() -> dict[str, type]:
    """Every usable teacher by name: built-in first, then entry points and registered ones."""
    return {**_load(), **_registered}


def teacher(name: str) -> type:
    """The teacher class named ``name``; TeacherUnavailable (one line) if it is unknown or broken."""
    known = teachers()
    if name in known:
        return known[name]
    if name in _broken:
        raise TeacherUnavailable(_broken[name])
    raise TeacherUnavailable(f"unknown algorithm {name!r}; choose from {', '.join(known)}")


def broken() -> dict[str, str]:
    """Entry points of the group that cannot be used, name -> one line saying why."""
    _load()
    return dict(_broken)


def _load() -> dict[str, type]:
    global _loaded
    if _loaded is None:
        loaded = {name: _import(target) for name, target in BUILTIN.items()}
        for point in metadata.entry_points(group=GROUP):
            if point.name in loaded:
                continue  # this package's own, if its metadata declares them too
            cls = _load_entry_point(point)
            if cls is not None:
                loaded[point.name] = cls
        _loaded = loaded
    return _loaded


def _import(target: str):
    module, _, attribute = target.partition(":")
    return getattr(importlib.import_module(module), attribute)


def _load_entry_point(point):
    """The teacher an entry point names, or None with the reason kept in ``_broken``."""
    package = point.dist.name if getattr(point, "dist", None) is not None else point.value.partition(":")[0]
    where = f"teacher {point.name!r} of package {package!r} ({point.value})"
    try:
        cls = point.load()
    except Exception as error:  # any import failure of someone else's package: reported, not raised
        _broken[point.name] = f"{where} fails to import: {type(error).__name__}: {error}".splitlines()[0]
        return None
    try:
        check_teacher(cls)
    except ValueError as error:
        _broken[point.name] = f"{where}: {error}"
        return None
    if cls.name != point.name:
        _broken[point.name] = f"{where}: the entry point's name differs from the teacher's name {cls.name!r}"
        return None
    return cls
