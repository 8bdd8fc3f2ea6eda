"""Comparison tables and plots, archive tables, galleries and lineages, rollout GIFs: from small run directories."""

import csv
import json

import numpy as np
import pytest

from poet.analysis.archives import archive_by_type, archive_table, lineage, read_archive
from poet.analysis.curves import aggregate, compare_table
from poet.analysis.runs import AnalysisError, find_runs, label_runs, read_run
from poet.records.run_folders import FoundRun
from tests.helpers import ROOT, run_poet, run_tiny, shared_fixture

TEST_COLUMNS = ["iteration", "env_steps", "agent", "terrain", "terrain_seed", "episode", "reward", "distance_m", "fell",
                "final_heading_deg"]


def write_run(path, *, algorithm, seed, tests, finished=True, config=None, budget_name="tiny", updates=None):
    """A run directory by hand: ``tests`` maps (iteration, env_steps) to {(agent, terrain): [(distance, fell)]};
    ``updates``: metrics.csv's ``steps_optimisation`` column, one value per row (no such column without it)."""
    from poet.records.budget import Budget

    path.mkdir(parents=True)
    (path / "run.json").write_text(json.dumps({"algorithm": algorithm, "seed": seed, "budget": budget_name,
                                               "config": config or {}}))
    with open(path / "test.csv", "w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(TEST_COLUMNS)
        for (iteration, steps), episodes in tests.items():
            for (agent, terrain), outcomes in episodes.items():
                for episode, (distance, fell, *terrain_seed) in enumerate(outcomes):
                    writer.writerow([iteration, steps, agent, terrain, terrain_seed[0] if terrain_seed else 1, episode,
                                     10 * distance, distance, int(fell), 0])
    iterations = sorted({iteration for iteration, _ in tests})
    with open(path / "metrics.csv", "w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(["iteration", "wall_time_s"] + (["steps_optimisation"] if updates else []))
        for iteration in range(max(iterations, default=0)):
            writer.writerow([iteration, 10.0 * (iteration + 1)] + ([updates[iteration]] if updates else []))
    budget = Budget(100)
    budget.add("optimisation", 100 if finished else 50)
    np.savez(path / "checkpoint.npz", state=np.array(json.dumps({"budget": budget.to_json()})))


@pytest.fixture
def two_algorithms(tmp_path):
    # "pop": two agents; per terrain the better one by distance answers.
    write_run(tmp_path / "pop0", algorithm="pop", seed=0, tests={
        (0, 0): {("a", "t1"): [(1.0, 0), (1.0, 0)], ("b", "t1"): [(0.5, 1), (0.5, 1)],
                 ("a", "t2"): [(0.2, 1), (0.0, 1)], ("b", "t2"): [(0.6, 0), (0.4, 0)]},
        (2, 100): {("a", "t1"): [(2.0, 0), (2.0, 0)], ("b", "t1"): [(0.5, 0), (0.5, 0)],
                   ("a", "t2"): [(1.0, 0), (1.0, 1)], ("b", "t2"): [(0.6, 0), (0.4, 0)]}})
    write_run(tmp_path / "pop1", algorithm="pop", seed=1, finished=False, tests={
        (0, 0): {("a", "t1"): [(1.0, 0), (1.0, 0)], ("a", "t2"): [(0.5, 0), (0.5, 0)]},
        (2, 50): {("a", "t1"): [(1.5, 0), (1.5, 0)], ("a", "t2"): [(0.5, 0), (0.5, 0)]}})
    write_run(tmp_path / "gen0", algorithm="gen", seed=0, tests={
        (0, 0): {("g", "t1"): [(1.0, 0)], ("g", "t2"): [(1.0, 0)]},
        (2, 100): {("g", "t1"): [(1.2, 0)], ("g", "t2"): [(0.8, 1)]}})
    return tmp_path


def test_the_best_agent_per_terrain_answers_and_seeds_aggregate_without_extrapolating(two_algorithms):
    runs = [two_algorithms / name for name in ("pop0", "pop1", "gen0")]
    table, summaries = compare_table(runs, metric="distance", x="env_steps")
    pop = table[table["algorithm"] == "pop"].set_index("env_steps")
    # pop0 at 0 steps: t1 best is a (1.0), t2 best is b (0.5): mean 0.75; pop1: (1.0 + 0.5) / 2 = 0.75.
    # The IQM of the four (seed, terrain) scores 1.0, 0.5, 1.0, 0.5 is the mean of the middle two; both seeds
    # agree on each terrain, so every bootstrap draw gives the same and the interval has no width.
    assert pop.loc[0.0, "mean"] == pytest.approx(0.75) and pop.loc[0.0, "iqm"] == pytest.approx(0.75)
    assert pop.loc[0.0, "low"] == pytest.approx(0.75) and pop.loc[0.0, "high"] == pytest.approx(0.75)
    # At 50 steps: pop0 interpolated halfway on t1 (1.5) and t2 (0.75, answered by a at 100); pop1 has 1.5, 0.5.
    assert pop.loc[50.0, "mean"] == pytest.approx((1.125 + 1.0) / 2) and pop.loc[50.0, "n"] == 2
    assert pop.loc[50.0, "iqm"] == pytest.approx((0.75 + 1.5) / 2)
    # Runs resampled within each terrain: t1 is always 1.5, 1.5; t2 is 0.75, 0.5 or one of them twice, and
    # both 0.5 (a quarter of the draws) gives the interval's low end, an IQM of (0.5 + 1.5) / 2.
    assert pop.loc[50.0, "low"] == pytest.approx(1.0) and pop.loc[50.0, "high"] == pytest.approx(1.125)
    assert pop.loc[100.0, "n"] == 1 and pop.loc[100.0, "mean"] == pytest.approx(1.5)  # pop1 stopped at 50
    assert np.isnan(pop.loc[100.0, "low"])  # no interval where not every seed counts
    assert [s["finished"] for s in summaries] == [True, False, True]
    falls, _ = compare_table(runs, metric="falls", x="iteration")
    gen = falls[falls["algorithm"] == "gen"].set_index("iteration")
    assert list(gen.index) == [0, 2] and gen.loc[2, "mean"] == pytest.approx(0.5)
    # Wall time: the test after iteration 2 came with metrics row 1 (20 s).
    by_time, _ = compare_table(runs[2:], metric="distance", x="wall_time")
    assert by_time["wall_time"].max() == pytest.approx(20.0)


def test_curves_against_the_steps_that_went_into_updates(tmp_path):
    # Two runs of 100 charged steps: "scorer" spent 60 of them only scoring levels, "trainer" none.
    tests = {(0, 0): {("g", "t1"): [(1.0, 0)]}, (2, 100): {("g", "t1"): [(1.5, 0)]}}
    write_run(tmp_path / "scorer", algorithm="scorer", seed=0, tests=tests, updates=[20, 40])
    write_run(tmp_path / "trainer", algorithm="trainer", seed=0, tests=tests, updates=[50, 100])
    table, _ = compare_table([tmp_path / "scorer", tmp_path / "trainer"], x="update_steps")
    # The test after iteration 2 came with metrics row 1: 40 and 100 steps of updates.
    ends = table.groupby("algorithm")["update_steps"].max()
    assert ends["scorer"] == pytest.approx(40.0) and ends["trainer"] == pytest.approx(100.0)
    scorer = table[table["algorithm"] == "scorer"].set_index("update_steps")
    assert scorer.loc[0.0, "mean"] == pytest.approx(1.0) and scorer.loc[40.0, "mean"] == pytest.approx(1.5)
    # Against charged steps the two curves are one.
    charged, _ = compare_table([tmp_path / "scorer", tmp_path / "trainer"], x="env_steps")
    assert charged.groupby("algorithm")["env_steps"].max().tolist() == [100.0, 100.0]
    write_run(tmp_path / "old", algorithm="old", seed=0, tests=tests)  # metrics.csv without the column
    with pytest.raises(AnalysisError, match="no steps_optimisation column"):
        compare_table([tmp_path / "old"], x="update_steps")
    result = run_poet("plot", "compare", str(tmp_path / "scorer"), str(tmp_path / "trainer"), "--x", "update_steps",
                      "--out", str(tmp_path / "updates.png"))
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "updates.png").stat().st_size > 0


def test_the_curve_beyond_a_seeds_end_is_drawn_apart(two_algorithms):
    from poet.analysis.plots import _all_seeds_and_tail

    runs = [two_algorithms / name for name in ("pop0", "pop1")]
    table, _ = compare_table(runs, metric="distance", x="env_steps")
    full, tail = _all_seeds_and_tail(table)
    # pop1 stopped at 50 env steps: the band ends there, and the dotted tail (pop0 alone) starts there.
    assert full["env_steps"].max() == pytest.approx(50.0) and set(full["n"]) == {2}
    assert tail["env_steps"].min() == pytest.approx(50.0) and tail["env_steps"].max() == pytest.approx(100.0)
    assert set(tail["n"].iloc[1:]) == {1}


def test_a_log_x_axis_keeps_the_start_in_view(two_algorithms, tmp_path):
    from poet.analysis.plots import _log_x, _pyplot

    table, summaries = compare_table([two_algorithms / "pop0"], metric="distance", x="env_steps")
    figure, axis = _pyplot().subplots()
    _log_x([axis], table, "env_steps")
    # Linear up to a tenth of the shortest curve (pop0 ends at 100 env steps), so x = 0 can be drawn.
    assert axis.get_xscale() == "symlog" and axis.xaxis.get_transform().linthresh == pytest.approx(10.0)
    _pyplot().close(figure)
    result = run_poet("plot", "compare", str(two_algorithms / "pop0"), "--log-x", "--out", str(tmp_path / "log.png"))
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "log.png").stat().st_size > 10_000


def test_aggregate_refuses_unknown_axes_and_metrics(two_algorithms):
    with pytest.raises(AnalysisError, match="unknown metric"):
        compare_table([two_algorithms / "gen0"], metric="speed")
    with pytest.raises(AnalysisError, match="unknown x axis"):
        aggregate([], x="time")


def test_plot_compare_writes_the_figure_and_the_table(two_algorithms, tmp_path):
    out, table = tmp_path / "compare.png", tmp_path / "compare.csv"
    dirs = [str(two_algorithms / name) for name in ("pop0", "pop1", "gen0")]
    result = run_poet("plot", "compare", *dirs, "--out", str(out), "--csv", str(table))
    assert result.returncode == 0, result.stderr
    assert "1 still in progress" in result.stdout
    assert out.stat().st_size > 10_000 and out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with open(table, newline="") as stream:
        rows = list(csv.DictReader(stream))
    assert {row["algorithm"] for row in rows} == {"pop", "gen"}
    per_terrain = tmp_path / "per_terrain.csv"
    result = run_poet("plot", "compare", *dirs, "--out", str(tmp_path / "terrains.png"), "--per-terrain", "--csv",
                      str(per_terrain), "--metric", "falls")
    assert result.returncode == 0, result.stderr
    with open(per_terrain, newline="") as stream:
        assert {(row["algorithm"], row["terrain"]) for row in csv.DictReader(stream)} == {
            ("pop", "t1"), ("pop", "t2"), ("gen", "t1"), ("gen", "t2")}


def test_bad_directories_are_one_line(tmp_path, two_algorithms):
    (tmp_path / "empty").mkdir()
    empty_run = tmp_path / "no_tests"
    write_run(empty_run, algorithm="gen", seed=0, tests={})
    for args, message in [
        (["plot", "compare", str(tmp_path / "empty"), "--out", str(tmp_path / "x.png")], "holds no run"),
        (["plot", "compare", str(tmp_path / "nowhere"), "--out", str(tmp_path / "x.png")], "does not exist"),
        (["plot", "compare", str(empty_run), "--out", str(tmp_path / "x.png")], "no test-set row yet"),
        (["plot", "compare", str(two_algorithms / "gen0"), "--metric", "speed", "--out", str(tmp_path / "x.png")],
         "argument --metric: invalid choice: 'speed'"),
        (["archive", str(tmp_path / "empty")], "not a run directory"),
    ]:
        result = run_poet(*args)
        lines = [line for line in result.stderr.splitlines() if line.startswith("poet:")]
        assert result.returncode == 2 and len(lines) == 1 and message in lines[0], (args, result.stderr)
    assert not (tmp_path / "x.png").exists()


@pytest.fixture(scope="module")
def open_poet_run(tmp_path_factory):
    """A tiny open-POET run, made once in the session; the tests only read it."""
    return shared_fixture(tmp_path_factory, "archive", lambda folder: run_tiny(folder, "open-poet")) / "open-poet"


def test_archive_table_sorts_filters_and_traces_lineage(open_poet_run):
    archive = read_archive(open_poet_run)
    assert len(archive) >= 3 and archive["env_id"].tolist() == sorted(archive["env_id"])
    by_novelty = archive_table(archive, sort="novelty")
    novelties = by_novelty["novelty"].dropna().tolist()
    assert novelties == sorted(novelties, reverse=True) and np.isnan(by_novelty["novelty"].iloc[-1])  # flat: none
    assert set(archive_table(archive, status="active")["status"]) == {"active"}
    youngest = int(archive["env_id"].max())
    chain = lineage(archive, youngest)
    assert int(chain[0]["env_id"]) == youngest and int(chain[-1]["env_id"]) == 0
    for child, parent in zip(chain, chain[1:]):
        assert int(child["parent"]) == int(parent["env_id"])
    with pytest.raises(AnalysisError, match="not in the archive"):
        lineage(archive, 999)
    with pytest.raises(AnalysisError, match="unknown sort key"):
        archive_table(archive, sort="age")


def test_the_archive_by_type_counts_entries_and_averages_each_types_height():
    import pandas as pd

    from terrains import ENCODING_NAMES

    encodings = [[0] * 8, [0.4, 0.5, 0, 0, 0, 0, 0.2, 0.5], [0, 0, 0, 0, 0, 0, 0.6, 0.5],
                 [0.2, 0, 0, 0, 0, 0, 0.8, 0.1]]
    archive = pd.DataFrame(encodings, columns=list(ENCODING_NAMES))
    archive["dominant_type"] = ["flat", "mountains", "stairs", "stairs"]
    archive["status"] = ["retired", "active", "active", "retired"]
    table = archive_by_type(archive).set_index("dominant_type")
    assert table.index.tolist() == ["flat", "mountains", "stairs", "all"]  # no steps or hills entry: no row
    assert table["envs"].tolist() == [1, 1, 2, 4] and table.loc["stairs", "share"] == 0.5
    assert table.loc["stairs", "stairs"] == pytest.approx(0.7)
    assert table.loc["stairs", "mountains"] == pytest.approx(0.1)
    assert table.loc["all", "stairs"] == pytest.approx(0.4) and table.loc["all", "steps"] == 0.0
    active = archive_by_type(archive, status="active").set_index("dominant_type")
    assert active["envs"].to_dict() == {"mountains": 1, "stairs": 1, "all": 2}
    with pytest.raises(AnalysisError, match="unknown status"):
        archive_by_type(archive, status="asleep")


def test_the_archive_in_a_region_keeps_the_entries_inside_its_bounds_included():
    import pandas as pd

    from poet.analysis.archives import in_region
    from poet.curricula.parts.sources import Region
    from terrains import ENCODING_NAMES

    region = Region((0, 0, 0, 0, 0.6, 0, 0, 0), (1, 1, 0.5, 1, 1, 1, 0.5, 1), "hard")
    encodings = [[0] * 8, [0.3, 0.2, 0.5, 0.1, 0.6, 0.4, 0.0, 0.9], [0, 0, 0.51, 0, 0.9, 0, 0, 0],
                 [0, 0, 0, 0, 1.0, 0, 0.5, 0], [0, 0, 0, 0, 0.59, 0, 0, 0]]
    archive = pd.DataFrame(encodings, columns=list(ENCODING_NAMES))
    archive["env_id"] = range(5)
    assert in_region(archive, region)["env_id"].tolist() == [1, 3]  # 2: steps too high; 4: hills too low


def test_a_runs_csvs_without_its_checkpoint_say_whether_it_finished(open_poet_run, tmp_path):
    import shutil

    assert read_run(open_poet_run)["finished"]
    copy = tmp_path / "copy"
    copy.mkdir()
    for name in ("run.json", "metrics.csv", "test.csv", "archive.csv"):
        shutil.copy(open_poet_run / name, copy / name)
    assert read_run(copy)["finished"]  # as docs/ ships a run: its last row reached the budget
    lines = (copy / "metrics.csv").read_text().splitlines(keepends=True)
    (copy / "metrics.csv").write_text("".join(lines[:-1]))
    assert not read_run(copy)["finished"]


def test_a_reader_that_goes_away_ends_the_command_quietly(open_poet_run):
    import os
    import subprocess
    import sys

    read_end, write_end = os.pipe()
    os.close(read_end)  # the reader has gone, as `| head -1` goes after its line
    process = subprocess.Popen([sys.executable, "-m", "poet", "archive", str(open_poet_run)],
                               stdout=write_end, stderr=subprocess.PIPE, cwd=ROOT)
    os.close(write_end)
    error = process.stderr.read().decode()
    assert process.wait() == 1 and error == "", error


def test_archive_commands(open_poet_run, tmp_path):
    table = tmp_path / "archive.csv"
    result = run_poet("archive", str(open_poet_run), "--sort", "score", "--csv", str(table))
    assert result.returncode == 0, result.stderr
    with open(table, newline="") as stream:
        rows = list(csv.DictReader(stream))
    assert len(rows) == len(read_archive(open_poet_run)) and "encoding" in rows[0]
    youngest = rows and max(int(row["env_id"]) for row in rows)
    result = run_poet("archive", str(open_poet_run), "--lineage", str(youngest))
    assert result.returncode == 0 and "back to env 0 (flat ground)" in result.stdout, result.stderr
    gallery = tmp_path / "gallery.png"
    result = run_poet("archive", str(open_poet_run), "--render", str(gallery), "--top", "2")
    assert result.returncode == 0 and "2 envs" in result.stdout, result.stderr
    assert gallery.stat().st_size > 10_000
    summary = tmp_path / "by_type.csv"
    result = run_poet("archive", str(open_poet_run), "--by-type", "--csv", str(summary))
    assert result.returncode == 0 and "entries, not steps" in result.stdout, result.stderr
    with open(summary, newline="") as stream:
        by_type = {row["dominant_type"]: row for row in csv.DictReader(stream)}
    assert int(by_type["all"]["envs"]) == len(rows)
    everywhere = tmp_path / "everywhere.json"
    everywhere.write_text(json.dumps({"name": "everywhere", "low": [0] * 8, "high": [1] * 8}))
    result = run_poet("archive", str(open_poet_run), "--region", str(everywhere), "--csv", str(tmp_path / "in.csv"))
    assert result.returncode == 0, result.stderr
    assert f"{len(rows)} of {len(rows)} archive entries (100%) lie in region everywhere" in result.stderr
    with open(tmp_path / "in.csv", newline="") as stream:
        assert len(list(csv.DictReader(stream))) == len(rows)
    spread = tmp_path / "spread.png"
    result = run_poet("plot", "archive", str(open_poet_run), "--out", str(spread))
    assert result.returncode == 0 and spread.stat().st_size > 20_000, result.stderr
    for args, message in [(["--lineage", "999"], "not in the archive"), (["--sort", "age"], "invalid choice: 'age'"),
                          (["--status", "asleep"], "invalid choice: 'asleep'"),
                          (["--by-type", "--lineage", "0"], "--lineage and --by-type are different views"),
                          (["--by-type", "--sort", "score"], "--sort has no effect with --by-type"),
                          (["--lineage", "0", "--csv", str(tmp_path / "x.csv")], "--csv has no effect with --lineage"),
                          (["--top", "2"], "--top has no effect without --render"),
                          (["--lineage", "0", "--region", "hard"], "--region has no effect with --lineage"),
                          (["--region", "nowhere"], "region file")]:
        result = run_poet("archive", str(open_poet_run), *args)
        assert result.returncode == 2 and message in result.stderr, result.stderr
    assert not (tmp_path / "x.csv").exists()


def test_render_writes_a_small_looping_gif(tmp_path):
    from PIL import Image

    from policies import PRETRAINED_FLAT

    out = tmp_path / "walk.gif"
    result = run_poet("render", "--policy", str(PRETRAINED_FLAT), "--encoding", "0,0,0.3,0.5,0,0,0,0", "--out",
                      str(out), "--seconds", "1", "--fps", "10", "--width", "96")
    assert result.returncode == 0, result.stderr
    with Image.open(out) as image:
        assert image.format == "GIF" and image.size == (96, 72) and image.n_frames == 10
        assert image.info["duration"] == 100 and image.info.get("loop") == 0
        first = np.asarray(image.convert("RGB"), dtype=float)
        image.seek(9)
        last = np.asarray(image.convert("RGB"), dtype=float)
    assert np.abs(first - last).mean() > 1.0  # it moves
    for args, message in [(["--fps", "0"], "--fps"), (["--out", str(tmp_path / "walk.png")], ".gif")]:
        result = run_poet("render", "--policy", str(PRETRAINED_FLAT), "--out", str(tmp_path / "x.gif"), *args)
        assert result.returncode == 2 and message in result.stderr, result.stderr
    not_policy = tmp_path / "p.npz"
    not_policy.write_bytes(b"junk")
    result = run_poet("render", "--policy", str(not_policy), "--out", str(tmp_path / "y.gif"))
    assert result.returncode == 2 and not (tmp_path / "y.gif").exists()


def test_variants_of_one_algorithm_are_drawn_apart_and_their_seeds_together(tmp_path):
    tests = {(0, 0): {("g", "t1"): [(1.0, 0)]}, (2, 100): {("g", "t1"): [(1.5, 0)]}}
    for name, seed, step in [("a0", 0, "batched"), ("a1", 1, "batched"), ("b0", 0, "sequential")]:
        write_run(tmp_path / name, algorithm="open-generalist", seed=seed, tests=tests,
                  config={"generalist_step": step, "ars": {"directions": 32}})
    table, summaries = compare_table([tmp_path / n for n in ("a0", "a1", "b0")])
    assert sorted(set(table["algorithm"])) == ["open-generalist (generalist_step=batched)",
                                               "open-generalist (generalist_step=sequential)"]
    batched = table[table["algorithm"] == "open-generalist (generalist_step=batched)"]
    assert batched["n"].max() == 2


def test_runs_of_two_budgets_are_labelled_by_budget_not_by_the_keys_it_sets(tmp_path):
    from poet.curricula.engine.run_config import budget_config
    from poet.records.config import to_dict

    tests = {(0, 0): {("g", "t1"): [(1.0, 0)]}}
    for name, budget, overrides in [("q", "quick", {}), ("l", "long", {}), ("l5", "long", {"ars_steps": 5})]:
        write_run(tmp_path / name, algorithm="open-generalist", seed=0, tests=tests, budget_name=budget,
                  config=to_dict(budget_config(budget, overrides)))
    runs = [read_run(tmp_path / name) for name in ("q", "l", "l5")]
    # population, children, ars_steps ... differ between quick and long through the budget alone.
    two = label_runs(runs[:2])
    assert two == ["open-generalist (budget=quick)", "open-generalist (budget=long)"]
    # A key set apart from the budget names the variants, with the value each run used.
    assert label_runs(runs) == ["open-generalist (budget=quick, ars_steps=2)", "open-generalist (budget=long, ars_steps=3)",
                                "open-generalist (budget=long, ars_steps=5)"]


def test_a_setting_left_unset_in_one_variant_is_labelled_none(tmp_path):
    tests = {(0, 0): {("g", "t1"): [(1.0, 0)]}}
    for name, region in [("box", ""), ("target", "hard")]:
        write_run(tmp_path / name, algorithm="random", seed=0, tests=tests, config={"random": {"region": region}})
    runs = [read_run(tmp_path / name) for name in ("box", "target")]
    assert label_runs(runs) == ["random (region=none)", "random (region=hard)"]


def test_a_population_is_scored_by_an_agent_chosen_on_held_out_terrain_seeds(tmp_path):
    from poet.analysis.runs import read_run
    from poet.records.scores import answers

    # a: lucky on terrain seed 1, nothing on seed 2 (mean 1.1); b: 1.0 on both (mean 1.0).
    write_run(tmp_path / "run", algorithm="pop", seed=0, tests={
        (0, 0): {("a", "t1"): [(2.2, 0, 1), (0.0, 1, 2)], ("b", "t1"): [(1.0, 0, 1), (1.0, 0, 2)]}})
    row = answers(read_run(tmp_path / "run")["test"]).iloc[0]
    # Held out seed 1: b chosen on seed 2, scores 1.0; held out seed 2: a chosen on seed 1, scores 0.0 and fell.
    assert row["distance_m"] == pytest.approx(0.5) and row["fell"] == pytest.approx(0.5)
    # One agent answers for itself, over all its episodes.
    write_run(tmp_path / "one", algorithm="gen", seed=0, tests={(0, 0): {("g", "t1"): [(2.2, 0, 1), (0.0, 1, 2)]}})
    assert answers(read_run(tmp_path / "one")["test"]).iloc[0]["distance_m"] == pytest.approx(1.1)


def test_a_folder_of_runs_is_read_as_its_runs(tmp_path):
    # One algorithm's folder of a sweep (its seed_* runs), as the tutorial passes it; a file beside them is skipped.
    for seed in (1, 0):
        write_run(tmp_path / "specialists" / f"seed_{seed}", algorithm="specialists", seed=seed,
                  tests={(0, 0): {("a", "t1"): [(1.0, 0)]}})
    (tmp_path / "specialists" / "notes.txt").write_text("not a run")
    (tmp_path / "specialists" / "seed_2").mkdir()  # started, killed before its first test: nothing to draw yet
    (tmp_path / "specialists" / "seed_2" / "run.json").write_text(json.dumps({"algorithm": "specialists"}))
    assert find_runs([tmp_path / "specialists"]) == [FoundRun(tmp_path / "specialists" / "seed_0", "specialists"),
                                                    FoundRun(tmp_path / "specialists" / "seed_1", "specialists")]
    (tmp_path / "empty").mkdir()
    with pytest.raises(AnalysisError, match="holds no run"):
        find_runs([tmp_path / "empty"])


def test_excluded_test_terrains_leave_the_mean_and_an_unknown_one_is_refused(two_algorithms, tmp_path):
    table, _ = compare_table([two_algorithms / "gen0"], exclude_terrains=["t2"])
    # gen0 without t2: its t1 scores alone (1.0 then 1.2), not the means with t2 (1.0 then 1.0).
    assert table["mean"].iloc[0] == pytest.approx(1.0) and table["mean"].iloc[-1] == pytest.approx(1.2)
    with pytest.raises(AnalysisError, match="no test terrain named t3"):
        compare_table([two_algorithms / "gen0"], exclude_terrains=["t3"])
    with pytest.raises(AnalysisError, match="every test terrain is excluded"):
        compare_table([two_algorithms / "gen0"], exclude_terrains=["t1", "t2"])
    out = tmp_path / "without_t2.png"
    result = run_poet("plot", "compare", str(two_algorithms / "gen0"), "--exclude-terrain", "t2", "--out", str(out))
    assert result.returncode == 0, result.stderr
    assert out.stat().st_size > 10_000
    bad = run_poet("plot", "compare", str(two_algorithms / "gen0"), "--exclude-terrain", "t9", "--out",
                   str(tmp_path / "bad.png"))
    assert bad.returncode != 0 and len(bad.stderr.strip().splitlines()) == 1 and not (tmp_path / "bad.png").exists()


def test_curves_stop_at_the_budget_unless_asked_for_the_tests_past_it(tmp_path):
    write_run(tmp_path / "g0", algorithm="gen", seed=0, config={"budget_env_steps": 80}, tests={
        (0, 0): {("g", "t1"): [(1.0, 0)]}, (2, 60): {("g", "t1"): [(1.2, 0)]}, (3, 100): {("g", "t1"): [(1.5, 0)]}})
    within, _ = compare_table([tmp_path / "g0"], x="iteration")
    assert list(within["iteration"]) == [0, 2]  # the test at 100 steps came after the budget of 80
    past, _ = compare_table([tmp_path / "g0"], x="iteration", past_budget=True)
    assert list(past["iteration"]) == [0, 2, 3] and past["iqm"].iloc[-1] == pytest.approx(1.5)
    result = run_poet("plot", "compare", str(tmp_path / "g0"), "--past-budget", "--out", str(tmp_path / "p.png"))
    assert result.returncode == 0, result.stderr


def test_an_archive_without_poets_measures_has_no_such_columns_and_refuses_to_sort_by_them(tmp_path):
    """Domain randomisation measures no novelty or criterion score: its archive.csv has neither column, its table
    shows neither, and sorting by novelty is refused in one line; open-POET's has both (above)."""
    run = run_tiny(tmp_path, "random")
    header = (run / "archive.csv").read_text().splitlines()[0].split(",")
    assert "novelty" not in header and "criterion_score" not in header and "best_score" in header
    archive = read_archive(run)
    assert "novelty" not in archive_table(archive).columns
    with pytest.raises(AnalysisError, match="has no novelty"):
        archive_table(archive, sort="novelty")
    result = run_poet("archive", str(run), "--sort", "novelty")
    assert result.returncode == 2 and len(result.stderr.strip().splitlines()) == 1 and "has no novelty" in result.stderr
    assert run_poet("archive", str(run)).returncode == 0
