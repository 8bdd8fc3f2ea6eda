"""The teacher interface: registration, typed state, a toy teacher end to end, the gymnasium wrapper."""

import dataclasses
import json
import subprocess
import sys

import numpy as np
import pytest

from poet.curricula.interface.state import StateError, decode, encode
from poet.curricula.interface.teacher import Lesson, Report, Teacher
from poet.curricula.parts.population import Agent
from policies.normalizer import RunningStats
from tests.helpers import ROOT, TINY, kill_after_two_iterations, rows, run_outcome, run_poet

TOY = [sys.executable, "-c", "import sys, tests.toy_teacher; from poet.cli import main; sys.exit(main(sys.argv[1:]))"]


def test_a_class_that_is_not_a_whole_teacher_is_refused_at_registration():
    from poet.curricula.interface.registry import register

    class NoTell(Teacher):
        name = "no-tell"
        State = dataclasses.make_dataclass("State", [("n", int)])

        def start(self):
            pass

        def ask(self, rng):
            return Lesson([])

        def agents(self):
            return []

    with pytest.raises(ValueError, match="^teacher NoTell does not implement tell$"):
        register(NoTell)

    class Loose:
        def ask(self, rng):
            pass

    with pytest.raises(ValueError, match="not a poet.curricula.interface.teacher.Teacher subclass .it lacks start, tell, agents"):
        register(Loose)

    class Nameless(NoTell):
        def tell(self, lesson, results):
            return Report()

    Nameless.name = ""
    with pytest.raises(ValueError, match="lacks a name"):
        register(Nameless)


@dataclasses.dataclass
class Inner:
    scores: list[float]
    best: Agent | None = None


@dataclasses.dataclass
class Outer:
    agents: list[Agent]
    inner: Inner
    levels: dict[str, int]
    point: tuple[float, ...] = (0.0,)
    name: str = ""


def test_a_typed_state_comes_back_exactly_through_json_and_arrays():
    rng = np.random.default_rng(0)

    def agent(name):
        return Agent(name, rng.standard_normal(5), RunningStats(3, 7.0, rng.random(3), rng.random(3)), f"from {name}")

    state = Outer([agent("a"), agent("b")], Inner([0.1, 1 / 3], agent("c")), {"stairs": 2}, (0.25, 1e-17), "x")
    document, arrays = encode(state)
    back = decode(Outer, json.loads(json.dumps(document)), arrays)
    assert type(back.inner) is Inner and back.inner.scores == [0.1, 1 / 3] and back.point == (0.25, 1e-17)
    assert back.levels == {"stairs": 2} and back.name == "x" and [a.name for a in back.agents] == ["a", "b"]
    for one, two in zip(state.agents + [state.inner.best], back.agents + [back.inner.best]):
        assert one.fingerprint() == two.fingerprint() and one.origin == two.origin
    with pytest.raises(StateError, match="keys"):
        decode(Inner, {"scores": []}, arrays)


def _run_toy(out, config, *extra):
    return subprocess.run(TOY + ["run", "always-flat", "--out", str(out), "--config", str(config), "--local",
                                 "--no-progress", *extra], cwd=ROOT, capture_output=True, text=True, timeout=300)


def test_a_toy_teacher_runs_and_a_killed_run_resumes_to_the_same_run(tmp_path):
    config = tmp_path / "tiny.json"
    config.write_text(json.dumps({**TINY, "budget_env_steps": 1500, "always-flat": {"envs": 2}}))
    whole, killed = tmp_path / "whole", tmp_path / "killed"
    result = _run_toy(whole, config)
    assert result.returncode == 0, result.stderr
    stored = json.loads((whole / "run.json").read_text())
    assert stored["config"]["always-flat"] == {"envs": 2} and "children" not in stored["config"]
    metrics = rows(whole / "metrics.csv")
    # Every rollout reached the teacher: 2 per direction per ARS step.
    progress = rows(whole / "progress.csv")
    directions = TINY["ars"]["directions"]
    assert [int(float(r["value"])) for r in progress] == [2 * directions * (i + 1) for i in range(len(metrics))]
    assert all(int(r["active_envs"]) == 1 and r["envs_admitted"] in ("0", "1") for r in metrics)
    kill_after_two_iterations(TOY + ["run", "always-flat", "--out", str(killed), "--config", str(config), "--local",
                                     "--no-progress"], killed)
    assert len(rows(killed / "metrics.csv")) < len(metrics)
    resumed = subprocess.run(TOY + ["run", "always-flat", "--out", str(killed), "--local", "--no-progress",
                                    "--resume"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert resumed.returncode == 0, resumed.stderr
    assert run_outcome(killed) == run_outcome(whole)


def test_an_unknown_key_in_an_algorithm_section_is_one_line_and_writes_nothing(tmp_path):
    for section, message in (({"open-generalist": {"childs": 3}}, "childs"),
                             ({"open-generalist": {"children": 0}}, "at least 1"),
                             ({"open-generalist": 3}, "must be an object"),
                             ({"open_generalist": {}}, "unknown config key 'open_generalist'")):
        config = tmp_path / "bad.json"
        config.write_text(json.dumps(section))
        result = run_poet("run", "open-generalist", "--out", str(tmp_path / "run"), "--config", str(config), "--local")
        assert result.returncode == 2 and message in result.stderr, result.stderr
        assert len(result.stderr.strip().splitlines()) == 1 and not (tmp_path / "run").exists()


def test_a_section_sets_its_own_algorithm_and_a_top_level_key_every_algorithm_that_has_it():
    from poet.curricula.engine.run_config import resolve

    _, settings = resolve("quick", {"children": 3, "open-poet": {"children": 5}, "levels": {"levels_demote_m": 0.1}})
    assert settings["open-generalist"].children == 3 and settings["open-poet"].children == 5
    assert settings["levels"].levels_demote_m == 0.1 and settings["ramp"].population == 8
    _, smoke = resolve("smoke")
    assert smoke["random"].population == smoke["open-poet"].population == 2 and smoke["close-poet"].transfer_every == 2


def test_the_gymnasium_wrapper_draws_terrains_from_a_teacher_and_tells_it_each_lesson():
    import tests.toy_teacher  # noqa: F401 - registers always-flat
    from envs import A1TerrainEnv
    from poet.curricula.engine.gym_wrapper import TeacherEnv
    from poet.curricula.engine.run_config import budget_config
    from poet.curricula.teachers.random import DomainRandomisation, Settings

    config = budget_config("quick", {"ars_steps": 1})
    env = TeacherEnv(A1TerrainEnv(max_steps=5), DomainRandomisation, settings=Settings(population=3), config=config,
                     seed=4)
    try:
        told = []
        original = env.teacher.tell
        env.teacher.tell = lambda lesson, results: told.append(results) or original(lesson, results)
        seen = []
        for episode in range(6):
            observation, info = env.reset(seed=episode)
            assert env.observation_space.contains(observation)
            seen.append(info["teacher_env_id"])
            done = False
            while not done:
                _, _, terminated, truncated, info = env.step(env.action_space.sample() * 0)
                done = terminated or truncated
        # Two lessons of three fresh terrains each, each told once with its three episodes.
        assert seen == [0, 1, 2, 3, 4, 5] and len(told) == 2
        assert [[r.env_id for r in result.rollouts] for result in told[0][0]] == [[0, 1, 2]]
        archive = env.school.archive
        assert np.allclose(env.env.encoding, archive.env(5).encoding) and archive.active_ids() == [3, 4, 5]
    finally:
        env.close()
    from poet.curricula.teachers.open_generalist import OpenGeneralist

    inner = A1TerrainEnv(max_steps=5)
    try:
        with pytest.raises(ValueError, match="scores agents itself"):
            TeacherEnv(inner, OpenGeneralist)
    finally:
        inner.close()


def test_the_gymnasium_wrapper_marks_plrs_scoring_episodes_and_replays_its_buffer():
    from envs import A1TerrainEnv
    from poet.curricula.engine.gym_wrapper import TeacherEnv
    from poet.curricula.engine.run_config import budget_config
    from poet.curricula.teachers.plr import PrioritisedLevelReplay, Settings

    config = budget_config("quick", {"ars_steps": 1})
    env = TeacherEnv(A1TerrainEnv(max_steps=5), PrioritisedLevelReplay, config=config, seed=2,
                     settings=Settings(population=2, buffer_size=2, minimum_fill=1.0, replay_probability=1.0))
    try:
        marks = []
        for episode in range(4):
            _, info = env.reset(seed=episode)
            marks.append((info["teacher_env_id"], info["teacher_learn"]))
            done = False
            while not done:
                _, _, terminated, truncated, info = env.step(env.action_space.sample() * 0)
                done = terminated or truncated
        # Two new levels scored (not learned from), then, the buffer full, both replayed to learn from.
        assert [learn for _, learn in marks] == [False, False, True, True]
        assert {i for i, _ in marks[2:]} == {i for i, _ in marks[:2]}
        assert len(env.teacher.state.levels) == 2
    finally:
        env.close()
