"""docs/tutorial.md as a newcomer follows it: every block it marks fast (``<!-- fast: ... -->`` above the block)
runs as written in a fresh clone of the project, against the committed results, and writes only under
``outputs/`` (git-ignored: the clone's ``git status`` stays clean)."""

import os
import re
import shutil
import subprocess
import sys

import pytest

from tests.helpers import ROOT

FAST = re.compile(r"<!-- fast:[^>]*-->\s*```bash\n(.*?)```", re.S)


def fast_blocks(text: str) -> list[str]:
    return FAST.findall(text)


def test_the_tutorial_marks_its_fast_blocks():
    blocks = fast_blocks((ROOT / "docs" / "tutorial.md").read_text())
    assert len(blocks) >= 4 and all("poet " in block for block in blocks)
    # None of them trains or writes outside outputs/.
    for block in blocks:
        assert not re.search(r"poet (run|sweep|pretrain|final-test|tune)\b", block), block
        for target in re.findall(r"--(?:out|csv|render) (\S+)", block):
            assert target.startswith("outputs/"), target


@pytest.mark.slow
def test_the_tutorials_fast_commands_run_in_a_fresh_clone(tmp_path):
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout: no clone to make")
    clone = tmp_path / "clone"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True, timeout=300)
    for built in (ROOT / "policies").glob("_forward*.so"):  # what the install compiles
        shutil.copy2(built, clone / "policies" / built.name)
    env = {**os.environ, "PYTHONPATH": str(clone), "POET_PYTHON": sys.executable}
    for block in fast_blocks((ROOT / "docs" / "tutorial.md").read_text()):
        script = 'set -euo pipefail\npoet() { "$POET_PYTHON" -m poet "$@"; }\n' + block
        done = subprocess.run(["bash", "-c", script], cwd=clone, env=env, capture_output=True, text=True,
                              timeout=900)
        assert done.returncode == 0, f"{block}\n{done.stderr[-2000:]}"
    written = sorted(p.relative_to(clone).as_posix() for p in (clone / "outputs" / "tutorial").rglob("*"))
    assert "outputs/tutorial/grid.png" in written and "outputs/tutorial/quick_comparison.csv" in written
    changed = subprocess.run(["git", "status", "--porcelain"], cwd=clone, capture_output=True, text=True, check=True)
    assert changed.stdout == "", changed.stdout
