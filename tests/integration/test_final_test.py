"""poet.commands.final_tests and ``poet final-test``: a tiny run's agents at its budget scored again on more episodes."""

import csv
import json

import pytest

from tests.helpers import rows, run_poet, run_tiny


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    return run_tiny(tmp_path_factory.mktemp("final"), "random", "--seed", "4")


def test_the_final_test_extends_the_budget_test_with_the_same_episodes(tiny_run):
    result = run_poet("final-test", str(tiny_run), "--terrain-seeds", "3", "--broad-terrain-seeds", "2",
                      "--hard-terrain-seeds", "0", "--episodes", "1", "--local")
    assert result.returncode == 0, result.stderr
    assert "scored" in result.stdout and "poet compare" in result.stdout
    final = rows(tiny_run / "final_test.csv")
    info = json.loads((tiny_run / "run.json").read_text())
    handmade, broad = len(info["test_set"]), len(info["broad_test_set"])
    assert len(final) == 3 * handmade + 2 * broad  # one agent, 1 episode per terrain seed
    assert {(r["test_set"], r["terrain"], r["terrain_seed"]) for r in final} == (
        {("handmade", t["name"], str(t["seed"] + k)) for t in info["test_set"] for k in range(3)}
        | {("broad", t["name"], str(t["seed"] + k)) for t in info["broad_test_set"] for k in range(2)})
    # Same agents, same run seed, same episode seeds: the budget test's episodes come out again, unchanged.
    budget = [r for r in rows(tiny_run / "test.csv") if r["iteration"] == final[0]["iteration"]]
    assert budget and {r["env_steps"] for r in final} == {budget[0]["env_steps"]}
    key = ("test_set", "terrain", "terrain_seed", "episode")
    again = {tuple(r[k] for k in key): r["distance_m"] for r in final}
    assert all(again[tuple(r[k] for k in key)] == r["distance_m"] for r in budget)
    # A second call with the same settings leaves the file alone.
    before = (tiny_run / "final_test.csv").read_bytes()
    result = run_poet("final-test", str(tiny_run), "--terrain-seeds", "3", "--broad-terrain-seeds", "2",
                      "--hard-terrain-seeds", "0", "--episodes", "1", "--local")
    assert result.returncode == 0 and "already scored" in result.stdout
    # Other settings: one line, exit 2, the file unchanged.
    result = run_poet("final-test", str(tiny_run), "--terrain-seeds", "4", "--episodes", "1", "--local")
    assert result.returncode == 2 and len(result.stderr.strip().splitlines()) == 1
    assert "delete it" in result.stderr and (tiny_run / "final_test.csv").read_bytes() == before
    # poet compare --final reads it: the IQM over the hand-made terrains' final-test means.
    table = tiny_run.parent / "final.csv"
    result = run_poet("compare", str(tiny_run), "--final", "--test-set", "handmade", "--reps", "200",
                      "--csv", str(table))
    assert result.returncode == 0, result.stderr
    assert "the agents at the budget, by final_test.csv" in result.stdout  # not "each run's last test"
    from scipy.stats import trim_mean

    means = {}
    for r in final:
        if r["test_set"] == "handmade":
            means.setdefault(r["terrain"], []).append(float(r["distance_m"]))
    expected = trim_mean([sum(v) / len(v) for v in means.values()], 0.25)
    assert float(rows(table)[0]["iqm"]) == pytest.approx(expected, abs=1e-9)


def test_a_final_test_without_the_hard_set_is_extended_by_it(tmp_path, tiny_run):
    from terrains.test_set import named_test_set

    run = tmp_path / "run"
    run.mkdir()
    for item in tiny_run.iterdir():  # a copy, so that the other tests see the tiny run as it was
        if item.is_file() and item.name != "final_test.csv":
            (run / item.name).write_bytes(item.read_bytes())
    (run / "agents_at_budget").mkdir()
    for item in (tiny_run / "agents_at_budget").iterdir():
        (run / "agents_at_budget" / item.name).write_bytes(item.read_bytes())
    common = ("--terrain-seeds", "1", "--broad-terrain-seeds", "1", "--episodes", "1", "--local")
    assert run_poet("final-test", str(run), *common, "--hard-terrain-seeds", "0").returncode == 0
    before = rows(run / "final_test.csv")
    assert {r["test_set"] for r in before} == {"handmade", "broad"}
    # Without --final the hard set is nowhere: the runs are not tested on it while they train.
    result = run_poet("compare", str(run), "--test-set", "hard", "--reps", "50")
    assert result.returncode == 2 and "--final" in result.stderr
    result = run_poet("final-test", str(run), *common, "--hard-terrain-seeds", "2")
    assert result.returncode == 0, result.stderr
    assert "extended by the hard set" in result.stdout
    after = rows(run / "final_test.csv")
    assert after[: len(before)] == before  # the rows already there, unchanged
    hard = named_test_set("hard")
    assert {(r["test_set"], r["terrain"], r["terrain_seed"]) for r in after[len(before):]} == {
        ("hard", t["name"], str(t["seed"] + k)) for t in hard for k in range(2)}
    assert {r["env_steps"] for r in after} == {before[0]["env_steps"]}
    result = run_poet("compare", str(run), "--final", "--reps", "50")  # every set the runs share, hard too
    assert result.returncode == 0, result.stderr
    assert "hard test set" in result.stdout and f"{len(hard)} terrains" in result.stdout
    # Only a missing hard set is added: other settings still ask for the file to be deleted.
    result = run_poet("final-test", str(run), *common[:3], "2", *common[4:], "--hard-terrain-seeds", "2")
    assert result.returncode == 2 and "delete it" in result.stderr


def test_runs_that_cannot_be_scored_are_refused_in_one_line(tmp_path, tiny_run):
    # No agents at the budget: not run yet.
    young = tmp_path / "young"
    young.mkdir()
    (young / "run.json").write_text((tiny_run / "run.json").read_text())
    for name in ("test.csv", "metrics.csv"):
        (young / name).write_text((tiny_run / name).read_text())
    result = run_poet("final-test", str(young), "--local")
    assert result.returncode == 2 and "nothing to score" in result.stderr
    assert not (young / "final_test.csv").exists()
    # A corrupt agent file.
    (young / "agents_at_budget").mkdir()
    (young / "agents_at_budget" / "generalist.npz").write_bytes(b"not a zip")
    result = run_poet("final-test", str(young), "--local")
    assert result.returncode == 2 and len(result.stderr.strip().splitlines()) == 1
    assert "not a readable" in result.stderr and not (young / "final_test.csv").exists()
    # Bad settings.
    result = run_poet("final-test", str(tiny_run), "--episodes", "0", "--local")
    assert result.returncode == 2 and "episodes must be at least 1" in result.stderr
    result = run_poet("final-test", str(tiny_run), "--hard-terrain-seeds", "-1", "--local")
    assert result.returncode == 2 and "hard-seeds must be at least 0" in result.stderr
    # compare --final on runs whose final tests differ (1 and 2 episodes per terrain seed), and on a run
    # without one.
    test = rows(tiny_run / "test.csv")
    at_budget = {r["iteration"] for r in test if r["at_budget"] == "1"}
    budget_rows = [r for r in test if r["iteration"] in at_budget]
    for name, episodes in (("one", 1), ("two", 2)):
        (tmp_path / name).mkdir()
        for file in ("run.json", "test.csv", "metrics.csv"):
            (tmp_path / name / file).write_text((tiny_run / file).read_text())
        with open(tmp_path / name / "final_test.csv", "w", newline="") as stream:
            writer = csv.DictWriter(stream, fieldnames=list(budget_rows[0]))
            writer.writeheader()
            writer.writerows({**r, "episode": e} for r in budget_rows for e in range(episodes))
    result = run_poet("compare", str(tmp_path / "one"), str(tmp_path / "two"), "--final")
    assert result.returncode == 2 and "different settings" in result.stderr
    # compare --final on a run without a final test.
    result = run_poet("compare", str(young), "--final")
    assert result.returncode == 2 and "poet final-test" in result.stderr


def test_the_settings_are_read_back_off_the_file(tmp_path):
    from poet.commands.final_tests import FinalTestSettings, taken_settings

    path = tmp_path / "final_test.csv"
    assert taken_settings(path) is None
    with open(path, "w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(["iteration", "env_steps", "agent", "terrain", "terrain_seed", "episode", "reward",
                         "distance_m", "fell", "final_heading_deg", "test_set", "at_budget"])
        for terrain, seeds, test_set in (("a", (1, 2, 3), "handmade"), ("b", (5, 6, 7), "handmade"),
                                         ("c", (9,), "broad")):
            for seed in seeds:
                for episode in range(2):
                    writer.writerow([3, 100, "g", terrain, seed, episode, 1.0, 1.0, 0, 0.0, test_set, 1])
    assert taken_settings(path) == FinalTestSettings(handmade_seeds=3, broad_seeds=1, episodes=2, hard_seeds=0)
    path.write_text("garbage\n\x00")
    with pytest.raises(ValueError, match="delete it"):
        taken_settings(path)
