import json
import sys

import pytest

from tests.helpers import ROOT, run_poet


def test_run_help_points_to_the_list_that_the_registry_makes():
    """The algorithms are named in one place, the registry: --help points to --list, which names them all."""
    from poet.curricula.interface.registry import BUILTIN as ALGORITHMS

    result = run_poet("run", "--help", env={"COLUMNS": "400"})
    assert result.returncode == 0 and "--list names them all" in result.stdout, result.stderr
    listed = run_poet("run", "--list")
    names = {line.split()[0] for line in listed.stdout.splitlines() if line.startswith("  ") and line.split()}
    assert set(ALGORITHMS) <= names, set(ALGORITHMS) - names


def test_terrain_render_writes_a_png(tmp_path):
    out = tmp_path / "terrains.png"
    result = run_poet("terrain", "render", "0,0,0.5,0.5,0,0,0,0", "0,0,0,0,0,0,0.4,0.6", "--seed", "3", "--out", str(out))
    assert result.returncode == 0, result.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "2 terrains" in result.stdout


def test_rollout_json_and_frames(tmp_path):
    frames = tmp_path / "frames"
    result = run_poet("rollout", "--encoding", "0,0,0,0,0,0,0,0", "--seed", "0", "--json", "--frames", str(frames))
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout)
    assert summary["steps"] == 420 and summary["fell"] is False
    assert abs(summary["reward"] - sum(summary["reward_parts"].values())) < 1e-6
    assert len(list(frames.glob("frame_*.png"))) > 60


@pytest.mark.parametrize(
    "encoding,message",
    [
        ("0,0,0,0,0,0,0", "must have 8 values"),
        ("0,0,0,0,0,0,0,nan", "entry 7 (stairs_width) is nan"),
        ("0,0,2,0,0,0,0,0", "outside [0, 1]"),
        ("a,b", "8 comma-separated numbers"),
    ],
)
def test_bad_encoding_is_one_line_and_nonzero(encoding, message, tmp_path):
    for args in (["rollout", "--encoding", encoding], ["terrain", "render", encoding, "--out", str(tmp_path / "x.png")]):
        result = run_poet(*args)
        assert result.returncode == 2
        lines = [line for line in result.stderr.splitlines() if line.startswith("poet:")]
        assert len(lines) == 1 and message in lines[0]
        assert "Traceback" not in result.stderr
    assert not (tmp_path / "x.png").exists()


def test_bench_env_json_small():
    result = run_poet("bench", "env", "--json", "--steps", "50", "--rounds", "1")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    for key in ("env_steps_per_s", "physics_steps_per_s", "ratio", "terrain_switch_ms", "terrain_generate_ms", "rss_mb"):
        assert report[key] > 0
    assert report["ratio"] == pytest.approx(report["env_steps_per_s"] / report["physics_steps_per_s"], rel=1e-2)


def test_bench_policy_matches_evaluate(tmp_path):
    import numpy as np

    from policies import save_policy
    from policies.network import NUM_PARAMETERS
    from policies.normalizer import RunningStats

    policy = tmp_path / "p.npz"
    save_policy(policy, np.random.default_rng(0).normal(0, 0.02, NUM_PARAMETERS), RunningStats(), {"kind": "test"})
    result = run_poet("bench", "policy", "--policy", str(policy), "--episodes", "2", "--seed", "5", "--json")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["seeds"] == [5, 6]
    assert set(report["goals_met"]) == {"flat_distance", "flat_no_fall", "random_pushes_no_fall", "strong_push_survival",
                                        "strong_push_turns_back", "flat_heading", "yaw_rate_tracking"}
    # Each condition is exactly `poet evaluate` on the same seeds.
    for name, extra in (("flat", []), ("random_pushes", ["--pushes"]),
                        ("strong_push", ["--push-force", "4000", "--push-time", "3.5"])):
        evaluated = run_poet("evaluate", "--policy", str(policy), "--episodes", "2", "--seed", "5", "--json", *extra)
        evaluation = json.loads(evaluated.stdout)
        summary = evaluation["summary"]
        keys = ("mean_distance_m", "falls", "episodes", "median_abs_heading_deg", "max_abs_heading_deg")
        assert {key: report[name][key] for key in keys} == {key: summary[key] for key in keys}
        headings = [abs(row["final_heading_deg"]) for row in evaluation["episodes"]]
        assert summary["max_abs_heading_deg"] == pytest.approx(max(headings), abs=0.01)
        assert summary["median_abs_heading_deg"] == pytest.approx(float(np.median(headings)), abs=0.01)
    assert report["goals_met"]["flat_no_fall"] == (report["flat"]["falls"] == 0)
    # Tracking at a constant command is `poet evaluate --yaw-rate R` (the heading loop off) on the same seeds.
    evaluated = run_poet("evaluate", "--policy", str(policy), "--episodes", "2", "--seed", "5", "--json",
                         "--yaw-rate", "0.5")
    rows = json.loads(evaluated.stdout)["episodes"]
    assert all(row["mean_yaw_rate_command"] == 0.5 for row in rows)
    tracked = report["tracking"]["+0.50"]
    assert tracked["mean_abs_error"] == pytest.approx(np.mean([abs(r["mean_yaw_rate"] - 0.5) for r in rows]), abs=1e-3)
    assert report["goals_met"]["yaw_rate_tracking"] == (
        max(report["tracking"]["+0.50"]["mean_abs_error"], report["tracking"]["-0.50"]["mean_abs_error"]) <= 0.1)
    both = run_poet("evaluate", "--policy", str(policy), "--yaw-rate", "0.5", "--heading-gain", "2")
    assert both.returncode == 2 and "--yaw-rate" in both.stderr
    missing = run_poet("bench", "policy", "--policy", str(tmp_path / "none.npz"))
    assert missing.returncode == 2 and "does not exist" in missing.stderr


def test_bench_gait_of_the_trajectory_generators_alone(tmp_path):
    import numpy as np

    from policies import save_policy
    from policies.network import NUM_PARAMETERS
    from policies.normalizer import RunningStats

    policy = tmp_path / "zero.npz"
    save_policy(policy, np.zeros(NUM_PARAMETERS), RunningStats(), {"kind": "test"})
    result = run_poet("bench", "gait", "--policy", str(policy), "--episodes", "1", "--json")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["episodes_measured"] == 1
    assert len(report["air_share"]) == 4 and all(0 <= share <= 1 for share in report["air_share"])
    # Zero parameters are the zero action: the generators step in place, lifting the feet (0.1 m at the hip).
    assert sum(apex > 0.03 for apex in report["apex_m"]) >= 2 and max(report["air_share"]) > 0.3
    assert 0 < report["pitch_std_deg"] < report["max_abs_pitch_deg"] < 60
    # Stepping in place costs power but goes nowhere; the A1 of pybullet_data weighs about 12.5 kg.
    assert report["mean_power_w"] > 1 and abs(report["speed_m_s"]) < 0.1 and 11 < report["mass_kg"] < 14


def test_bench_policy_several_files_one_line_each(tmp_path):
    import numpy as np

    from policies import save_policy
    from policies.network import NUM_PARAMETERS
    from policies.normalizer import RunningStats

    files = []
    for index in range(2):
        files.append(tmp_path / f"p{index}.npz")
        save_policy(files[-1], np.random.default_rng(index).normal(0, 0.02, NUM_PARAMETERS), RunningStats(), {})
    result = run_poet("bench", "policy", "--policy", *map(str, files), "--episodes", "1", "--json")
    assert result.returncode == 0, result.stderr
    reports = [json.loads(line) for line in result.stdout.splitlines()]
    assert [r["policy"] for r in reports] == [str(f) for f in files]


@pytest.mark.slow
def test_bench_ars_json_small():
    result = run_poet("bench", "ars", "--json", "--directions", "1", "--bare-episodes", "2")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["episodes_per_iteration"] == 2
    for key in ("iteration_s_1_worker", "iteration_s_2_workers", "iteration_s_in_process", "policy_step_us",
                "bare_two_process_scaling"):
        assert report[key] > 0
    assert report["speedup"] == pytest.approx(report["iteration_s_1_worker"] / report["iteration_s_2_workers"], rel=1e-2)
    bad = run_poet("bench", "ars", "--rounds", "0")
    assert bad.returncode == 2 and "--rounds" in bad.stderr


def test_policy_show_says_a_files_layout_and_the_phases_behind_it(tmp_path):
    import numpy as np

    from policies import PRETRAINED_FLAT, load_policy, save_policy
    from policies.network import add_foot_contacts, grow_hidden, num_parameters

    params, stats, metadata = load_policy(PRETRAINED_FLAT)
    child = tmp_path / "child.npz"
    save_policy(child, *add_foot_contacts(grow_hidden(params, 12), stats),
                {"kind": "test agent", "trained_by": "a test", "seed": 7, "env_steps": 1000,
                 "init_policy": {"path": "policies/pretrained/a1_flat.npz", "metadata": metadata}})
    shown = run_poet("policy", "show", str(child), "--json")
    assert shown.returncode == 0, shown.stderr
    report = json.loads(shown.stdout)
    assert (report["hidden_size"], report["observation_size"], report["parameters"]) == (12, 47, num_parameters(12, 47))
    assert report["observation_version"] == "a1-pmtg-obs-v3-contacts"
    chain = report["chain"]
    assert chain[0] == {"path": None, "kind": "test agent", "trained_by": "a test", "seed": 7, "iteration": None,
                        "env_steps": 1000, "observation_version": "a1-pmtg-obs-v3-contacts"}
    assert chain[1]["path"] == "policies/pretrained/a1_flat.npz" and chain[1]["env_steps"] == metadata["env_steps"]
    assert report["chain_env_steps"] == sum(link["env_steps"] or 0 for link in chain) > 1000 + metadata["env_steps"]
    text = run_poet("policy", "show", str(child))
    assert text.returncode == 0 and "a GRU of 12 units reading 47 observation values" in text.stdout
    assert "  this file: test agent, trained by a test, seed 7, 1,000 env steps" in text.stdout
    broken = tmp_path / "broken.npz"
    broken.write_bytes(b"not a zip")
    for bad in (broken, tmp_path / "missing.npz"):
        result = run_poet("policy", "show", str(bad))
        assert result.returncode == 2 and len(result.stderr.strip().splitlines()) == 1 and "Traceback" not in result.stderr
    assert np.isfinite(report["observation_samples"])


def test_old_layout_policy_is_refused_by_every_command_and_migrates(tmp_path):
    import numpy as np

    from policies import save_policy
    from policies.network import NUM_PARAMETERS
    from policies.normalizer import RunningStats
    from tests.helpers import rewrite

    old = tmp_path / "old.npz"
    save_policy(old, np.random.default_rng(0).normal(0, 0.02, NUM_PARAMETERS), RunningStats(), {"kind": "test"})
    rewrite(old, observation_version="a1-pmtg-obs-v1")
    for args in (["evaluate", "--policy", str(old), "--episodes", "1"], ["bench", "policy", "--policy", str(old)],
                 ["bench", "gait", "--policy", str(old)],
                 ["pretrain", "--out", str(tmp_path / "run"), "--init", str(old), "--local"]):
        result = run_poet(*args)
        lines = [line for line in result.stderr.splitlines() if line.startswith("poet:")]
        assert result.returncode == 2 and len(lines) == 1, (args, result.stderr)
        assert "poet policy migrate" in lines[0] and "Traceback" not in result.stderr
    assert not (tmp_path / "run").exists()

    new = tmp_path / "new.npz"
    migrated = run_poet("policy", "migrate", str(old), "--out", str(new))
    assert migrated.returncode == 0, migrated.stderr
    evaluated = run_poet("evaluate", "--policy", str(new), "--episodes", "1", "--json")
    assert evaluated.returncode == 0, evaluated.stderr
    row = json.loads(evaluated.stdout)["episodes"][0]
    assert isinstance(row["final_heading_deg"], float)
    again = run_poet("policy", "migrate", str(old), "--out", str(new))
    assert again.returncode == 2 and "exists" in again.stderr


def test_evaluate_gives_every_terrain_seed_its_own_episodes():
    from poet.commands.evaluate import evaluate_policy_file
    from policies import PRETRAINED_FLAT

    # Plain stairs have no randomness: their two "terrain seeds" are one height map, so reusing the episode
    # seeds would run the same episode twice and count its fall twice.
    stairs = {"name": "stairs", "encoding": [0, 0, 0, 0, 0, 0, 0.4, 0.6], "seed": 102}
    report = evaluate_policy_file(PRETRAINED_FLAT, [stairs], episodes=2, seed=10, terrain_seeds=2)
    rows = report["episodes"]
    assert [(r["terrain_seed"], r["seed"]) for r in rows] == [(102, 10), (102, 11), (103, 12), (103, 13)]
    assert len({(r["distance_m"], r["foot_friction"]) for r in rows}) == 4


def test_every_shipped_config_in_runs_loads_as_what_it_is():
    from poet.curricula.engine.run_config import budget_config
    from poet.curricula.parts.sources import load_grid
    from poet.learner.pretrain import PretrainConfig
    from poet.records.config import load_config
    from terrains import load_encodings

    runs = ROOT / "runs"
    pretraining = sorted(runs.glob("pretrain_*.json")) + sorted((runs / "turning").glob("pretrain_*.json"))
    terrain_files = {runs / "grid.json", runs / "test_set.json", runs / "test_set_v1.json", runs / "test_set_broad.json",
                     runs / "test_set_hard.json", runs / "validation_set_hard.json", runs / "validation_set_broad.json"}
    regions = set(runs.glob("region_*.json"))
    goals = runs / "policy_goals.json"
    curricula = sorted(set(runs.glob("*.json")) - set(pretraining) - terrain_files - regions - {goals})
    curricula += sorted(runs.glob("kick_ablation/*.json")) + sorted(runs.glob("hard_comparison/*.json"))
    assert pretraining and curricula
    for path in pretraining:  # as `poet pretrain --config` reads it
        assert isinstance(load_config(PretrainConfig, path), PretrainConfig), path
    for path in curricula:  # as `poet run --config` reads it: keys checked against the curriculum config
        for budget in ("quick", "long"):
            budget_config(budget, json.loads(path.read_text()))
    assert len(load_grid(runs / "grid.json")) == 32
    for path in (runs / "test_set.json", runs / "test_set_v1.json", runs / "test_set_broad.json",
                 runs / "test_set_hard.json", runs / "validation_set_hard.json", runs / "validation_set_broad.json"):
        assert load_encodings(path)
    from poet.commands.tune import read_space

    spaces = sorted((runs / "tune").glob("*.json"))  # as `poet tune --space` reads them
    assert len(spaces) >= 7 and all(read_space(path) for path in spaces)
    from poet.curricula.parts.sources import load_region

    assert regions and all(load_region(str(path)) for path in regions)
    from poet.commands.bench import policy_goals

    assert policy_goals() == json.loads(goals.read_text()) and policy_goals()["tracking_rates"] == [-0.5, 0.5]


HELP_ALL = """
import contextlib, io, json, sys
from poet.cli import main
out = {}
for command in json.loads(sys.argv[1]):
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        try:
            main(command + ["--help"])
            code = 0
        except SystemExit as stop:
            code = stop.code
    out[" ".join(command)] = [code, buffer.getvalue()]
print(json.dumps(out))
"""


def test_every_sub_command_has_help():
    """Every sub-command's --help, all in one subprocess (one interpreter start, not thirty)."""
    import json
    import subprocess

    from tests.unit.test_layout import sub_commands

    commands = [list(c) for c in sub_commands()]
    done = subprocess.run([sys.executable, "-c", HELP_ALL, json.dumps(commands)], capture_output=True, text=True,
                          cwd=ROOT, timeout=300)
    assert done.returncode == 0, done.stderr
    helps = json.loads(done.stdout)
    assert sorted(helps) == sorted(" ".join(c) for c in commands)
    for command, (code, text) in helps.items():
        assert code == 0 and text.startswith(f"usage: poet {command}"), (command, code, text[:200])


def test_a_run_a_study_or_a_pretraining_being_written_refuses_a_second_writer_in_one_line(tmp_path):
    from tests.helpers import hold_in_another_process

    run, study, pretrain = tmp_path / "run", tmp_path / "study", tmp_path / "pretrain"
    holders = [hold_in_another_process(folder) for folder in (run, study, pretrain)]
    try:
        new = run_poet("run", "random", "--budget", "smoke", "--out", str(run), "--local", "--no-progress")
        tune = run_poet("tune", "random", "--trials", "1", "--budget", "smoke", "--out", str(study))
        pre = run_poet("pretrain", "--iterations", "1", "--out", str(pretrain), "--local", "--no-progress")
    finally:
        for holder in holders:
            holder.kill()
            holder.wait()
    for result, folder in ((new, run), (tune, study), (pre, pretrain)):
        assert result.returncode == 2 and len(result.stderr.strip().splitlines()) == 1, result.stderr
        assert "being written by another poet process" in result.stderr
        assert [path.name for path in folder.iterdir()] == [".poet-lock"]  # nothing written
