"""The scripts under results/ that make reported numbers, on hand-made curves."""

import importlib.util

import pandas as pd

from tests.helpers import ROOT


def load(path):
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_reach_finds_the_first_step_count_where_the_trailing_mean_gets_to_the_target():
    reach = load(ROOT / "experiments/medium_sweep/reach.py")
    assert reach.WINDOW == 1_000_000
    curve = pd.DataFrame({"env_steps": [0, 400_000, 1_200_000, 1_800_000, 2_600_000],
                          "value": [1.0, 1.0, 1.6, 1.6, 1.2]})
    # At the tests: (0.2 M, 1.2 M] holds 1.0 and 1.6, mean 1.3; (0.8 M, 1.8 M] holds 1.6 twice.
    assert reach.trailing(curve, 1_200_000) == 1.3 and reach.trailing(curve, 1_800_000) == 1.6
    # The 0.4 M test leaves the window at 1.4 M, between tests: that is where 1.6 is first reached.
    assert reach.first_reached(curve, 1.6) == 1_400_000
    assert reach.first_reached(curve, 1.3) == 1_200_000
    assert reach.first_reached(curve, 1.0) == 0
    assert reach.first_reached(curve, 1.7) is None


def test_why_reads_the_dominant_height_and_the_update_share():
    why = load(ROOT / "experiments/medium_sweep/why.py")
    archive = pd.DataFrame({"dominant_type": ["flat", "steps", "stairs", "mountains"],
                            "mountains_amplitude": [0.0, 0.1, 0.0, 0.8], "steps_height": [0.0, 0.6, 0.2, 0.0],
                            "hills_amplitude": [0.0, 0.0, 0.0, 0.3], "stairs_height": [0.0, 0.0, 0.4, 0.0]})
    # flat 0, steps 0.6, stairs 0.4, mountains 0.8: the other types' heights do not count
    assert abs(why.dominant_height(archive) - 0.45) < 1e-12
    metrics = pd.DataFrame({"env_steps": [100, 1_000], "steps_optimisation": [100, 450]})
    assert why.update_share(metrics) == 0.45


def test_why_measures_how_alike_one_iterations_levels_are():
    why = load(ROOT / "experiments/medium_sweep/why.py")
    zeros = {name: [0.0] * 5 for name in why.ENCODING_NAMES}
    archive = pd.DataFrame(zeros | {"created": [0, 0, 0, 1, 1]})
    # iteration 0: three levels at 0, e1 and 2 e1 in the first coordinate, pairwise 1, 2, 1; iteration 1 has
    # two levels only and is left out
    archive.loc[[1, 2], "mountains_amplitude"] = [1.0, 2.0]
    archive.loc[4, "stairs_height"] = 9.0
    assert abs(why.batch_spread(archive) - 4 / 3) < 1e-12
    archive.loc[[3, 4], "created"] = 0  # now one batch of five
    assert why.batch_spread(archive) > 4 / 3
    assert pd.isna(why.batch_spread(archive[archive["created"] > 0]))


def test_hard_comparison_why_reads_the_runs_edges_ladders_and_steep_hills(tmp_path):
    why = load(ROOT / "experiments/hard_comparison/why.py")
    assert why.EDGE == 3
    run = tmp_path / "random_target" / "seed_2"
    run.mkdir(parents=True)
    (tmp_path / "random_target" / "seed_2.log").write_text("a log beside the run, not a run\n")
    pd.DataFrame({"rollout_falls": [90, 80, 70, 60, 50, 40, 30],
                  "test_distance_m": [1.1, 1.0, 0.4, 0.9, 0.8, 0.7, 0.6]}).to_csv(run / "metrics.csv", index=False)
    drift = why.training_drift(tmp_path)
    assert drift.to_dict("records") == [{"variant": "random_target", "seed": 2, "iterations": 7,
                                         "rollout_falls_start": 80.0, "rollout_falls_end": 40.0,
                                         "test_distance_start": 1.1, "test_distance_min": 0.4,
                                         "test_distance_end": 0.6}]
    levels = tmp_path / "levels" / "seed_0"
    levels.mkdir(parents=True)
    pd.DataFrame({"iteration": [0, 0, 1, 1, 2], "env_steps": [5, 5, 9, 9, 12],
                  "name": ["level_hills", "buffer_levels", "level_hills", "level_steps", "level_hills"],
                  "value": [2.0, 7.0, 6.0, 3.0, 5.0]}).to_csv(levels / "progress.csv", index=False)
    reached = why.levels_reached(tmp_path).set_index("ladder")
    assert reached.loc["hills", "level_end"] == 5 and reached.loc["hills", "level_highest"] == 6
    assert reached.loc["steps", "level_end"] == 3 and "buffer_levels" not in reached.index
    pd.DataFrame({"hills_amplitude": [0.0, 0.59, 0.6, 1.0]}).to_csv(levels / "archive.csv", index=False)
    hills = why.archive_hills(tmp_path)
    assert hills.to_dict("records") == [{"variant": "levels", "seed": 0, "entries": 4, "hills_amplitude_max": 1.0,
                                         "share_steep_hills": 0.5}]


def test_hard_comparison_why_counts_how_hard_episodes_ended(tmp_path):
    why = load(ROOT / "experiments/hard_comparison/why.py")
    assert why.STOOD == 0.25
    columns = ["test_set", "at_budget", "fell", "distance_m"]
    for seed, rows in ((0, [("hard", 1, 0, 0.1), ("hard", 1, 0, 0.9), ("hard", 1, 1, 0.3),
                            ("handmade", 1, 0, 0.05), ("hard", 0, 0, 0.05)]),
                       (1, [("hard", 1, 1, 0.5)])):
        run = tmp_path / "random_target" / f"seed_{seed}"
        run.mkdir(parents=True)
        pd.DataFrame(rows, columns=columns).to_csv(run / "final_test.csv", index=False)
    # four hard episodes at the budget (the hand-made one and the one before the budget do not count): two
    # upright, one of them less than 0.25 m forward; the fallen ones went 0.3 and 0.5 m
    outcomes = why.hard_outcomes(tmp_path)
    assert outcomes.to_dict("records") == [{"variant": "random_target", "runs": 2, "episodes": 4,
                                            "share_upright": 0.5, "share_stood": 0.25,
                                            "median_distance_upright_m": 0.5, "median_distance_fallen_m": 0.4}]


def test_hard_comparison_push_falls_sums_each_arm_and_band():
    push_falls = load(ROOT / "experiments/hard_comparison/push_falls.py")
    assert push_falls.arm("results/hard_comparison/medium/levels/seed_3/agents_at_budget/generalist.npz") == "levels"
    assert push_falls.arm("random_target/seed_0/agents_at_budget/generalist") == "random_target"
    assert push_falls.arm("policies/pretrained/a1_flat.npz") == "a1_flat"
    pushes = pd.DataFrame({"policy": ["x/levels/seed_0/g.npz", "x/levels/seed_0/g.npz", "x/levels/seed_1/g.npz"],
                           "seed": [12, 13, 12], "episodes": [25, 25, 50], "falls": [1, 2, 4],
                           "mean_distance_m": [1.0, 2.0, 4.0]})
    robustness = pd.DataFrame({"policy": ["levels/seed_0/g"] * 4 + ["a1_flat"] + ["levels/seed_0/g"],
                               "test": ["push"] * 5 + ["payload"], "level": [0.0, 1000.0, 3000.0, 6000.0, 0.0, 0.0],
                               "fell": [1, 0, 1, 1, 0, 1], "distance_m": [0.5, 1.0, 2.0, 3.0, 2.0, 9.0]})
    table = push_falls.push_falls(pushes, robustness).set_index(["test", "arm"])
    # the random pushes: 100 episodes of two policies, distance weighted by episodes: (25 + 50 + 200) / 100
    assert table.loc[("random N(0, 30 N) pushes", "levels")].to_dict() == {
        "policies": 2, "episodes": 100, "falls": 7, "mean_distance_m": 2.75}
    # the one push in bands; the payload row is another test and does not count
    assert table.loc[("one push, 0 N", "levels"), "falls"] == 1 and table.loc[("one push, 0 N", "a1_flat"), "falls"] == 0
    assert table.loc[("one push, 1000-2000 N", "levels"), "episodes"] == 1
    assert table.loc[("one push, 3000-6000 N", "levels")].to_dict() == {
        "policies": 1, "episodes": 2, "falls": 2, "mean_distance_m": 2.5}
    assert ("one push, 1000-2000 N", "a1_flat") not in table.index


def test_how_it_falls_times_the_last_lean_and_shifts_every_foot_out_or_up():
    import numpy as np

    script = load(ROOT / "experiments" / "student" / "how_it_falls.py")
    dt = 1 / 60
    # Leaning past 0.3 rad in the fall's direction since the sixth value: three steps before the end.
    assert script.lean_seconds(np.array([0.0, 0.1, 0.35, 0.5, 0.2, 0.4, 0.8, 1.05]), dt) == 3 * dt
    assert script.lean_seconds(np.array([0.0, 0.4, -0.2, -0.5, -1.1]), dt) == 2 * dt  # the other way
    assert script.lean_seconds(np.array([0.5, 0.7, 1.2]), dt) == 3 * dt  # leaning from the start

    class Constant:
        env_settings = {"stance_widening": 0.0}

        def reset(self):
            pass

        def act(self, observation):
            return np.full(16, 0.95)

    action = script.Shifted(Constant(), widen=0.01).act(np.zeros(43))
    # 1 cm is 0.1 of the y residual's range: -0.1 for the right legs (FR, RR: out is -y), +0.1 for the left, clipped
    np.testing.assert_allclose(action[[1, 4, 7, 10]], [0.85, 1.0, 0.85, 1.0])
    np.testing.assert_array_equal(np.delete(action, [1, 4, 7, 10]), np.full(12, 0.95))
    lowered = script.Shifted(Constant(), lower=-0.02).act(np.zeros(43))  # 2 cm higher: z down by 0.2
    np.testing.assert_allclose(lowered[[2, 5, 8, 11]], np.full(4, 0.75))
    np.testing.assert_array_equal(np.delete(lowered, [2, 5, 8, 11]), np.full(12, 0.95))
