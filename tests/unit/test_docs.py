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
