"""Sweeps: seeds and configs parsed, a killed sweep resumed (every run finishes once), side-by-side shares."""

import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from poet.commands.sweep import (
    Sweep,
    SweepError,
    loop_time_left_s,
    parse_seeds,
    run_status,
    side_by_side,
    split_config,
    sweep_progress,
)
from tests.helpers import ROOT, TINY, run_outcome, run_poet


def test_parse_seeds():
    assert parse_seeds("0-4") == [0, 1, 2, 3, 4]
    assert parse_seeds("0-2,7") == [0, 1, 2, 7]
    assert parse_seeds("3") == [3]
    for bad in ("", "a", "4-2", "1,1", "-1"):
        with pytest.raises(SweepError):
            parse_seeds(bad)


def test_split_config_merges_sections_on_the_common_keys():
    merged = split_config({"test_every": 3, "ars": {"directions": 8}, "open-poet": {"ars": {"noise": 0.02},
                                                                                   "population": 4}},
                          ["open-poet", "generalist"])
    assert merged["open-poet"] == {"test_every": 3, "ars": {"directions": 8, "noise": 0.02}, "population": 4}
    assert merged["generalist"] == {"test_every": 3, "ars": {"directions": 8}}
    with pytest.raises(SweepError, match="does not run"):
        split_config({"close-poet": {}}, ["open-poet"])


def test_bad_sweeps_are_refused_before_anything_is_written(tmp_path):
    out = tmp_path / "sweep"
    for kwargs, message in [
        (dict(algorithms=["open-poets"]), "unknown algorithm"),
        (dict(algorithms=["open-poet"], config={"populaton": 3}), "populaton"),
        (dict(algorithms=["open-poet", "generalist"], config={"generalist": {"children": "many"}}), "children"),
        (dict(algorithms=["open-poet"], budget="huge"), "unknown budget"),
    ]:
        with pytest.raises(SweepError, match=message):
            Sweep(out, seeds=[0], **kwargs)
        assert not out.exists()
    result = run_poet("sweep", "--algorithms", "open-poet", "--seeds", "0-x", "--out", str(out), "--local")
    assert result.returncode == 2 and "bad --seeds" in result.stderr and not out.exists()
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "notes.txt").write_text("mine")
    result = run_poet("sweep", "--algorithms", "open-poet", "--out", str(tmp_path / "other"), "--local")
    assert result.returncode == 2 and "holds no sweep" in result.stderr


def test_side_by_side_shares_the_cluster():
    assert side_by_side(64, 15) == (15, 4)
    assert side_by_side(8, 15) == (8, 1)
    assert side_by_side(64, 4, workers=8) == (4, 8)
    assert side_by_side(2, 0) == (0, 0)


@pytest.mark.slow
def test_a_sweep_killed_in_its_second_run_finishes_every_run_once(tmp_path):
    config = tmp_path / "tiny.json"
    config.write_text(json.dumps(TINY))
    out = tmp_path / "sweep"
    args = ["sweep", "--algorithms", "open-generalist,close-poet", "--seeds", "0-1", "--budget", "smoke",
            "--config", str(config), "--out", str(out), "--local", "--no-progress"]
    process = subprocess.Popen([sys.executable, "-m", "poet", *args], cwd=ROOT, stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL, start_new_session=True)
    second = out / "close-poet" / "seed_0"  # seed-major order: every algorithm's seed 0 first
    deadline = time.time() + 240
    while not (second / "checkpoint.npz").is_file() and time.time() < deadline:
        time.sleep(0.05)
    process.send_signal(signal.SIGKILL)
    process.wait()
    first = out / "open-generalist" / "seed_0"
    assert run_status(first)["status"] == "finished"
    assert run_status(second)["status"] == "in progress"  # killed inside it, not after
    assert run_status(out / "close-poet" / "seed_1")["status"] == "pending"
    first_files = {path: path.read_bytes() for path in first.rglob("*") if path.is_file()}

    result = run_poet(*args, "--resume")
    assert result.returncode == 0, result.stderr
    assert all(row["status"] == "finished" for row in Sweep(out, algorithms=["open-generalist", "close-poet"],
                                                              seeds=[0, 1], budget="smoke", config=TINY,
                                                              resume=True).status())
    # The finished run was not touched again; the killed one ends as if never killed.
    assert {path: path.read_bytes() for path in first.rglob("*") if path.is_file()} == first_files
    alone = tmp_path / "alone"
    assert run_poet("run", "close-poet", "--out", str(alone), "--budget", "smoke", "--seed", "0", "--config",
                    str(config), "--local", "--no-progress").returncode == 0
    assert run_outcome(second) == run_outcome(alone)
    # A second call with the same arguments changes nothing.
    everything = {path: path.read_bytes() for path in out.rglob("*") if path.is_file()}
    again = run_poet(*args, "--resume")
    assert again.returncode == 0 and "nothing left to run" in again.stdout
    assert {path: path.read_bytes() for path in out.rglob("*") if path.is_file()} == everything


def test_cluster_commands_start_new_runs_with_their_config_and_resume_started_ones(tmp_path):
    sweep = Sweep(tmp_path / "sweep", algorithms=["open-poet", "generalist"], seeds=[0, 1], budget="smoke",
                  config={"test_every": 3, "generalist": {"eval_episodes": 4}})
    sweep.start()
    configs = tmp_path / "sweep" / "configs"
    configs.mkdir()
    first = sweep.runs[1]  # generalist seed 0
    command = sweep._command(first, "127.0.0.1:6379", 3, configs)
    assert command[3:5] == ["run", "generalist"] and "--resume" not in command
    assert command[command.index("--workers") + 1] == "3" and command[command.index("--seed") + 1] == "0"
    assert json.loads((configs / "generalist.json").read_text()) == {"test_every": 3, "eval_episodes": 4}
    (first.path).mkdir(parents=True)
    (first.path / "run.json").write_text("{}")  # as if it had started
    resumed = sweep._command(first, "127.0.0.1:6379", 3, configs)
    assert resumed[-1] == "--resume" and "--config" not in resumed and "--seed" not in resumed


def test_a_finished_run_whose_checkpoint_left_the_tree_stays_finished(tmp_path):
    # results/ keeps a finished run's CSVs without its checkpoint: neither a sweep nor poet run --resume may
    # start it again over them.
    config = tmp_path / "tiny.json"
    config.write_text(json.dumps(TINY))
    out = tmp_path / "sweep"
    args = ["sweep", "--algorithms", "random", "--seeds", "0", "--budget", "smoke", "--config", str(config),
            "--out", str(out), "--local", "--no-progress"]
    assert run_poet(*args).returncode == 0
    run = out / "random" / "seed_0"
    (run / "checkpoint.npz").unlink()
    files = {path: path.read_bytes() for path in run.rglob("*") if path.is_file()}
    assert run_status(run)["status"] == "finished" and run_status(run)["charged"] >= TINY["budget_env_steps"]
    again = run_poet(*args, "--resume")
    assert again.returncode == 0 and "nothing left to run" in again.stdout
    resumed = run_poet("run", "random", "--out", str(run), "--resume", "--local", "--no-progress")
    assert resumed.returncode == 2 and "nothing to resume" in resumed.stderr
    assert len(resumed.stderr.strip().splitlines()) == 1
    assert {path: path.read_bytes() for path in run.rglob("*") if path.is_file()} == files
    status = run_poet("status", str(out))
    assert status.returncode == 0 and "all 1 run(s) finished" in status.stdout, status.stderr
    assert {path: path.read_bytes() for path in run.rglob("*") if path.is_file()} == files


def write_progress_run(path, *, algorithm, seed, rows, budget=1000, checkpoint_charged=None):
    """A run directory by hand: ``rows`` of (env_steps, wall_time_s) in metrics.csv, the running totals
    charging 100 steps per row to the minimal criterion and the rest to ARS updates (its free test steps left
    out), a hand-made test of distances 1 and 2 m at the last row (and 5 m on the broad set, which the status
    leaves out)."""
    from poet.records.budget import Budget

    path.mkdir(parents=True)
    (path / "run.json").write_text(json.dumps({"algorithm": algorithm, "seed": seed,
                                               "config": {"budget_env_steps": budget}}))
    metrics = ["iteration,wall_time_s,env_steps,steps_optimisation,steps_criterion,steps_test"] + [
        f"{i},{wall},{steps},{steps - 100 * (i + 1)},{100 * (i + 1)},{steps}" for i, (steps, wall) in enumerate(rows)]
    (path / "metrics.csv").write_text("\n".join(metrics) + "\n")
    last = len(rows) - 1
    (path / "test.csv").write_text("iteration,distance_m,test_set\n0,9.0,handmade\n"
                                   f"{last},1.0,handmade\n{last},2.0,handmade\n{last},5.0,broad\n")
    if checkpoint_charged is not None:
        budget_state = Budget(budget)
        budget_state.add("optimisation", checkpoint_charged)
        np.savez(path / "checkpoint.npz", state=np.array(json.dumps({"budget": budget_state.to_json()})))


def test_sweep_progress_and_the_loop_time_left_on_hand_made_runs(tmp_path):
    out = tmp_path / "sweep"
    out.mkdir()
    runs = [("random", 0), ("levels", 0), ("random", 1), ("levels", 1)]
    (out / "sweep.json").write_text(json.dumps({"runs": [{"algorithm": a, "seed": s, "path": f"{a}/seed_{s}"}
                                                         for a, s in runs]}))
    # random's pace: 100 loop s over 1000 steps; levels': 330 s over 1100 (both finished, no checkpoint).
    write_progress_run(out / "random/seed_0", algorithm="random", seed=0, rows=[(500, 40.0), (1000, 100.0)])
    write_progress_run(out / "levels/seed_0", algorithm="levels", seed=0, rows=[(600, 100.0), (1100, 330.0)])
    write_progress_run(out / "random/seed_1", algorithm="random", seed=1, rows=[(400, 35.0)], checkpoint_charged=400)
    rows = sweep_progress(out)
    assert [(r["algorithm"], r["seed"], r["status"]) for r in rows] == [
        ("random", 0, "finished"), ("levels", 0, "finished"), ("random", 1, "in progress"), ("levels", 1, "pending")]
    assert [r["iterations"] for r in rows] == [2, 2, 1, 0] and rows[1]["loop_s"] == 330.0
    assert rows[2]["charged"] == 400 and rows[0]["last_test_m"] == 1.5 and np.isnan(rows[3]["last_test_m"])
    # levels seed 0 at its last row: 900 of 1100 charged steps in updates; none yet for a pending run.
    assert rows[1]["train_share"] == pytest.approx(900 / 1100) and np.isnan(rows[3]["train_share"])
    # random seed 1: 600 steps at 0.1 s; levels seed 1: 1000 steps at 0.3 s.
    assert loop_time_left_s(rows) == pytest.approx(60.0 + 300.0)
    # An algorithm with no finished run goes at all finished runs' pace, 430 s / 2100 steps.
    stranger = {"algorithm": "adr", "seed": 0, "status": "pending", "charged": 0, "budget": None}
    assert loop_time_left_s(rows[:2] + [stranger]) == pytest.approx(1000 * 430 / 2100)
    # None finished: at the pace so far of the one in progress, 35 s / 400 steps, for its 600 and levels' 1000.
    assert loop_time_left_s(rows[2:]) == pytest.approx((600 + 1000) * 35 / 400)
    assert np.isnan(loop_time_left_s(rows[3:]))
    files = {path: path.read_bytes() for path in out.rglob("*") if path.is_file()}
    result = run_poet("status", str(out))
    assert result.returncode == 0, result.stderr
    assert "2 of 4 finished, 1 in progress, 1 pending; about 0.1 h of loop time left" in result.stdout
    assert "random               1  in progress           1         400       1,000       0.6" in result.stdout
    assert "       0.6         4.00     75.0           -" in result.stdout
    assert "1.50     80.0" in result.stdout and "1.50     81.8" in result.stdout
    assert "0.0          nan      nan" in result.stdout
    one = run_poet("status", str(out / "levels/seed_0"))
    assert one.returncode == 0 and "all 1 run(s) finished" in one.stdout and "5.5" in one.stdout
    assert {path: path.read_bytes() for path in out.rglob("*") if path.is_file()} == files
    (out / "levels/seed_0/final_test.csv").write_text("iteration\n")  # as poet final-test leaves a run
    assert "       5.5         1.50     81.8      scored" in run_poet("status", str(out)).stdout
    # A folder of runs that is no sweep (an experiment's lanes): every run under it, named by its folder.
    lanes = run_poet("status", str(tmp_path))
    assert lanes.returncode == 0, lanes.stderr
    assert "sweep/random         1  in progress" in lanes.stdout and "sweep/levels         0  finished" in lanes.stdout
    assert "2 of 3 finished, 1 in progress, 0 pending" in lanes.stdout  # a folder knows no planned run
    seeds = run_poet("status", str(out / "random"))
    assert seeds.returncode == 0 and "random               0  finished" in seeds.stdout
    (tmp_path / "empty").mkdir()
    for bad, message in [(tmp_path / "empty", "holds no run"), (tmp_path / "nowhere", "does not exist")]:
        result = run_poet("status", str(bad))
        assert result.returncode == 2 and message in result.stderr and len(result.stderr.splitlines()) == 1
    (out / "sweep.json").write_text("{")
    result = run_poet("status", str(out))
    assert result.returncode == 2 and "unreadable" in result.stderr, result.stderr
