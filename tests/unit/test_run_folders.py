"""poet.records.run_folders: the one folder shape of every command that reads runs (a run, a sweep, a folder of
runs, a folder of arms), the arms named by their folders, and paths that name no run refused in one line."""

import json

import pytest

from poet.records.run_folders import FoundRun, RunFolderError, find_run_dirs


def run(path, algorithm="random"):
    path.mkdir(parents=True)
    (path / "run.json").write_text(json.dumps({"algorithm": algorithm}))
    return path


def test_a_run_and_a_sweep_leave_their_runs_to_be_labelled_by_their_settings(tmp_path):
    one = run(tmp_path / "one")
    assert find_run_dirs([one]) == [FoundRun(one)]
    sweep = tmp_path / "sweep"
    a, b = run(sweep / "random" / "seed_0"), run(sweep / "levels" / "seed_0", "levels")
    (sweep / "sweep.json").write_text(json.dumps({"runs": [{"path": "levels/seed_0"}, {"path": "random/seed_0"},
                                                           {"path": "random/seed_1"}]}))  # seed 1 not started
    assert find_run_dirs([sweep]) == [FoundRun(b), FoundRun(a)]  # the sweep's order


def test_a_folder_of_runs_is_one_arm_and_a_folder_of_arms_is_its_folders(tmp_path):
    seeds = [run(tmp_path / "random_target" / f"seed_{s}") for s in (1, 0)]
    assert find_run_dirs([tmp_path / "random_target"]) == [FoundRun(p, "random_target") for p in sorted(seeds)]
    run(tmp_path / "levels" / "seed_0", "levels")
    run(tmp_path / "deep" / "variant" / "seed_0")
    (tmp_path / "notes.txt").write_text("not a run")
    found = find_run_dirs([tmp_path])
    assert [(f.path.relative_to(tmp_path).as_posix(), f.arm) for f in found] == [
        ("deep/variant/seed_0", "deep/variant"), ("levels/seed_0", "levels"),
        ("random_target/seed_0", "random_target"), ("random_target/seed_1", "random_target")]


def test_labels_name_every_run_of_their_path(tmp_path):
    a, b = run(tmp_path / "a" / "seed_0"), run(tmp_path / "b")
    assert find_run_dirs([tmp_path / "a", b], labels=["box", "target"]) == [FoundRun(a, "box"), FoundRun(b, "target")]
    with pytest.raises(RunFolderError, match=r"1 label\(s\) for 2 path\(s\)"):
        find_run_dirs([tmp_path / "a", b], labels=["box"])


def test_a_path_that_names_no_run_is_refused_in_one_line(tmp_path):
    (tmp_path / "empty").mkdir()
    (tmp_path / "file.txt").write_text("x")
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "sweep.json").write_text("{")
    for path, message in [(tmp_path / "nowhere", "does not exist"), (tmp_path / "empty", "holds no run"),
                          (tmp_path / "file.txt", "is a file"), (tmp_path / "bad", "unreadable")]:
        with pytest.raises(RunFolderError, match=message) as error:
            find_run_dirs([path])
        assert "\n" not in str(error.value)
