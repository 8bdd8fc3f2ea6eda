"""Each curriculum end to end in a subprocess at a tiny budget; resume after a kill; bad input."""

import csv
import json
import subprocess
import sys
import time

import pytest

from terrains import ENCODING_NAMES
from tests.helpers import (
    ALGORITHMS,
    FINGERPRINTS,
    ROOT,
    TINY,
    TINY_SECTIONS,
    event_images,
    event_scalars,
    fingerprint,
    kill_after_two_iterations,
    made_once,
    rows,
    run_outcome,
    run_poet,
    shared_folder,
)

# Settings that change what a teacher does (a region, scoring from the training rollouts, training on new
# levels), each run and resumed like an algorithm.
VARIANTS = {"random-on-the-hard-region": ("random", {"random": {"region": "hard"}}),
            "sfl-scored-by-own-rollouts": ("sfl", {"sfl": {"refresh_every": 2, "keep": 2, "score_from": "rollouts",
                                                           "candidates": 3, "scoring_steps": 1}}),
            "plr-training-on-new-levels": ("plr", {"plr": {"buffer_size": 3, "new_levels_train": True}}),
            "accel-training-on-new-levels": ("accel", {"accel": {"buffer_size": 3, "new_levels_train": True}}),
            "random-with-a-grown-gru": ("random", {"hidden_size": 16}),
            "random-with-foot-contacts": ("random", {"foot_contacts": True}),
            "random-with-a-wider-stance": ("random", {"stance_widening": 0.02})}


@pytest.fixture
def tiny_config(tmp_path):
    path = tmp_path / "tiny.json"
    path.write_text(json.dumps({**TINY, **TINY_SECTIONS}))
    return path


@pytest.fixture(scope="module")
def seed_3_runs(tmp_path_factory):
    """Each algorithm's tiny run at seed 3, made once in the session (by whichever test process needs it first)
    for the tests that read it: returns a function of the algorithm giving (its run directory, the finished
    command)."""
    folder = shared_folder(tmp_path_factory, "seed_3_runs")
    folder.mkdir(parents=True, exist_ok=True)
    config = folder / "tiny.json"
    with made_once(config):
        if not config.is_file():
            config.write_text(json.dumps({**TINY, **TINY_SECTIONS}))

    def run(algorithm):
        out, outcome = folder / algorithm, folder / f"{algorithm}.command.json"
        with made_once(outcome):
            if not outcome.is_file():
                done = run_poet("run", algorithm, "--out", str(out), "--config", str(config), "--local",
                                "--no-progress", "--seed", "3")
                outcome.write_text(json.dumps({"args": done.args, "returncode": done.returncode,
                                               "stdout": done.stdout, "stderr": done.stderr}))
        done = json.loads(outcome.read_text())
        return out, subprocess.CompletedProcess(done["args"], done["returncode"], done["stdout"], done["stderr"])

    return run


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_each_algorithm_runs_and_leaves_its_run_directory(seed_3_runs, algorithm):
    out, result = seed_3_runs(algorithm)
    assert result.returncode == 0, result.stderr
    assert {p.name for p in out.iterdir()} >= {"run.json", "metrics.csv", "test.csv", "archive.csv", "agents",
                                               "checkpoint.npz"}
    run = json.loads((out / "run.json").read_text())
    assert run["algorithm"] == algorithm and run["seed"] == 3 and run["observation_version"] == "a1-pmtg-obs-v3"
    assert run["init_policy"]["path"].endswith("a1_flat.npz")
    metrics = rows(out / "metrics.csv")
    assert metrics and int(metrics[-1]["env_steps"]) >= TINY["budget_env_steps"]
    # The charged steps are the sum of the purposes; the test set is counted apart.
    last = metrics[-1]
    assert int(last["env_steps"]) == sum(int(last[f"steps_{p}"]) for p in ("optimisation", "evaluation", "criterion",
                                                                            "transfer"))
    assert int(last["steps_test"]) > 0 and int(last["steps_optimisation"]) > 0
    test = rows(out / "test.csv")
    agents = sorted(p.stem for p in (out / "agents").glob("*.npz"))
    last_test = [row for row in test if row["iteration"] == test[-1]["iteration"]]
    assert agents and {row["agent"] for row in last_test} == set(agents)  # the last test: the agents left
    # The score the run wrote is the one the comparison plots compute from test.csv.
    from poet.analysis.curves import test_curve
    from poet.analysis.runs import read_run

    run_data = read_run(out)
    final = test_curve(run_data, within_budget=False).iloc[-1]["value"]
    assert float(last["test_distance_m"]) == pytest.approx(final, abs=1e-4)
    handmade = [row for row in test if row["test_set"] == "handmade"]
    answering_episodes = TINY["test_terrain_seeds"] * TINY["test_episodes"] * len({row["terrain"] for row in handmade})
    falls = test_curve(run_data, metric="falls", within_budget=False).iloc[-1]["value"]
    assert int(last["test_falls"]) == round(falls * answering_episodes)
    from terrains import load_encodings

    broad = [t["name"] for t in load_encodings(ROOT / TINY["broad_test_set_file"])]
    handmade_names = {t["name"] for t in load_encodings(ROOT / TINY["test_set_file"])}
    assert {row["terrain"] for row in handmade} == handmade_names
    # The periodic tests take the broad set's first terrain; the budget test, at the last iteration that ended
    # within the budget, takes both sets whole (marked at_budget where it adds to a periodic test).
    steps = {int(row["iteration"]) + 1: int(row["env_steps"]) for row in metrics}
    within = max([0] + [i for i, n in steps.items() if n <= TINY["budget_env_steps"]])
    at_budget = [row for row in test if int(row["iteration"]) == within]
    assert {row["at_budget"] for row in test if int(row["iteration"]) != within} == {"0"}
    assert {row["at_budget"] for row in at_budget} >= {"1"} and all(int(r["env_steps"]) <= TINY["budget_env_steps"]
                                                                    for r in at_budget)
    assert {row["terrain"] for row in at_budget if row["test_set"] == "broad"} == set(broad)
    assert {row["terrain"] for row in at_budget if row["test_set"] == "handmade"} == handmade_names
    from policies import load_policy as load

    budget_agents = sorted((out / "agents_at_budget").glob("*.npz"))
    assert {p.stem for p in budget_agents} == {row["agent"] for row in at_budget}
    assert all(load(p)[2]["iteration"] == within for p in budget_agents)
    periodic = [row for row in test if row["test_set"] == "broad" and int(row["iteration"]) != within]
    assert {row["terrain"] for row in periodic} == set(broad[:1])
    assert test_curve(run_data, within_budget=True)["env_steps"].max() <= TINY["budget_env_steps"]
    archive = rows(out / "archive.csv")
    assert archive and all(row["status"] in ("active", "retired") for row in archive)
    if algorithm in ("open-poet", "open-generalist"):
        assert int(last["archive_size"]) == len(archive) > 1  # the wide criterion admitted children
        assert any(row["parent"] != "" and row["novelty"] != "" for row in archive)
    elif algorithm == "random":  # every iteration's fresh terrains, the last ones active
        assert len(archive) == TINY["population"] * len(metrics)
        assert sum(row["status"] == "active" for row in archive) == TINY["population"]
    elif algorithm == "ramp":  # flat ground and the points the lines moved to, each the child of the one before
        assert len(archive) > 4 and all(row["parent"] != "" for row in archive[1:])
        progress = rows(out / "progress.csv")
        assert {row["name"] for row in progress} == {"ramp_mountains", "ramp_steps", "ramp_hills", "ramp_stairs"}
        assert max(float(row["value"]) for row in progress) > 0
    elif algorithm in ("plr", "accel"):  # every level met stays archived; the buffer's are the active ones
        progress = rows(out / "progress.csv")
        last_row = {row["name"]: float(row["value"]) for row in progress if row["iteration"] == progress[-1]["iteration"]}
        assert last_row["replay_steps"] > 0 and last_row["exploration_steps"] > 0
        assert sum(row["status"] == "active" for row in archive) == last_row["buffer_levels"] == 3
        assert int(last["steps_evaluation"]) > 0  # the scoring steps
        if algorithm == "accel":  # edited children of replayed levels
            assert any(row["parent"] != "" for row in archive)
    elif algorithm == "alp-gmm":
        progress = rows(out / "progress.csv")
        assert max(float(row["value"]) for row in progress if row["name"] == "mixture_components") >= 2
        assert len(archive) == TINY["population"] * len(metrics)
    elif algorithm == "adr":
        progress = rows(out / "progress.csv")
        assert {f"high_{name}" for name in ENCODING_NAMES} <= {row["name"] for row in progress}
        assert len(archive) == TINY["population"] * len(metrics)
    elif algorithm == "sfl":  # a refill every iteration; the kept levels and this iteration's are the active ones
        progress = rows(out / "progress.csv")
        last_row = {row["name"]: float(row["value"]) for row in progress if row["iteration"] == progress[-1]["iteration"]}
        assert last_row["refills"] == len(metrics) and 1 <= last_row["buffer_levels"] <= 2
        assert 1 <= sum(row["status"] == "active" for row in archive) <= 2 + TINY["population"]
        assert int(last["steps_evaluation"]) == 0  # scored from the training rollouts: no step spent on scoring
    else:
        assert len(archive) == (2 if algorithm == "close-poet" else 32)
    if algorithm in ("open-poet", "close-poet"):  # a row per active env at every transfer step
        transfers = rows(out / "transfers.csv")
        by_iteration = {}
        for row in transfers:
            by_iteration.setdefault(int(row["iteration"]), []).append(row)
        assert sorted(by_iteration) == list(range(TINY["transfer_every"] - 1, len(metrics), TINY["transfer_every"]))
        assert all(len(group) == int(metrics[i]["active_envs"]) for i, group in by_iteration.items())
        assert all(sum(int(r["taken"]) for r in by_iteration.get(i, [])) == int(metrics[i]["agents_replaced"])
                   for i in range(len(metrics)))
        assert all(float(r["challenger_score"]) >= float(r["incumbent_score"]) for r in transfers)
    else:
        assert not (out / "transfers.csv").exists()
    if algorithm == "levels":
        progress = rows(out / "progress.csv")
        assert {row["name"] for row in progress} == {f"level_{kind}" for kind in ("mountains", "steps", "hills", "stairs")}
        assert max(float(row["value"]) for row in progress) > 1  # promoted
    from policies import load_policy

    _, _, metadata = load_policy(out / "agents" / f"{agents[0]}.npz")
    assert metadata["trained_by"] == f"poet run {algorithm}" and metadata["init_policy"]["metadata"]["kind"]
    assert fingerprint(out) == json.loads(FINGERPRINTS.read_text())[algorithm], "the run files changed (parts above)"


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_resume_after_a_kill_equals_an_uninterrupted_run(tmp_path, tiny_config, seed_3_runs, algorithm):
    (whole, done), killed = seed_3_runs(algorithm), tmp_path / "killed"
    assert done.returncode == 0, done.stderr
    command = [sys.executable, "-m", "poet", "run", algorithm, "--out", str(killed), "--config", str(tiny_config),
               "--local", "--no-progress", "--seed", "3"]
    kill_after_two_iterations(command, killed)
    assert len(rows(killed / "metrics.csv")) < len(rows(whole / "metrics.csv"))
    resumed = run_poet("run", algorithm, "--out", str(killed), "--local", "--no-progress", "--resume")
    assert resumed.returncode == 0, resumed.stderr
    assert run_outcome(killed) == run_outcome(whole)
    # The event files too: the resumed curves continue with no step twice and none missing.
    events = event_scalars(killed)
    assert events == event_scalars(whole) and "test/handmade/distance_m" in events
    assert all(len({step for step, _ in values}) == len(values) for values in events.values())
    assert len(list(killed.glob("events.out.tfevents.*"))) == 2  # one file per attempt


def test_a_runs_event_files_hold_its_tests_steps_and_teacher_state(seed_3_runs):
    import pandas as pd

    from poet.curricula import answers
    from poet.records.scores import success

    out, done = seed_3_runs("adr")
    assert done.returncode == 0, done.stderr
    events = event_scalars(out)
    test = pd.read_csv(out / "test.csv")
    test["success"] = success(test["distance_m"], test["fell"])
    for test_set in ("handmade", "broad"):
        periodic = answers(test[(test["test_set"] == test_set) & (test["at_budget"] == 0)])
        by_step = periodic.groupby("env_steps")[["distance_m", "success", "fell"]].mean()
        for column, name in (("distance_m", "distance_m"), ("success", "success"), ("fell", "falls")):
            written = events[f"test/{test_set}/{name}"]
            assert [step for step, _ in written] == list(by_step.index)
            assert [value for _, value in written] == pytest.approx(list(by_step[column]), abs=1e-5)
    budget = answers(test[(test["iteration"] == test.loc[test["at_budget"] == 1, "iteration"].iloc[0])
                          & (test["test_set"] == "handmade")])
    assert events["budget_test/handmade/distance_m"] == [(int(budget["env_steps"].iloc[0]),
                                                          pytest.approx(budget["distance_m"].mean(), abs=1e-5))]
    metrics = rows(out / "metrics.csv")
    assert [step for step, _ in events["steps/charged"]] == [int(row["env_steps"]) for row in metrics]
    assert [value for _, value in events["archive/size"]] == [float(row["archive_size"]) for row in metrics]
    assert [value for _, value in events["steps/optimisation"]] == [float(row["steps_optimisation"]) for row in metrics]
    progress = rows(out / "progress.csv")
    width = [(int(row["env_steps"]), float(row["value"])) for row in progress if row["name"] == "box_width_mean"]
    assert [(step, pytest.approx(value, abs=1e-4)) for step, value in width] == events["teacher/box_width_mean"]
    assert {f"teacher/{row['name']}" for row in progress} <= set(events)
    assert event_images(out)["archive/spread"] == list(by_step.index)  # a picture of the archive at each test


def test_no_tensorboard_writes_no_event_file_and_the_same_run(tmp_path, tiny_config, seed_3_runs):
    (whole, done), out = seed_3_runs("random"), tmp_path / "quiet"
    assert done.returncode == 0, done.stderr
    result = run_poet("run", "random", "--out", str(out), "--config", str(tiny_config), "--local", "--no-progress",
                      "--seed", "3", "--no-tensorboard")
    assert result.returncode == 0, result.stderr
    assert not list(out.glob("events.out.tfevents.*")) and list(whole.glob("events.out.tfevents.*"))
    assert run_outcome(out) == run_outcome(whole)


def test_bad_input_is_one_line_and_writes_nothing(tmp_path, tiny_config):
    from tests.helpers import rewrite

    bad_type = tmp_path / "bad_type.json"
    bad_type.write_text(json.dumps({"population": "many"}))
    unknown = tmp_path / "unknown.json"
    unknown.write_text(json.dumps({"populaton": 3}))
    not_policy = tmp_path / "policy.npz"
    not_policy.write_bytes(b"nope")
    bad_grid = tmp_path / "grid.json"
    bad_grid.write_text(json.dumps({"cells": [{"encoding": [0.1] * 7 + [float("nan")]}]}))
    grid_config = tmp_path / "grid_config.json"
    grid_config.write_text(json.dumps({"grid_file": str(bad_grid)}))
    bad_test_set = tmp_path / "test_set.json"
    bad_test_set.write_text(json.dumps({"terrains": [{"encoding": [0.1] * 9}]}))
    test_config = tmp_path / "test_config.json"
    test_config.write_text(json.dumps({"test_set_file": str(bad_test_set)}))
    teacher_configs = {}
    for name, section in (("score", {"plr": {"level_score": "value_loss"}}), ("buffer", {"accel": {"buffer_size": 0}}),
                          ("replay", {"plr": {"replay_probability": 1.5}}), ("option", {"alp-gmm": {"components": 3}})):
        teacher_configs[name] = tmp_path / f"{name}.json"
        teacher_configs[name].write_text(json.dumps(section))
    out = tmp_path / "out"
    cases = [
        (["run", "plr", "--out", str(out), "--config", str(teacher_configs["score"])], "unknown level_score 'value_loss'"),
        (["run", "accel", "--out", str(out), "--config", str(teacher_configs["buffer"])], "buffer_size must be"),
        (["run", "plr", "--out", str(out), "--config", str(teacher_configs["replay"])], "replay_probability must be"),
        (["run", "alp-gmm", "--out", str(out), "--config", str(teacher_configs["option"])], "unknown key(s) ['components']"),
        (["run", "open-poets", "--out", str(out)], "unknown algorithm"),
        (["run", "open-poet", "--out", str(out), "--budget", "huge"], "argument --budget: invalid choice: 'huge'"),
        (["run", "open-poet", "--out", str(out), "--config", str(unknown)], "populaton"),
        (["run", "open-poet", "--out", str(out), "--config", str(bad_type)], "population"),
        (["run", "open-poet", "--out", str(out), "--init", str(not_policy)], "not a readable .npz"),
        (["run", "close-poet", "--out", str(out), "--config", str(grid_config)], "not a finite number"),
        (["run", "open-poet", "--out", str(out), "--config", str(test_config)], "must have 8 values"),
        (["run", "open-poet", "--out", str(tmp_path / "none"), "--resume"], "no run to resume"),
        (["run", "open-poet", "--out", str(tmp_path)], "not empty"),
        (["run", "ramp", "--out", str(out), "--target", "0.1,0.2"], "8 values"),
        (["run", "ramp", "--out", str(out), "--target", "0,0,1.5,0,0,0,0,0"], "outside [0, 1]"),
        (["run", "levels", "--out", str(out), "--target", "0,0,1,0,0,0,0,0"], "ramp curriculum only"),
    ]
    for args, message in cases:
        result = run_poet(*args, "--local")
        lines = [line for line in result.stderr.splitlines() if line.startswith("poet:")]
        assert result.returncode == 2 and len(lines) == 1 and message in lines[0], (args, result.stderr)
        assert "Traceback" not in result.stderr
        assert not out.exists() and not (tmp_path / "none").exists()
    # A v1 policy as --init: the migrate line.
    old = tmp_path / "old.npz"
    from policies import PRETRAINED_FLAT

    old.write_bytes(PRETRAINED_FLAT.read_bytes())
    for version in ("a1-pmtg-obs-v1", "a1-pmtg-obs-v2"):
        rewrite(old, observation_version=version)
        result = run_poet("run", "open-poet", "--out", str(out), "--init", str(old), "--local")
        assert result.returncode == 2 and "poet policy migrate" in result.stderr and not out.exists()


def test_list_names_every_algorithm_and_budget():
    result = run_poet("run", "--list")
    assert result.returncode == 0, result.stderr
    for name in (*ALGORITHMS, "smoke", "quick", "medium", "long", "thesis"):
        assert name in result.stdout
    # The library keeps no measured times: the budgets' line points to the docs, which do.
    assert "minutes" not in result.stdout and "docs/curricula.md" in result.stdout


def test_an_address_where_no_cluster_answers_fails_fast(tmp_path):
    for command in ("run", "pretrain"):
        out = tmp_path / command
        args = ["run", "open-poet"] if command == "run" else ["pretrain"]
        started = time.time()
        result = run_poet(*args, "--out", str(out), "--address", "127.0.0.9:6399", timeout=60)
        assert time.time() - started < 15
        lines = [line for line in result.stderr.splitlines() if line.startswith("poet:")]
        assert result.returncode == 2 and len(lines) == 1 and "no Ray cluster answers at 127.0.0.9:6399" in lines[0]
        assert not out.exists()


@pytest.mark.slow
def test_one_and_two_ray_workers_give_the_same_run(seed_3_runs, tmp_path, tiny_config):
    # The in-process run (one worker, no Ray) against two Ray workers, and both against the stored fingerprint.
    local, _ = seed_3_runs("open-poet")
    out = tmp_path / "workers_2"
    result = run_poet("run", "open-poet", "--out", str(out), "--config", str(tiny_config), "--workers", "2",
                      "--no-progress", "--seed", "3")
    assert result.returncode == 0, result.stderr
    assert run_outcome(out) == run_outcome(local)
    assert fingerprint(out) == json.loads(FINGERPRINTS.read_text())["open-poet"]


def test_a_run_killed_before_its_first_checkpoint_starts_again(seed_3_runs, tmp_path, tiny_config):
    (whole, _), early = seed_3_runs("open-generalist"), tmp_path / "early"
    assert run_poet("run", "open-generalist", "--out", str(early), "--config", str(tiny_config), "--local",
                    "--no-progress", "--seed", "3").returncode == 0
    # As if killed after run.json and some rows, before checkpoint.npz existed.
    (early / "checkpoint.npz").unlink()
    with open(early / "metrics.csv", "a") as stream:
        stream.write("99,0,0,0,0,0,0,0,0,,,0,1,1,0,0,,\n")
    resumed = run_poet("run", "open-generalist", "--out", str(early), "--local", "--no-progress", "--resume")
    assert resumed.returncode == 0, resumed.stderr
    assert run_outcome(early) == run_outcome(whole)


def test_a_run_is_not_resumed_on_another_test_set(tmp_path, tiny_config):
    out = tmp_path / "run"
    assert run_poet("run", "open-generalist", "--out", str(out), "--config", str(tiny_config), "--local",
                    "--no-progress").returncode == 0
    stored = json.loads((out / "run.json").read_text())
    assert [t["name"] for t in stored["test_set"]][:2] == ["steps", "stairs"]
    stored["test_set"][0]["encoding"][3] = 0.5  # as if scored on version 1's steps terrain
    (out / "run.json").write_text(json.dumps(stored))
    before = {path.name: path.read_bytes() for path in out.iterdir() if path.is_file()}
    result = run_poet("run", "open-generalist", "--out", str(out), "--local", "--no-progress", "--resume")
    lines = [line for line in result.stderr.splitlines() if line.startswith("poet:")]
    assert result.returncode == 2 and len(lines) == 1 and "another test set" in lines[0], result.stderr
    assert {path.name: path.read_bytes() for path in out.iterdir() if path.is_file()} == before


def test_a_run_selects_the_energy_reward_from_its_config(tmp_path):
    outs = {}
    for reward in ("thesis", "energy"):
        config = tmp_path / f"{reward}.json"
        config.write_text(json.dumps({**TINY, "reward": reward}))
        outs[reward] = tmp_path / reward
        result = run_poet("run", "open-generalist", "--out", str(outs[reward]), "--config", str(config), "--local",
                          "--no-progress")
        assert result.returncode == 0, result.stderr
        assert json.loads((outs[reward] / "run.json").read_text())["config"]["reward"] == reward
    first = {reward: [row for row in rows(out / "test.csv") if row["iteration"] == "0"] for reward, out in outs.items()}
    # The same policy in the same episodes walks the same; only what it is paid differs.
    assert [r["distance_m"] for r in first["thesis"]] == [r["distance_m"] for r in first["energy"]]
    assert [r["reward"] for r in first["thesis"]] != [r["reward"] for r in first["energy"]]
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"reward": "speed"}))
    result = run_poet("run", "open-generalist", "--out", str(tmp_path / "bad"), "--config", str(bad), "--local")
    assert result.returncode == 2 and "reward" in result.stderr and not (tmp_path / "bad").exists()


@pytest.mark.slow
def test_the_open_generalist_steps_sequentially_by_default_and_batched_on_request(tmp_path, tiny_config):
    outcomes = {}
    for step in ("sequential", "batched"):
        config = tmp_path / f"{step}.json"
        config.write_text(json.dumps({**TINY, "generalist_step": step}))
        out = tmp_path / step
        assert run_poet("run", "open-generalist", "--out", str(out), "--config", str(config), "--local",
                        "--no-progress").returncode == 0
        outcomes[step] = run_outcome(out)
    default = tmp_path / "default"
    assert run_poet("run", "open-generalist", "--out", str(default), "--config", str(tiny_config), "--local",
                    "--no-progress").returncode == 0
    assert run_outcome(default) == outcomes["sequential"] != outcomes["batched"]


def test_transfer_episodes_default_to_eval_episodes_and_more_cost_more(tmp_path):
    outcomes, transfer_steps = {}, {}
    for name, episodes in (("default", None), ("same", 1), ("more", 3)):
        config = tmp_path / f"{name}.json"
        config.write_text(json.dumps({**TINY, **({} if episodes is None else {"transfer_episodes": episodes})}))
        out = tmp_path / name
        result = run_poet("run", "close-poet", "--out", str(out), "--config", str(config), "--local", "--no-progress")
        assert result.returncode == 0, result.stderr
        outcomes[name] = run_outcome(out)
        transfer_steps[name] = sum(int(row["steps_transfer"]) for row in rows(out / "metrics.csv"))
    # 0 (the default) means eval_episodes (1 here): the same run, step for step.
    assert outcomes["default"]["metrics"] == outcomes["same"]["metrics"]
    assert outcomes["default"]["agents"] == outcomes["same"]["agents"]
    assert transfer_steps["more"] > transfer_steps["default"] > 0


@pytest.mark.parametrize("episode_seeds", ["shared", "per_terrain_seed"])
def test_the_test_episode_seeds_on_plain_stairs(tmp_path, episode_seeds):
    config = tmp_path / "config.json"
    config.write_text(json.dumps({**TINY, "budget_env_steps": 200, "test_terrain_seeds": 2,
                                  "test_episode_seeds": episode_seeds}))
    out = tmp_path / "run"
    result = run_poet("run", "open-generalist", "--out", str(out), "--config", str(config), "--local", "--no-progress")
    assert result.returncode == 0, result.stderr
    test = rows(out / "test.csv")
    first = [r for r in test if r["iteration"] == "0"]
    by_seed = {}
    for row in first:  # plain stairs (the tiny test set's): one height map on every terrain seed
        if row["terrain"] == "stairs" and row["test_set"] == "handmade":
            by_seed.setdefault(row["terrain"], []).append((row["reward"], row["distance_m"]))
    copies = [outcomes[0] == outcomes[1] for outcomes in by_seed.values()]
    assert len(copies) == 1 and len(by_seed["stairs"]) == 2  # the stairs on two terrain seeds
    # Shared episode seeds run each stairs episode twice; per-terrain-seed ones run distinct episodes.
    assert all(copies) if episode_seeds == "shared" else not any(copies)


def test_a_resume_drops_the_budget_test_written_after_its_checkpoint(tmp_path):
    from types import SimpleNamespace

    from poet.curricula.engine.loop import METRICS_COLUMNS, CurriculumRun
    from poet.records.scores import TEST_COLUMNS

    # The checkpoint is at iteration 3; iteration 4 crossed the budget and had written the budget test of
    # iteration 3 (at_budget 1) and its own rows when it was killed: both go, iteration 3's own test stays.
    def row(iteration, at_budget):
        return [iteration, 100 * iteration, "g", "t", 1, 0, 1.0, 0.1, 0, 0.0, "handmade", at_budget]
    with open(tmp_path / "test.csv", "w", newline="") as stream:
        csv.writer(stream).writerows([TEST_COLUMNS, row(0, 0), row(3, 0), row(3, 1), row(4, 0)])
    with open(tmp_path / "metrics.csv", "w", newline="") as stream:
        csv.writer(stream).writerows([METRICS_COLUMNS] + [[i] + [0] * (len(METRICS_COLUMNS) - 1) for i in range(4)])
    CurriculumRun._truncate(SimpleNamespace(out=tmp_path, log_names=[]), 3)
    assert [(r["iteration"], r["at_budget"]) for r in rows(tmp_path / "test.csv")] == [("0", "0"), ("3", "0")]
    assert [r["iteration"] for r in rows(tmp_path / "metrics.csv")] == ["0", "1", "2"]
    # A finished run's checkpoint (iteration 4) keeps the budget test of iteration 3.
    with open(tmp_path / "test.csv", "w", newline="") as stream:
        csv.writer(stream).writerows([TEST_COLUMNS, row(3, 0), row(3, 1), row(4, 0)])
    CurriculumRun._truncate(SimpleNamespace(out=tmp_path, log_names=[]), 4)
    assert [(r["iteration"], r["at_budget"]) for r in rows(tmp_path / "test.csv")] == [("3", "0"), ("3", "1"), ("4", "0")]


@pytest.mark.slow
@pytest.mark.parametrize("variant", sorted(VARIANTS))
def test_a_variant_runs_and_a_killed_run_resumes_to_the_same_run(tmp_path, variant):
    algorithm, section = VARIANTS[variant]
    config = tmp_path / "variant.json"
    config.write_text(json.dumps({**TINY, **section}))
    whole, killed = tmp_path / "whole", tmp_path / "killed"
    done = run_poet("run", algorithm, "--out", str(whole), "--config", str(config), "--local", "--no-progress")
    assert done.returncode == 0, done.stderr
    command = [sys.executable, "-m", "poet", "run", algorithm, "--out", str(killed), "--config", str(config),
               "--local", "--no-progress"]
    kill_after_two_iterations(command, killed)
    resumed = run_poet("run", algorithm, "--out", str(killed), "--local", "--no-progress", "--resume")
    assert resumed.returncode == 0, resumed.stderr
    assert run_outcome(killed) == run_outcome(whole)
    if algorithm == "random":  # every terrain it trained on lies in the region
        from poet.curricula.parts.sources import load_region

        if "region" in section.get("random", {}):
            region = load_region("hard")
            archive = rows(whole / "archive.csv")
            assert archive and all(region.contains([float(row[name]) for name in ENCODING_NAMES]) for row in archive)
    if "hidden_size" in section:  # the shipped policy's 8 units grown to 16, and trained so
        from policies import load_policy

        params, _, metadata = load_policy(whole / "agents" / "generalist.npz")
        assert params.size == 11056 and metadata["layout"][1] == ["gru_hidden", [48, 16]]
    if "foot_contacts" in section:  # the shipped policy given the four contact inputs, and trained on them
        from policies import load_policy

        params, stats, metadata = load_policy(whole / "agents" / "generalist.npz")
        assert metadata["observation_version"] == "a1-pmtg-obs-v3-contacts" and stats.size == 47
        assert json.loads((whole / "run.json").read_text())["observation_version"] == "a1-pmtg-obs-v3-contacts"
        assert (stats.mean[43:] != 0.5).all()  # moved from the trot's prior: the contacts it saw were counted
        from policies.network import unflatten

        mlp_0 = unflatten(params, 47)["mlp_0"]
        assert (mlp_0[:, 8 + 43:] != 0.0).any()  # ARS moved the contacts' weights
        final = run_poet("final-test", str(whole), "--terrain-seeds", "1", "--broad-terrain-seeds", "1",
                         "--hard-terrain-seeds", "0", "--episodes", "1", "--local")
        assert final.returncode == 0, final.stderr
        # The final test reads the agents from their files and gets the budget test's episodes again: the
        # files' layout, not a setting, gave the policy its contacts.
        again = {(r["test_set"], r["terrain"], r["terrain_seed"], r["episode"]): r["distance_m"]
                 for r in rows(whole / "final_test.csv")}
        budget = [r for r in rows(whole / "test.csv") if r["iteration"] == rows(whole / "final_test.csv")[0]["iteration"]]
        assert budget and all(again[r["test_set"], r["terrain"], r["terrain_seed"], r["episode"]] == r["distance_m"]
                              for r in budget)
    if "stance_widening" in section:  # the agents say their stance, and every later episode of them stands so
        from poet.commands.evaluate import evaluate_policy_file
        from policies import load_policy, save_policy

        agent = whole / "agents" / "generalist.npz"
        params, stats, metadata = load_policy(agent)
        assert metadata["stance_widening"] == 0.02
        assert json.loads((whole / "run.json").read_text())["config"]["stance_widening"] == 0.02
        save_policy(tmp_path / "as_if_narrow.npz", params, stats, {})  # the same weights, the default stance
        terrain = [{"name": "rough", "encoding": [0.5, 0.5, 0.3, 0.4, 0.4, 0.5, 0.2, 0.5], "seed": 0}]
        wide, narrow = (evaluate_policy_file(path, terrain, episodes=2)["episodes"]
                        for path in (agent, tmp_path / "as_if_narrow.npz"))
        assert [e["distance_m"] for e in wide] != [e["distance_m"] for e in narrow]  # evaluate read the stance


def test_an_init_policy_that_reads_foot_contacts_needs_the_setting_and_is_refused_without_it(tmp_path):
    from policies import PRETRAINED_FLAT, load_policy, save_policy
    from policies.network import add_foot_contacts

    params, stats, _ = load_policy(PRETRAINED_FLAT)
    save_policy(tmp_path / "contacts.npz", *add_foot_contacts(params, stats), {})
    out = tmp_path / "out"
    result = run_poet("run", "random", "--init", str(tmp_path / "contacts.npz"), "--out", str(out), "--local")
    lines = [line for line in result.stderr.splitlines() if line.startswith("poet:")]
    assert result.returncode == 2 and len(lines) == 1 and "set foot_contacts to true" in lines[0], result.stderr
    assert not out.exists()


def test_bad_regions_and_sfl_options_are_one_line_and_write_nothing(tmp_path):
    regions = {"outside": {"low": [0.0] * 8, "high": [1.5] + [1.0] * 7}, "crossed": {"low": [0.6] * 8, "high": [0.5] * 8},
               "empty": {"low": [], "high": []}}
    cases = []
    for name, region in regions.items():
        (tmp_path / f"{name}.json").write_text(json.dumps(region))
        cases.append(("random", {"random": {"region": str(tmp_path / f"{name}.json")}},
                      {"outside": "outside [0, 1]^8", "crossed": "lower bound is above", "empty": "is empty"}[name]))
    cases += [("sfl", {"sfl": {"score_from": "rollouts", "keep": 9, "candidates": 4}}, "cannot exceed the candidates"),
              ("sfl", {"sfl": {"buffer_probability": 2.0}}, "buffer_probability must be in [0, 1]"),
              ("random", {"random": {"region": "nowhere"}}, "does not exist"),
              ("random", {"hidden_size": 4}, "can grow from its 8 units up to 64, not to 4"),
              ("random", {"hidden_size": 65}, "hidden_size must be 0 (the init policy's) or 1 to 64"),
              ("random", {"foot_contacts": 1}, "foot_contacts")]
    out = tmp_path / "out"
    for index, (algorithm, section, message) in enumerate(cases):
        config = tmp_path / f"config_{index}.json"
        config.write_text(json.dumps(section))
        result = run_poet("run", algorithm, "--out", str(out), "--config", str(config), "--local")
        lines = [line for line in result.stderr.splitlines() if line.startswith("poet:")]
        assert result.returncode == 2 and len(lines) == 1 and message in lines[0], (section, result.stderr)
        assert not out.exists()
