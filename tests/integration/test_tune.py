"""poet tune in subprocesses: a tiny study killed during a trial and resumed gives the finished trials and the
best settings of an uninterrupted one; its best.json runs with poet run --config; bad input is one line, exit
2, and writes nothing or damages no study."""

import csv
import json
import shutil
import signal
import subprocess
import sys
import time

import pytest

from tests.helpers import ROOT, TINY, run_poet, shared_fixture

SPACE = {"ars.step_size": {"float": [0.001, 0.05], "log": True}, "random.population": {"int": [1, 3]}}


def study_args(tmp, out):
    return ["tune", "random", "--trials", "3", "--budget", "smoke", "--config", str(tmp / "tiny.json"), "--space",
            str(tmp / "space.json"), "--workers", "2", "--out", str(out)]


def inputs(folder):
    (folder / "tiny.json").write_text(json.dumps(TINY))
    (folder / "space.json").write_text(json.dumps(SPACE))
    return folder


def make_whole(root) -> None:
    inputs(root)
    done = run_poet(*study_args(root, root / "whole"), timeout=900)
    assert done.returncode == 0, done.stderr


@pytest.fixture(scope="module")
def whole(tmp_path_factory):
    """An uninterrupted tiny study (made once in the session; the tests only read it)."""
    return shared_fixture(tmp_path_factory, "tune_whole", make_whole)


def finished_trials(out) -> list[dict]:
    with open(out / "trials.csv", newline="") as stream:
        return list(csv.DictReader(stream))


def start_study(tmp_path, name):
    """The tiny study into ``tmp_path/name``, in the background: (its process, its folder)."""
    inputs(tmp_path)
    out = tmp_path / name
    process = subprocess.Popen([sys.executable, "-m", "poet", *study_args(tmp_path, out)], cwd=ROOT,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return process, out


@pytest.mark.slow
def test_a_study_killed_during_a_trial_resumes_to_the_uninterrupted_study(tmp_path, whole):
    process, out = start_study(tmp_path, "killed")
    deadline = time.time() + 300
    trial = out / "trials" / "0000"
    while time.time() < deadline and process.poll() is None and not (trial / "checkpoint.npz").exists():
        time.sleep(0.05)
    time.sleep(1.0)
    process.send_signal(signal.SIGKILL)
    process.wait()
    assert process.returncode == -signal.SIGKILL and not (trial / "final_test.csv").exists()
    assert not (out / "trials.csv").exists()  # killed before any trial finished
    resumed = run_poet(*study_args(tmp_path, out), "--resume", timeout=900)
    assert resumed.returncode == 0, resumed.stderr
    assert finished_trials(out) == finished_trials(whole / "whole")
    assert json.loads((out / "best.json").read_text()) == json.loads((whole / "whole" / "best.json").read_text())
    import optuna

    study = optuna.load_study(study_name="poet-tune", storage=f"sqlite:///{out / 'study.db'}")
    states = [t.state.name for t in study.trials]
    assert states.count("COMPLETE") == 3 and "RUNNING" not in states
    assert all(t.user_attrs.get("cut_short") for t in study.trials if t.state.name == "FAIL")  # cut short, not counted


@pytest.mark.slow
def test_the_tables_follow_the_study_while_it_runs(tmp_path, whole):
    process, out = start_study(tmp_path, "running")
    deadline, seen = time.time() + 600, None
    while time.time() < deadline and process.poll() is None and seen is None:
        if (out / "trials.csv").is_file():
            seen = finished_trials(out)
        time.sleep(0.1)
    process.wait(timeout=600)
    assert seen is not None and 1 <= len(seen) < 3, seen  # written when the first trial ended, the study going on
    whole_rows = {row["trial"]: row for row in finished_trials(whole / "whole")}
    assert all(row == whole_rows[row["trial"]] for row in seen)  # the trial that ended first, as it ends
    assert process.returncode == 0 and finished_trials(out) == finished_trials(whole / "whole")


def test_a_baseline_study_runs_the_untuned_settings_first(tmp_path):
    inputs(tmp_path)
    out = tmp_path / "baseline"
    args = study_args(tmp_path, out)
    args[args.index("--trials") + 1] = "1"
    done = run_poet(*args, "--baseline", timeout=900)
    assert done.returncode == 0, done.stderr
    (row,) = finished_trials(out)
    stored = json.loads((out / "trials" / "0000.json").read_text())  # what the trial ran
    from poet.curricula.engine.run_config import resolve

    config, settings = resolve("smoke", TINY, algorithms=("random",))
    assert float(row["ars.step_size"]) == stored["ars"]["step_size"] == config.ars.step_size
    assert int(row["random.population"]) == stored["random"]["population"] == settings["random"].population
    assert json.loads((out / "tune.json").read_text())["baseline"] is True
    again = run_poet(*args, "--resume", timeout=300)  # the same folder, asked without a baseline
    assert again.returncode == 2 and "another baseline" in again.stderr


def test_the_best_settings_run_with_poet_run_config(tmp_path, whole):
    rows = finished_trials(whole / "whole")
    assert len(rows) == 3 and {row["state"] for row in rows} == {"complete"}
    best = json.loads((whole / "whole" / "best.json").read_text())
    assert best["ars"]["step_size"] in {float(row["ars.step_size"]) for row in rows}
    assert "validation" not in json.dumps(best)  # the validation sets stay the study's: a run tests on the test sets
    done = run_poet("run", "random", "--budget", "smoke", "--config", str(whole / "whole" / "best.json"), "--out",
                    str(tmp_path / "run"), "--local", "--no-progress")
    assert done.returncode == 0, done.stderr
    trial_run = json.loads((whole / "whole" / "trials" / "0000" / "run.json").read_text())
    assert trial_run["config"]["test_set_file"] == "validation_hard"  # trials score on the validation sets
    assert (whole / "whole" / "trials.png").stat().st_size > 0
    assert (whole / "whole" / "trials_settings.png").stat().st_size > 0


def test_bad_input_is_one_line_and_writes_nothing_or_damages_no_study(tmp_path, whole):
    inputs(tmp_path)
    study = tmp_path / "study"
    shutil.copytree(whole / "whole", study)
    before = {p: p.read_bytes() for p in study.rglob("*") if p.is_file()}
    (tmp_path / "unknown.json").write_text(json.dumps({"ars.step_sise": {"float": [0.001, 0.05]}}))
    (tmp_path / "outside.json").write_text(json.dumps({"random.population": {"int": [0, 3]}}))
    base = ["--budget", "smoke", "--config", str(tmp_path / "tiny.json")]
    fresh = tmp_path / "fresh"
    cases = [
        (["tune", "nope", "--trials", "1", "--out", str(fresh)], "unknown algorithm"),
        (["tune", "random", "--trials", "0", "--out", str(fresh)], "--trials must be at least 1"),
        (["tune", "random", "--trials", "1", *base, "--space", str(tmp_path / "unknown.json"), "--out", str(fresh)],
         "step_sise"),
        (["tune", "random", "--trials", "1", *base, "--space", str(tmp_path / "outside.json"), "--out", str(fresh)],
         "population must be at least 1"),
        ([*study_args(tmp_path, study)[:1], "levels", *study_args(tmp_path, study)[2:], "--resume"],
         "another algorithm"),
        ([*study_args(tmp_path, study)[:5], "quick", *study_args(tmp_path, study)[6:], "--resume"], "another budget"),
        (["tune", "random", "--trials", "3", *base, "--out", str(study), "--resume"], "another space"),
        ([*study_args(tmp_path, study)], "add --resume"),
    ]
    for args, words in cases:
        done = run_poet(*args)
        lines = done.stderr.strip().splitlines()
        assert done.returncode == 2 and len(lines) == 1 and words in lines[0], (args, done.stderr)
        assert not fresh.exists()
    assert {p: p.read_bytes() for p in study.rglob("*") if p.is_file()} == before
    broken = tmp_path / "broken"
    broken.mkdir()
    shutil.copy(study / "tune.json", broken / "tune.json")
    (broken / "study.db").write_text("not a database")
    done = run_poet(*study_args(tmp_path, broken), "--resume")
    assert done.returncode == 2 and "not an Optuna study database" in done.stderr
    assert (broken / "study.db").read_text() == "not a database"


def test_a_draw_that_breaks_a_rule_between_settings_fails_its_own_trial_and_the_study_goes_on(tmp_path, monkeypatch):
    """Each end beside the other's middle is valid, so the space passes its check; a draw that crosses the two
    bounds is not, and its run refuses it (exit 2): that trial fails, the next one runs, no best is written."""
    import poet.commands.tune as tune

    space = {"adr.widen_above": {"float": [0.3, 0.6]}, "adr.narrow_below": {"float": [0.1, 0.35]}}
    (tmp_path / "space.json").write_text(json.dumps(space))
    monkeypatch.setattr(tune, "draw_settings", lambda *_: {"adr.widen_above": 0.31, "adr.narrow_below": 0.34})
    study = tune.Study("adr", tmp_path / "study", trials=2, budget="smoke", space=tmp_path / "space.json",
                       config=TINY, poll_s=0.2)
    summary = study.run()
    assert (summary["trials"], summary["failed"], summary["complete"]) == (2, 2, 0)
    assert not (tmp_path / "study" / "best.json").exists()
    log = (tmp_path / "study" / "trials" / "0000.log").read_text()
    assert "narrow_below < widen_above" in log and "Traceback" not in log
