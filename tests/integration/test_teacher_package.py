"""A teacher from a package of its own (docs/examples/teacher-package), found through the entry-point group
``poet.teachers``: listed, run, run by a sweep and by a sweep's subprocess command, killed and resumed; broken
entry points refused in one line while the other teachers keep working."""

import json
import shutil
import subprocess
import sys

import pytest

from tests.helpers import ROOT, TINY, kill_after_two_iterations, rows, run_outcome, run_poet, shared_fixture

EXAMPLE = ROOT / "docs" / "examples" / "teacher-package"


def pip_install(source, target) -> None:
    """Install the package at ``source`` into the folder ``target`` (put on PYTHONPATH by the tests), so that
    the tests' own environment is left as it was."""
    done = subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--target", str(target),
                           str(source)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """A folder with the example package and two broken ones installed: one whose module fails to import, one
    whose entry point names a class that is not a teacher (made once in the session; the tests only read it)."""
    return shared_fixture(tmp_path_factory, "packages", install_packages) / "site"


def install_packages(root) -> None:
    target = root / "site"
    source = root / "example"
    shutil.copytree(EXAMPLE, source)  # setuptools writes build files beside the sources
    pip_install(source, target)
    for name, (module, cls) in SMALL_PACKAGES.items():
        package = root / name
        package.mkdir()
        module_name = name.replace("-", "_")
        (package / f"{module_name}.py").write_text(module)
        (package / "pyproject.toml").write_text(f"""[build-system]
requires = ["setuptools>=64"]
build-backend = "setuptools.build_meta"

[project]
name = "poet-{name}"
version = "0.1.0"

[tool.setuptools]
py-modules = ["{module_name}"]

[project.entry-points."poet.teachers"]
{name} = "{module_name}:{cls}"
""")
        pip_install(package, target / name)


# Packages of one module each, by name: (the module, the class its entry point names).
STRICT = """import dataclasses

from poet.curricula.parts.sources import BoxSettings
from poet.curricula.teachers.random import DomainRandomisation


@dataclasses.dataclass
class Settings(BoxSettings):
    population: int = 8

    def __post_init__(self):
        if self.population < 4:
            raise ValueError("population must be at least 4")
        BoxSettings.__post_init__(self)


class Strict(DomainRandomisation):
    name = "strict"
    description = "domain randomisation that refuses fewer than 4 terrains"
    Settings = Settings
    budget_scaled = ("population",)
"""
BARE_LIST = """import dataclasses

from poet.curricula.teachers.random import DomainRandomisation


@dataclasses.dataclass
class State:
    history: list


class BareList(DomainRandomisation):
    name = "bare-list"
    State = State
"""
SMALL_PACKAGES = {"broken-import": ("raise ImportError('needs a module that is not installed')\n", "Teacher"),
                  "not-a-teacher": ("class NotATeacher:\n    name = 'not-a-teacher'\n", "NotATeacher"),
                  "strict": (STRICT, "Strict"), "bare-list": (BARE_LIST, "BareList")}


def with_packages(site, *, broken: bool = False, also=()) -> dict:
    paths = [str(site)] + ([str(site / "broken-import"), str(site / "not-a-teacher")] if broken else [])
    return {"PYTHONPATH": ":".join(paths + [str(site / name) for name in also])}


@pytest.fixture
def tiny_config(tmp_path):
    path = tmp_path / "tiny.json"
    path.write_text(json.dumps({**TINY, "growing-box": {"population": 2, "growth": 0.25}}))
    return path


def test_the_outside_teacher_is_listed_and_runs(tmp_path, site, tiny_config):
    listed = run_poet("run", "--list", env=with_packages(site))
    assert listed.returncode == 0 and "growing-box" in listed.stdout and "example: one agent" in listed.stdout
    assert "box_side" not in listed.stdout and "growth=0.02" in listed.stdout  # its settings, with defaults
    out = tmp_path / "run"
    done = run_poet("run", "growing-box", "--out", str(out), "--config", str(tiny_config), "--local",
                    "--no-progress", env=with_packages(site))
    assert done.returncode == 0, done.stderr
    assert json.loads((out / "run.json").read_text())["algorithm"] == "growing-box"
    sides = [float(row["value"]) for row in rows(out / "progress.csv") if row["name"] == "box_side"]
    assert sides == [min(1.0, 0.1 + 0.25 * (k + 1)) for k in range(len(sides))] and len(sides) >= 3
    assert run_poet("run", "growing-box", "--out", str(tmp_path / "without"), "--local").returncode == 2  # not installed


def test_a_one_seed_sweep_runs_the_outside_teacher(tmp_path, site, tiny_config):
    out = tmp_path / "sweep"
    done = run_poet("sweep", "--algorithms", "growing-box", "--seeds", "0", "--budget", "smoke", "--out", str(out),
                    "--config", str(tiny_config), "--local", "--no-progress", env=with_packages(site))
    assert done.returncode == 0, done.stderr
    status = run_poet("status", str(out), env=with_packages(site))
    assert status.returncode == 0 and "all 1 run(s) finished" in status.stdout, status.stdout + status.stderr


@pytest.mark.slow
def test_a_sweep_on_a_cluster_starts_runs_that_load_the_outside_teacher(tmp_path, site, tiny_config):
    """On a loopback cluster, the sweep starts each run as ``python -m poet run ... --address``."""
    from tests.helpers import loopback_cluster

    out = tmp_path / "sweep"
    with loopback_cluster("6397") as address:
        done = run_poet("sweep", "--algorithms", "growing-box", "--seeds", "0", "--budget", "smoke", "--out",
                        str(out), "--config", str(tiny_config), "--address", address, "--workers", "1",
                        "--no-progress", env={**with_packages(site), "RAY_AUTH_MODE": "disabled"}, timeout=600)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    run = next(out.rglob("run.json")).parent
    assert json.loads((run / "run.json").read_text())["algorithm"] == "growing-box"
    assert (run / "agents" / "generalist.npz").exists()


@pytest.mark.slow
def test_the_outside_teacher_resumes_after_a_kill_to_the_same_run(tmp_path, site, tiny_config):
    whole, killed = tmp_path / "whole", tmp_path / "killed"
    base = ["run", "growing-box", "--config", str(tiny_config), "--local", "--no-progress"]
    assert run_poet(*base, "--out", str(whole), env=with_packages(site)).returncode == 0
    kill_after_two_iterations([sys.executable, "-m", "poet", *base, "--out", str(killed)], killed,
                              env=with_packages(site))
    resumed = run_poet("run", "growing-box", "--out", str(killed), "--local", "--no-progress", "--resume",
                       env=with_packages(site))
    assert resumed.returncode == 0, resumed.stderr
    assert run_outcome(killed) == run_outcome(whole)


def test_broken_entry_points_are_one_line_and_leave_the_others_working(tmp_path, site, tiny_config):
    env = with_packages(site, broken=True)
    listed = run_poet("run", "--list", env=env)
    assert listed.returncode == 0 and "growing-box" in listed.stdout and "open-poet" in listed.stdout
    lines = [line for line in listed.stderr.splitlines() if line.startswith("poet:")]
    assert len(lines) == 2, listed.stderr
    assert any("'poet-broken-import'" in line and "fails to import" in line for line in lines)
    assert any("'poet-not-a-teacher'" in line and "not a poet.curricula" in line for line in lines)
    for name, words in (("broken-import", "fails to import"), ("not-a-teacher", "Teacher subclass")):
        out = tmp_path / name
        refused = run_poet("run", name, "--out", str(out), "--local", env=env)
        errors = [line for line in refused.stderr.splitlines() if line.startswith("poet:")]
        assert refused.returncode == 2 and len(errors) == 1 and words in errors[0] and f"poet-{name}" in errors[0]
        assert not out.exists()
    works = run_poet("run", "growing-box", "--out", str(tmp_path / "fine"), "--config", str(tiny_config), "--local",
                     "--no-progress", env=env)
    assert works.returncode == 0, works.stderr


def test_a_teacher_whose_settings_refuse_a_budget_stops_only_its_own_runs(tmp_path, site, tiny_config):
    """``strict`` refuses the tiny config's population of 2: only its own run says so; ``random`` runs beside it,
    and ``--list`` says at which budget strict cannot run."""
    env = with_packages(site, also=("strict",))
    works = run_poet("run", "random", "--budget", "smoke", "--out", str(tmp_path / "random"), "--config",
                     str(tiny_config), "--local", "--no-progress", env=env)
    assert works.returncode == 0, works.stderr
    refused = run_poet("run", "strict", "--budget", "smoke", "--out", str(tmp_path / "strict"), "--config",
                       str(tiny_config), "--local", env=env)
    errors = [line for line in refused.stderr.splitlines() if line.startswith("poet:")]
    assert refused.returncode == 2 and len(errors) == 1 and "population must be at least 4" in errors[0]
    assert not (tmp_path / "strict").exists()
    listed = run_poet("run", "--list", "--budget", "smoke", env=env)
    strict = listed.stdout.split("  strict", 1)[1].split("\n  ", 3)
    assert listed.returncode == 0 and "cannot run at smoke" in strict[1], listed.stdout
    assert "population=2*" in listed.stdout.split("  random", 1)[1].split("\n  ", 3)[1]  # the budget's, starred
    quick = run_poet("run", "--list", env=env)
    assert "population=8*" in quick.stdout.split("  strict", 1)[1].split("\n  ", 3)[1]


def test_a_state_that_cannot_round_trip_is_refused_when_the_teacher_loads(tmp_path, site):
    env = with_packages(site, also=("bare-list",))
    listed = run_poet("run", "--list", env=env)
    lines = [line for line in listed.stderr.splitlines() if line.startswith("poet:")]
    assert listed.returncode == 0 and len(lines) == 1 and "State.history is a list" in lines[0], listed.stderr
    refused = run_poet("run", "bare-list", "--out", str(tmp_path / "out"), "--local", env=env)
    assert refused.returncode == 2 and "State.history is a list" in refused.stderr
    assert not (tmp_path / "out").exists()
