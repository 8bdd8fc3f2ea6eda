"""The documents agree with the code they describe: the README's `poet run` row names exactly the registry's
built-in algorithms (the one list), and docs/adding-a-curriculum.md names what an outside teacher needs."""

import re

from tests.helpers import ALGORITHMS, ROOT


def test_the_readme_names_every_built_in_algorithm_and_no_other():
    row = next(line for line in (ROOT / "README.md").read_text().splitlines() if line.startswith("| `poet run ALGORITHM"))
    described = re.split(r"(?<!\\)\|", row)[2]  # cells split at unescaped bars
    named = re.findall(r"`([a-z][a-z-]*)`", described)
    algorithms = [name for name in named if name not in {"metrics.csv", "test.csv", "archive.csv", "agents"}]
    assert sorted(set(algorithms) & set(ALGORITHMS)) == sorted(ALGORITHMS), row
    assert not set(algorithms) - set(ALGORITHMS) - {"no-tensorboard"}, set(algorithms) - set(ALGORITHMS)


def test_the_guide_to_adding_a_curriculum_names_what_an_outside_teacher_needs():
    guide = (ROOT / "docs" / "adding-a-curriculum.md").read_text()
    for name in ("env.id", "make_env(encoding, parent=, name=", "level_numbers", "TERRAIN_TYPES", "HEIGHT_INDEX",
                 "SHAPE_INDEX", "type_encoding", "budget_scaled", "keeps_own_archive", "Lesson.step", "dict[str, X]",
                 "ray stop"):
        assert name in guide, name


def parser_commands() -> dict:
    """{"poet run": {flag: choices or None}} for every command of the parser without sub-commands."""
    import argparse

    from poet.cli import build_parser

    found = {}

    def walk(parser, prefix):
        subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
        if not subs:
            found[prefix] = {max(a.option_strings, key=len): (set(map(str, a.choices)) if a.choices else None)
                             for a in parser._actions if a.option_strings and not isinstance(a, argparse._HelpAction)}
        for action in subs:
            for name, child in action.choices.items():
                walk(child, f"{prefix} {name}")

    walk(build_parser(), "poet")
    return found


def readme_commands(commands) -> dict:
    """{"poet run": {flag: choices shown or None}} from the README's command table: each row's first cell, every
    `poet ...` in it (a flag's choices written ``--flag a\\|b``)."""
    rows = [line for line in (ROOT / "README.md").read_text().splitlines() if line.startswith("| `poet ")]
    shown: dict = {}
    for row in rows:
        cell = re.split(r"(?<!\\)\|", row)[1]
        for usage in re.findall(r"`(poet [^`]+)`", cell):
            words = usage.split()
            name = next(" ".join(words[:n]) for n in range(len(words), 0, -1) if " ".join(words[:n]) in commands)
            flags = shown.setdefault(name, {})
            for flag, choices in re.findall(r"(--[a-z][a-z-]*)(?: ([a-z0-9_-]+(?:\\\|[a-z0-9_-]+)+))?", usage):
                flags[flag] = set(choices.split("\\|")) if choices else flags.get(flag)
    return shown


def test_the_readme_command_table_shows_every_command_with_the_options_its_help_offers():
    commands = parser_commands()
    shown = readme_commands(commands)
    assert sorted(set(commands) - set(shown)) == [], "commands without a row"
    for name, flags in commands.items():
        assert sorted(set(flags) - set(shown[name])) == [], f"{name}: options --help offers that the row lacks"
        assert sorted(set(shown[name]) - set(flags)) == [], f"{name}: options the row shows that --help lacks"
        for flag, choices in flags.items():
            if choices is not None:
                assert shown[name][flag] == choices, f"{name} {flag}: the row shows {shown[name][flag]}, not {choices}"


def test_the_command_table_check_finds_a_missing_option(monkeypatch, tmp_path):
    commands = parser_commands()
    readme = tmp_path / "README.md"
    readme.write_text("| `poet status DIR` | x |\n| `poet compare DIR... --test-set handmade\\|broad` | y |\n")
    monkeypatch.setattr("tests.unit.test_docs.ROOT", tmp_path)
    shown = readme_commands(commands)
    assert shown["poet status"] == {} and shown["poet compare"] == {"--test-set": {"handmade", "broad"}}
    assert commands["poet compare"]["--test-set"] == {"handmade", "broad", "hard"}  # what the real check refuses
