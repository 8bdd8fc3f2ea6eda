"""A wheel of the toolkit (not the editable install) runs `poet evaluate --test-set` and `poet run` from any folder."""

import json
import os
import shutil
import subprocess
import sys

import pytest

from tests.helpers import ROOT, TINY


@pytest.mark.slow
def test_a_wheel_install_finds_its_grid_test_sets_and_policies_from_any_folder(tmp_path):
    wheels, site, elsewhere = tmp_path / "wheels", tmp_path / "site", tmp_path / "elsewhere"
    elsewhere.mkdir()
    # Built from a copy: setuptools builds in the tree (build/, *.egg-info), which must not touch the checkout.
    source = tmp_path / "source"
    shutil.copytree(ROOT, source, ignore=shutil.ignore_patterns(
        ".git", ".venv", "outputs", "results", "docs", "tests", "build", "resume", "*.egg-info", "__pycache__"))
    pip = [sys.executable, "-m", "pip", "--disable-pip-version-check", "-q"]
    built = subprocess.run([*pip, "wheel", str(source), "--no-deps", "-w", str(wheels)], capture_output=True, text=True,
                           timeout=600)
    assert built.returncode == 0, built.stderr
    (wheel,) = wheels.glob("poet_locomotion-*.whl")
    # The main install brings TensorBoard's viewer, not only the event writer (the README says to watch runs live).
    import zipfile

    with zipfile.ZipFile(wheel) as archive:
        metadata = archive.read(next(n for n in archive.namelist() if n.endswith(".dist-info/METADATA"))).decode()
    required = [line.split(":", 1)[1].strip() for line in metadata.splitlines() if line.startswith("Requires-Dist:")]
    assert any(r.startswith("tensorboard>=") and "extra" not in r for r in required), required
    installed = subprocess.run([*pip, "install", "--no-deps", "--target", str(site), str(wheel)], capture_output=True,
                               text=True, timeout=600)
    assert installed.returncode == 0, installed.stderr
    env = dict(os.environ, PYTHONPATH=str(site))

    def poet(*args):
        return subprocess.run([sys.executable, "-m", "poet", *args], capture_output=True, text=True, cwd=elsewhere,
                              env=env, timeout=600)

    where = subprocess.run([sys.executable, "-c", "import poet, poet_runs, policies; print(poet.__file__); "
                            "print(poet_runs.__file__); print(policies.__file__)"], capture_output=True, text=True,
                           cwd=elsewhere, env=env)
    assert where.returncode == 0, where.stderr
    assert all(line.startswith(str(site)) for line in where.stdout.split()), where.stdout  # not the source tree
    for test_set, count in (("handmade", 12), ("broad", 60)):
        result = poet("evaluate", "--policy", str(site / "policies" / "pretrained" / "a1_flat.npz"), "--test-set",
                      test_set, "--episodes", "1", "--json")
        assert result.returncode == 0, result.stderr
        assert len(json.loads(result.stdout)["episodes"]) == count
    # close-POET reads the grid; the tiny test sets are given by their paths in the source tree.
    config = elsewhere / "tiny.json"
    config.write_text(json.dumps({**TINY, **{key: str(ROOT / TINY[key]) for key in ("test_set_file", "broad_test_set_file")}}))
    result = poet("run", "close-poet", "--out", "run", "--config", str(config), "--local", "--no-progress")
    assert result.returncode == 0, result.stderr
    assert (elsewhere / "run" / "test.csv").is_file() and (elsewhere / "run" / "agents").is_dir()
