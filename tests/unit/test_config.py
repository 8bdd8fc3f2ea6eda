"""The one layering rule of configs (poet.records.config.layered) and the three places that stack configs with it."""

import json

import pytest

from poet.commands.sweep import split_config
from poet.curricula.engine.run_config import resolve
from poet.learner.pretrain import PretrainConfig
from poet.records.config import ConfigError, layered, load_config


def test_later_layers_win_and_objects_merge_key_by_key():
    assert layered({"a": 1, "ars": {"directions": 32, "noise": 0.03}}, {"ars": {"directions": 8}}, {"a": 2}) == {
        "a": 2, "ars": {"directions": 8, "noise": 0.03}}
    assert layered({"a": {"b": 1}}, {"a": 5}) == {"a": 5}  # a non-object replaces an object (and fails its check later)
    base = {"ars": {"directions": 32}}
    layered(base, {"ars": {"directions": 8}})
    assert base == {"ars": {"directions": 32}}  # the layers are left as they were


def test_a_partial_ars_in_a_pretraining_file_changes_only_its_keys(tmp_path):
    path = tmp_path / "pretrain.json"
    path.write_text(json.dumps({"ars": {"directions": 8}, "iterations": 3}))
    config = load_config(PretrainConfig, path)
    default = PretrainConfig()
    assert config.ars.directions == 8 and config.iterations == 3
    assert (config.ars.noise, config.ars.select_first, config.ars.first_directions) == (
        default.ars.noise, default.ars.select_first, default.ars.first_directions)  # pre-training's, not ARSConfig's
    path.write_text(json.dumps({"ars": {"directionz": 8}}))
    with pytest.raises(ConfigError, match="directionz"):
        load_config(PretrainConfig, path)
    path.write_text("[1, 2]")
    with pytest.raises(ConfigError, match="JSON object"):
        load_config(PretrainConfig, path)


def test_a_curriculum_config_stacks_defaults_budget_file_and_section_by_the_same_rule():
    config, settings = resolve("smoke", {"ars": {"noise": 0.05}, "population": 5, "levels": {"population": 3}})
    assert (config.ars.directions, config.ars.noise) == (4, 0.05)  # the smoke budget's directions, the file's noise
    assert settings["open-poet"].population == 5 and settings["levels"].population == 3


def test_a_sweep_gives_each_algorithm_the_common_keys_under_its_section():
    merged = split_config({"ars": {"directions": 8}, "open-poet": {"ars": {"noise": 0.02}}}, ["open-poet", "random"])
    assert merged["open-poet"]["ars"] == {"directions": 8, "noise": 0.02} and merged["random"]["ars"] == {"directions": 8}


def test_a_budget_sets_only_the_settings_a_teacher_declares_and_a_run_builds_only_its_own():
    import dataclasses

    from poet.curricula import NoSettings, Teacher, register
    from poet.curricula.interface import registry

    @dataclasses.dataclass
    class Picky:
        population: int = 8  # not budget_scaled: the budget's 2 must not reach it
        children: int = 16

        def __post_init__(self):
            if self.children < 8:
                raise ValueError("children must be at least 8")

    @dataclasses.dataclass
    class Empty:
        pass

    class PickyTeacher(Teacher):
        name, Settings, State, budget_scaled = "picky-test", Picky, Empty, ("children",)
        start = ask = tell = agents = lambda self, *args: None

    register(PickyTeacher)
    try:
        _, smoke = resolve("smoke", algorithms=("random",))  # smoke's children=4 would refuse picky: not built
        assert list(smoke) == ["random"] and smoke["random"].population == 2
        with pytest.raises(ConfigError, match="children must be at least 8"):
            resolve("smoke", algorithms=("picky-test",))
        _, medium = resolve("medium", algorithms=("picky-test",))
        assert (medium["picky-test"].population, medium["picky-test"].children) == (8, 16)
        _, flat = resolve("medium", {"population": 3}, algorithms=("picky-test",))  # a config's flat key reaches it
        assert flat["picky-test"].population == 3
        assert resolve("smoke", {"levels": {"population": 3}}, algorithms=())[1] == {}
        with pytest.raises(ConfigError, match="unknown key"):
            resolve("smoke", {"levels": {"populaton": 3}}, algorithms=())  # other sections' keys still checked
    finally:
        registry._registered.pop("picky-test", None)
    NoSettings()  # the interface's own empty settings stay importable


def test_a_state_that_cannot_round_trip_is_refused_at_registration_naming_the_field():
    import dataclasses

    from poet.curricula import Agent, Teacher, register

    def teacher_with(state):
        return type("T", (Teacher,), {"name": "state-test", "State": state,
                                      **{m: (lambda self, *a: None) for m in ("start", "ask", "tell", "agents")}})

    for annotation, field in ((list, "history"), (dict, "history"), (dict[int, float], "history"),
                              (int | str, "history")):
        bad = dataclasses.make_dataclass("State", [("history", annotation)])
        with pytest.raises(ValueError, match=rf"State\.{field} is a .*cannot save and restore"):
            register(teacher_with(bad))
    inner = dataclasses.make_dataclass("Inner", [("seen", list)])
    with pytest.raises(ValueError, match=r"State\.slots\[\]\.seen is a list"):
        register(teacher_with(dataclasses.make_dataclass("State", [("slots", list[inner])])))
    from poet.curricula.interface.state import check_state_type

    fine = dataclasses.make_dataclass("State", [("agents", list[Agent]), ("best", dict[str, float]),
                                                ("last", tuple[int, ...]), ("cell", int | None), ("pair", tuple[int, str])])
    check_state_type(fine)  # every documented type passes


def test_the_stance_widening_reaches_training_and_evaluation_and_a_bad_one_is_refused():
    config, _ = resolve("smoke", {"stance_widening": 0.01}, algorithms=("random",))
    assert config.training_settings()["stance_widening"] == config.evaluation_settings()["stance_widening"] == 0.01
    assert resolve("smoke", {}, algorithms=("random",))[0].evaluation_settings()["stance_widening"] == 0.0
    for bad in (0.2, "wide"):
        with pytest.raises(ConfigError, match="stance_widening"):
            resolve("smoke", {"stance_widening": bad}, algorithms=("random",))
    with pytest.raises(ValueError, match="stance_widening"):
        PretrainConfig(stance_widening=-0.3)
