"""The one layering rule of configs (poet.records.config.layered) and the three places that stack configs with it."""

import json

import pytest

from poet.records.config import ConfigError, layered, load_config
from poet.curricula.engine.run_config import resolve
from poet.learner.pretrain import PretrainConfig
from poet.commands.sweep import split_config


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
