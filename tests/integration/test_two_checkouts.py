"""The same seed in two checkouts of the project gives the same run: every file byte for byte but the wall
times (``metrics.csv``'s column, the checkpoint's number) and the TensorBoard event files (named by the clock);
a run records its init policy relative to the project, and resumes from that checkout's copy."""

import json
import shutil

import numpy as np

from tests.helpers import ROOT, TINY, run_poet

COPIED = ("poet", "envs", "policies", "terrains", "runs", "tests/data")


def checkout(folder):
    """A copy of the project's code and data in ``folder`` (the compiled policy step included)."""
    for part in COPIED:
        shutil.copytree(ROOT / part, folder / part, ignore=shutil.ignore_patterns("__pycache__"))
    return folder


def checkpoint_without_wall_time(path):
    with np.load(path, allow_pickle=False) as data:
        arrays = {key: data[key] for key in data.files}
    document = json.loads(str(arrays.pop("state")))
    document.pop("wall_time")
    return document, arrays


def test_a_run_in_two_checkouts_gives_the_same_files(tmp_path):
    config = tmp_path / "tiny.json"
    config.write_text(json.dumps(TINY))
    outs = []
    for name in ("first", "second"):
        folder = checkout(tmp_path / name)
        out = folder / "outputs" / "run"
        done = run_poet("run", "random", "--budget", "smoke", "--config", str(config), "--out", str(out), "--local",
                        "--no-progress", cwd=folder, env={"PYTHONPATH": str(folder)})
        assert done.returncode == 0, done.stderr
        outs.append(out)
    first, second = outs
    files = sorted(p.relative_to(first) for p in first.rglob("*") if p.is_file() and "tfevents" not in p.name)
    assert files == sorted(p.relative_to(second) for p in second.rglob("*") if p.is_file() and "tfevents" not in p.name)
    assert {"run.json", "agents/generalist.npz", "agents_at_budget/generalist.npz", "archive.csv"} <= {
        f.as_posix() for f in files}
    for name in files:
        a, b = first / name, second / name
        if name.name == "metrics.csv":
            drop = [line.split(",", 2) for line in a.read_text().splitlines()], [
                line.split(",", 2) for line in b.read_text().splitlines()]
            assert [[r[0], r[2]] for r in drop[0]] == [[r[0], r[2]] for r in drop[1]], name
        elif name.name == "checkpoint.npz":
            (doc_a, arrays_a), (doc_b, arrays_b) = checkpoint_without_wall_time(a), checkpoint_without_wall_time(b)
            assert doc_a == doc_b and arrays_a.keys() == arrays_b.keys()
            assert all(np.array_equal(arrays_a[k], arrays_b[k]) for k in arrays_a), name
        else:
            assert a.read_bytes() == b.read_bytes(), name
    recorded = json.loads((first / "run.json").read_text())["init_policy"]
    assert recorded["path"] == "policies/pretrained/a1_flat.npz" and len(recorded["sha256"]) == 64
