"""poet.analysis.comparisons and ``poet compare``: exact numbers on run directories written by hand."""

import csv
import json
import re

import numpy as np
import pytest
from scipy.stats import trim_mean

from poet.analysis.comparisons import CompareError, compare, improvement, interval_estimates, load_comparison
from poet.analysis.statistics import probability_of_improvement
from tests.helpers import run_poet

TERRAINS = [{"name": "t1", "encoding": [0.0] * 8, "seed": 1}, {"name": "t2", "encoding": [0.1] * 8, "seed": 2}]
INIT = {"path": "policies/pretrained/a1_flat.npz", "metadata": {"kind": "snapshot", "iteration": 25}}


def write_run(path, *, algorithm, seed, tests, budget=100, init=None, test_set=None, budget_name="tiny"):
    """A finished run directory: ``tests`` maps env steps to {terrain: [(distance, fell), ...]} (one agent)."""
    from poet.records.budget import Budget

    path.mkdir(parents=True)
    (path / "run.json").write_text(json.dumps({
        "algorithm": algorithm, "seed": seed, "budget": budget_name, "config": {"budget_env_steps": budget},
        "init_policy": init or INIT, "test_set": test_set or TERRAINS, "broad_test_set": []}))
    with open(path / "test.csv", "w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(["iteration", "env_steps", "agent", "terrain", "terrain_seed", "episode", "reward",
                         "distance_m", "fell", "final_heading_deg", "test_set", "at_budget"])
        for iteration, (steps, terrains) in enumerate(sorted(tests.items())):
            for terrain, outcomes in terrains.items():
                for episode, (distance, fell) in enumerate(outcomes):
                    writer.writerow([iteration, steps, "g", terrain, 1, episode, 10 * distance, distance, int(fell), 0,
                                     "handmade", 0])
    with open(path / "metrics.csv", "w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(["iteration", "wall_time_s", "env_steps"])
        for iteration, steps in enumerate(sorted(tests)[1:]):
            writer.writerow([iteration, 10.0 * (iteration + 1), steps])
    spent = Budget(budget)
    spent.add("optimisation", budget)
    np.savez(path / "checkpoint.npz", state=np.array(json.dumps({"budget": spent.to_json()})))
    return path


# Per algorithm, per seed, the (t1, t2) distances of the test at 100 steps (no falls); the test at 0 steps is 0.5.
SCORES = {"good": [(2.0, 1.6), (1.8, 1.4), (1.9, 1.5)],
          "random": [(1.0, 0.6), (0.8, 0.4), (0.9, 0.5)]}


@pytest.fixture
def sweep(tmp_path):
    for algorithm, seeds in SCORES.items():
        for seed, (t1, t2) in enumerate(seeds):
            write_run(tmp_path / algorithm / f"seed_{seed}", algorithm=algorithm, seed=seed, tests={
                0: {"t1": [(0.5, 0)], "t2": [(0.5, 0)]}, 100: {"t1": [(t1, 0)], "t2": [(t2, 0)]}})
    return tmp_path


def test_the_iqm_is_the_mean_of_the_middle_half_of_the_run_x_terrain_scores(sweep):
    runs, at_steps = load_comparison([sweep / "good", sweep / "random"])
    assert at_steps == 100  # the smallest budget
    table, matrices, terrains = compare(runs, metric="distance", test_set="handmade", at_steps=at_steps, reps=2000)
    assert terrains == ["t1", "t2"]
    np.testing.assert_allclose(matrices["good"], np.array(SCORES["good"]))
    good = table.set_index("algorithm").loc["good"]
    # Six scores 1.4 1.5 1.6 1.8 1.9 2.0: a quarter of six is 1.5, so trim_mean drops one at each end.
    assert good["iqm"] == pytest.approx((1.5 + 1.6 + 1.8 + 1.9) / 4)
    assert good["iqm"] == pytest.approx(trim_mean(np.array(SCORES["good"]).ravel(), 0.25))
    assert good["mean"] == pytest.approx(np.mean(SCORES["good"]))
    assert good["iqm_low"] < good["iqm"] < good["iqm_high"]
    # Resampling runs within a terrain never leaves t1 in [1.8, 2.0] and t2 in [1.4, 1.6].
    assert good["iqm_low"] >= 1.4 and good["iqm_high"] <= 2.0


def test_the_probability_of_improvement_is_one_for_a_dominant_algorithm_and_a_half_for_a_copy(sweep, tmp_path):
    runs, at_steps = load_comparison([sweep / "good", sweep / "random"])
    table, _, _ = compare(runs, metric="distance", test_set="handmade", at_steps=at_steps, reps=500)
    good = table.set_index("algorithm").loc["good"]
    assert good["reference"] == "random"
    assert (good["improvement"], good["improvement_low"], good["improvement_high"]) == (1.0, 1.0, 1.0)
    assert np.isnan(table.set_index("algorithm").loc["random", "improvement"])
    matrices = {"a": np.array(SCORES["random"]), "copy": np.array(SCORES["random"])}
    point, low, high = improvement(matrices, "a", reps=500)["copy"]
    assert point == 0.5 and low < 0.5 < high
    # Lower is better for falls: the algorithm that falls less improves on the one that falls more.
    falls = {"steady": np.array([[0.0, 0.0], [0.0, 0.5]]), "clumsy": np.array([[1.0, 0.75], [1.0, 1.0]])}
    assert improvement(falls, "clumsy", higher_is_better=False, reps=200)["steady"][0] == 1.0


def test_the_vectorised_probability_of_improvement_is_rlaibles():
    from rliable import metrics

    rng = np.random.default_rng(3)
    for _ in range(20):
        x, y = rng.integers(0, 4, (3, 5)).astype(float), rng.integers(0, 4, (4, 5)).astype(float)
        assert probability_of_improvement(x, y) == pytest.approx(metrics.probability_of_improvement(x, y))


def test_the_iqm_per_point_is_rliables_at_each_point():
    from rliable import metrics

    from poet.analysis.statistics import iqm_per_point

    scores = np.random.default_rng(5).random((3, 7, 11))
    np.testing.assert_allclose(iqm_per_point(scores), [metrics.aggregate_iqm(scores[..., p]) for p in range(11)])


def test_intervals_are_seeded():
    scores = {"a": np.random.default_rng(0).random((3, 6))}
    assert interval_estimates(scores, reps=300, seed=4) == interval_estimates(scores, reps=300, seed=4)
    assert interval_estimates(scores, reps=300, seed=4) != interval_estimates(scores, reps=300, seed=5)


def test_each_run_is_scored_by_its_last_test_at_or_before_the_steps(sweep):
    runs, _ = load_comparison([sweep / "good", sweep / "random"])
    table, matrices, _ = compare(runs, metric="distance", test_set="handmade", at_steps=99, reps=200)
    assert set(table["env_steps_max"]) == {0} and (matrices["good"] == 0.5).all()
    assert table.set_index("algorithm").loc["good", "improvement"] == 0.5


def test_success_counts_episodes_that_stand_and_walk_the_distance(tmp_path):
    from poet.records.scores import SUCCESS_DISTANCE_M

    d = SUCCESS_DISTANCE_M
    write_run(tmp_path / "a" / "seed_0", algorithm="a", seed=0, tests={
        0: {"t1": [(d + 0.5, 0), (d + 0.5, 1)], "t2": [(d - 0.01, 0), (d, 0)]}})
    runs, _ = load_comparison([tmp_path / "a"], at_steps=50)
    _, matrices, _ = compare(runs, metric="success", test_set="handmade", at_steps=50, reps=100)
    np.testing.assert_allclose(matrices["a"], [[0.5, 0.5]])  # a fall fails; exactly the distance succeeds


def test_poet_compare_prints_writes_and_repeats_itself(sweep, tmp_path):
    args = ["compare", str(sweep / "good"), str(sweep / "random"), "--reps", "500"]
    first = run_poet(*args, "--csv", str(tmp_path / "a.csv"), "--out", str(tmp_path / "cmp.png"))
    assert first.returncode == 0, first.stderr
    assert "at 100 charged env steps" in first.stdout
    assert "P(better) 1.00 [1.00, 1.00]" in first.stdout and "(reference)" in first.stdout
    assert (tmp_path / "cmp.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (tmp_path / "cmp_profile.png").stat().st_size > 10_000
    second = run_poet(*args, "--csv", str(tmp_path / "b.csv"))
    assert second.returncode == 0, second.stderr
    assert (tmp_path / "a.csv").read_text() == (tmp_path / "b.csv").read_text()
    with open(tmp_path / "a.csv", newline="") as stream:
        rows = {row["algorithm"]: row for row in csv.DictReader(stream)}
    assert float(rows["good"]["iqm"]) == pytest.approx(1.7) and rows["good"]["test_set"] == "handmade"


def test_runs_that_cannot_be_compared_are_refused_in_one_line(sweep, tmp_path):
    other_set = [dict(TERRAINS[0], seed=9), TERRAINS[1]]
    write_run(tmp_path / "odd_set", algorithm="odd", seed=0, test_set=other_set,
              tests={0: {"t1": [(1.0, 0)], "t2": [(1.0, 0)]}, 100: {"t1": [(1.0, 0)], "t2": [(1.0, 0)]}})
    write_run(tmp_path / "odd_init", algorithm="odd", seed=0, init={"path": "x.npz", "metadata": {"kind": "other"}},
              tests={0: {"t1": [(1.0, 0)], "t2": [(1.0, 0)]}, 100: {"t1": [(1.0, 0)], "t2": [(1.0, 0)]}})
    good = str(sweep / "good")
    for args, message in [
        ([good, str(tmp_path / "odd_set")], "different handmade test sets"),
        ([good, str(tmp_path / "odd_init")], "different init policies"),
        ([good, "--at-steps", "150"], "does not reach --at-steps 150"),
        ([good, "--metric", "speed"], "argument --metric: invalid choice: 'speed'"),
        ([good, "--reference", "nobody"], "unknown reference"),
    ]:
        result = run_poet("compare", *args, "--reps", "100", "--csv", str(tmp_path / "x.csv"))
        lines = [line for line in result.stderr.splitlines() if line.startswith("poet:")]
        assert result.returncode == 2 and len(lines) == 1 and message in lines[0], (args, result.stderr)
    assert not (tmp_path / "x.csv").exists()
    # Asked for: one init against another, each labelled by its init file.
    across = run_poet("compare", good, str(tmp_path / "odd_init"), "--across-inits", "--reps", "100",
                      "--reference", "odd from x.npz")
    assert across.returncode == 0, across.stderr
    assert "good from a1_flat.npz" in across.stdout and "(reference)" in across.stdout
    with pytest.raises(CompareError, match="no test on the broad test set"):
        runs, _ = load_comparison([sweep / "good"])
        compare(runs, metric="distance", test_set="broad", at_steps=100)


def test_final_agents_of_two_budgets_compare_each_at_its_own_budget(tmp_path):
    for name, budget, distance in (("small", 100, 1.0), ("large", 400, 2.0)):
        run = write_run(tmp_path / name / "seed_0", algorithm="good", seed=0, budget=budget, budget_name=name,
                        tests={0: {"t1": [(0.5, 0)], "t2": [(0.5, 0)]},
                               budget: {"t1": [(distance, 0)], "t2": [(distance, 0)]}})
        with open(run / "test.csv", newline="") as stream:  # the test at the budget as its final test
            rows = [r for r in csv.DictReader(stream) if int(r["env_steps"]) == budget]
        with open(run / "final_test.csv", "w", newline="") as stream:
            writer = csv.DictWriter(stream, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows({**r, "at_budget": 1, "test_set": test_set} for test_set in ("handmade", "broad")
                             for r in rows)  # a final test holds both sets
    # The runs named one by one: labelled by the budget they differ in (as folders, by the folders' names).
    dirs = [str(tmp_path / "small" / "seed_0"), str(tmp_path / "large" / "seed_0")]
    result = run_poet("compare", *dirs, "--final", "--test-set", "handmade", "--reps", "100",
                      "--csv", str(tmp_path / "budgets.csv"))
    assert result.returncode == 0, result.stderr
    assert "at each run's budget" in result.stdout
    with open(tmp_path / "budgets.csv", newline="") as stream:
        table = {row["algorithm"]: row for row in csv.DictReader(stream)}
    small = next(row for label, row in table.items() if "budget=small" in label)
    large = next(row for label, row in table.items() if "budget=large" in label)
    assert (float(small["iqm"]), int(small["env_steps_max"])) == (1.0, 100)
    assert (float(large["iqm"]), int(large["env_steps_max"])) == (2.0, 400)
    folders = run_poet("compare", str(tmp_path / "small"), str(tmp_path / "large"), "--final", "--test-set",
                       "handmade", "--reps", "100")
    assert folders.returncode == 0 and re.search(r"^\s+small\s+1 run", folders.stdout, re.M), folders.stdout
    # Held to one point of env steps, the smaller budget does not reach it: refused, as without --final.
    result = run_poet("compare", *dirs, "--final", "--test-set", "handmade", "--at-steps", "400", "--reps", "100")
    assert result.returncode == 2 and "does not reach --at-steps 400" in result.stderr


def test_types_keep_the_terrains_made_of_those_types_alone(tmp_path):
    mixed = [{"name": "s", "encoding": [0, 0, 0.5, 0.5, 0, 0, 0, 0], "seed": 1},
             {"name": "st", "encoding": [0, 0, 0, 0, 0, 0, 0.5, 0.5], "seed": 2},
             {"name": "both", "encoding": [0, 0, 0.3, 0.5, 0, 0, 0.3, 0.5], "seed": 3},
             {"name": "h", "encoding": [0, 0, 0, 0, 0.5, 0.5, 0, 0], "seed": 4},
             {"name": "h_s", "encoding": [0, 0, 0.5, 0.5, 0.5, 0.5, 0, 0], "seed": 5}]
    # "a" beats "random" on the steps and stairs terrains and loses on those with hills, in every run pair.
    for algorithm, win in (("a", 2.0), ("random", 1.0)):
        for seed in range(2):
            tests = {name: [(win + 0.1 * seed if name in ("s", "st", "both") else 3.0 - win + 0.1 * seed, 0)]
                     for name in ("s", "st", "both", "h", "h_s")}
            write_run(tmp_path / algorithm / f"seed_{seed}", algorithm=algorithm, seed=seed, test_set=mixed,
                      tests={0: tests, 100: tests})
    runs, at_steps = load_comparison([tmp_path / "a", tmp_path / "random"])
    table, matrices, terrains = compare(runs, metric="distance", test_set="handmade", at_steps=at_steps,
                                        types=("steps", "stairs"), reps=100, improvement_reps=100)
    assert terrains == ["both", "s", "st"] and table["types"].iloc[0] == "steps+stairs"
    assert table.set_index("algorithm").loc["a", "improvement"] == 1.0
    table, _, terrains = compare(runs, metric="distance", test_set="handmade", at_steps=at_steps, reps=100,
                                 improvement_reps=100)
    # Over all five: 3 terrains won in every pair, 2 lost; seeds 0.1 apart tie nowhere.
    assert len(terrains) == 5 and table.set_index("algorithm").loc["a", "improvement"] == pytest.approx(3 / 5)
    with pytest.raises(CompareError, match="unknown terrain type"):
        compare(runs, metric="distance", test_set="handmade", at_steps=at_steps, types=("lava",))
    result = run_poet("compare", str(tmp_path / "a"), str(tmp_path / "random"), "--types", "mountains",
                      "--reps", "100")
    assert result.returncode == 2 and "made of mountains alone" in result.stderr
    result = run_poet("compare", str(tmp_path / "a"), str(tmp_path / "random"), "--types", "steps,stairs",
                      "--reps", "100")
    assert result.returncode == 0 and "3 terrains of steps+stairs alone" in result.stdout
    # Where it wins and loses: each terrain alone.
    result = run_poet("compare", str(tmp_path / "a"), str(tmp_path / "random"), "--per-terrain", "--reps", "100",
                      "--csv", str(tmp_path / "t.csv"))
    assert result.returncode == 0, result.stderr
    place = {(row["terrain"], row["algorithm"]): row for row in csv.DictReader(open(tmp_path / "t_per_terrain.csv"))}
    assert len(place) == 10 and place[("h", "random")]["improvement"] == ""
    assert float(place[("s", "a")]["improvement"]) == 1.0 and float(place[("h_s", "a")]["improvement"]) == 0.0
    assert float(place[("h", "a")]["mean"]) == pytest.approx(1.05) and float(place[("s", "a")]["mean"]) == pytest.approx(2.05)


def test_one_run_per_algorithm_prints_points_not_intervals(sweep):
    result = run_poet("compare", str(sweep / "good" / "seed_0"), str(sweep / "random" / "seed_0"), "--reps", "100")
    assert result.returncode == 0, result.stderr
    lines = [line for line in result.stdout.splitlines() if line.startswith("  ")]
    assert len(lines) == 2 and all("IQM" in line and "(one run: no interval)" in line for line in lines)
    assert "P(better) 1.00 (one run: no interval)" in lines[0] and "[" not in lines[0]


def test_each_algorithm_reports_its_share_of_charged_steps_in_updates(sweep, tmp_path):
    # random's runs spent 60 and 80 of 100 charged steps in updates by 100 steps (then more past them),
    # good's metrics do not say: NaN, and no "updates" in the printout for it.
    for seed, spent in ((0, 60), (1, 80), (2, 80)):
        (sweep / "random" / f"seed_{seed}" / "metrics.csv").write_text(
            "iteration,wall_time_s,env_steps,steps_optimisation\n"
            f"0,10.0,50,30\n1,20.0,100,{spent}\n2,30.0,150,150\n")
    runs, at_steps = load_comparison([sweep / "good", sweep / "random"], at_steps=100)
    table, _, _ = compare(runs, metric="distance", test_set="handmade", at_steps=at_steps, reps=50,
                          improvement_reps=50)
    shares = dict(zip(table["algorithm"], table["update_share"]))
    assert shares["random"] == pytest.approx((0.6 + 0.8 + 0.8) / 3) and np.isnan(shares["good"])
    result = run_poet("compare", str(sweep / "good"), str(sweep / "random"), "--reps", "50", "--at-steps", "100")
    assert result.returncode == 0, result.stderr
    line = {row.split()[0]: row for row in result.stdout.splitlines() if row.startswith("  ")}
    assert line["random"].endswith("updates 73%") and "updates" not in line["good"]
