import hashlib
import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from policies import load_policy
from tests.helpers import ROOT, event_scalars, loopback_cluster, rows, run_poet
from tests.helpers import TINY_PRETRAIN as TINY


@pytest.fixture
def tiny_config(tmp_path):
    path = tmp_path / "tiny.json"
    path.write_text(json.dumps(TINY))
    return path


def metrics_rows(run_dir):
    return rows(run_dir / "metrics.csv")


def tree_digest(folder):
    digest = hashlib.sha256()
    for path in sorted(folder.rglob("*")):
        if path.is_file():
            digest.update(path.name.encode() + path.read_bytes())
    return digest.hexdigest()


def test_pretrain_writes_a_run_and_evaluate_reads_it(tmp_path, tiny_config):
    out = tmp_path / "run"
    result = run_poet("pretrain", "--out", str(out), "--iterations", "3", "--local", "--no-progress",
                      "--config", str(tiny_config), "--seed", "4")
    assert result.returncode == 0, result.stderr
    rows = metrics_rows(out)
    assert [int(r["iteration"]) for r in rows] == [0, 1, 2]
    assert all(int(r["env_steps"]) > 0 for r in rows)
    assert int(rows[-1]["env_steps"]) > int(rows[0]["env_steps"])
    params, _, metadata = load_policy(out / "final.npz")
    assert metadata["seed"] == 4 and metadata["iteration"] == 3 and metadata["config"]["episode_steps"] == 60
    assert np.linalg.norm(params) > 0
    load_policy(out / "best.npz")
    assert sorted(p.name for p in (out / "snapshots").iterdir()) == ["iteration_00002.npz"]

    evaluation = run_poet("evaluate", "--policy", str(out / "final.npz"), "--episodes", "2", "--json")
    assert evaluation.returncode == 0, evaluation.stderr
    report = json.loads(evaluation.stdout)
    assert set(report["summary"]) >= {"mean_distance_m", "falls", "episodes", "mean_reward"}
    assert report["summary"]["episodes"] == 2 and len(report["episodes"]) == 2
    assert {"distance_m", "fell", "steps", "reward"} <= set(report["episodes"][0])

    table = run_poet("evaluate", "--policy", str(out / "final.npz"), "--episodes", "1", "--pushes",
                     "--push-force", "500", "--push-time", "1.0", "--friction", "0.6")
    assert table.returncode == 0, table.stderr
    assert "summary: mean distance" in table.stdout

    plot = run_poet("plot", "pretrain", "--metrics", str(out / "metrics.csv"), "--out", str(tmp_path / "curve.png"))
    assert plot.returncode == 0, plot.stderr
    assert (tmp_path / "curve.png").read_bytes()[:4] == b"\x89PNG"
    bad_plot = run_poet("plot", "pretrain", "--metrics", str(tmp_path / "none.csv"), "--out", str(tmp_path / "x.png"))
    assert bad_plot.returncode == 2 and "cannot read metrics file" in bad_plot.stderr

    # The run directory is never overwritten without --resume.
    before = tree_digest(out)
    again = run_poet("pretrain", "--out", str(out), "--iterations", "1", "--local", "--config", str(tiny_config))
    assert again.returncode == 2 and "not empty" in again.stderr and "Traceback" not in again.stderr
    assert tree_digest(out) == before


def test_pretraining_from_zero_with_foot_contacts_writes_a_policy_that_reads_them(tmp_path):
    config = tmp_path / "contacts.json"
    config.write_text(json.dumps({**TINY, "foot_contacts": True}))
    out = tmp_path / "run"
    result = run_poet("pretrain", "--out", str(out), "--iterations", "2", "--local", "--no-progress",
                      "--config", str(config), "--seed", "4")
    assert result.returncode == 0, result.stderr
    params, stats, metadata = load_policy(out / "final.npz")
    assert metadata["observation_version"] == "a1-pmtg-obs-v3-contacts" and stats.size == 47
    assert stats.count > 0 and 0.0 < stats.mean[43:].max() <= 1.0  # the warm-up's episodes counted the contacts
    assert json.loads((out / "run.json").read_text())["observation_version"] == "a1-pmtg-obs-v3-contacts"
    evaluation = run_poet("evaluate", "--policy", str(out / "final.npz"), "--episodes", "1", "--json")
    assert evaluation.returncode == 0, evaluation.stderr


def test_resume_after_a_kill_equals_an_uninterrupted_run(tmp_path, tiny_config):
    straight = tmp_path / "straight"
    result = run_poet("pretrain", "--out", str(straight), "--iterations", "10", "--local", "--no-progress",
                      "--config", str(tiny_config))
    assert result.returncode == 0, result.stderr

    killed = tmp_path / "killed"
    command = [sys.executable, "-m", "poet", "pretrain", "--out", str(killed), "--iterations", "10", "--local",
               "--no-progress", "--config", str(tiny_config)]
    process = subprocess.Popen(command, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while time.time() < deadline:
        rows = metrics_rows(killed) if (killed / "metrics.csv").exists() else []
        if len(rows) >= 2:
            break
        time.sleep(0.01)
    process.send_signal(signal.SIGKILL)
    process.wait()
    assert process.returncode == -signal.SIGKILL
    assert not (killed / "final.npz").exists()  # killed mid-run, not after it
    assert 2 <= len(metrics_rows(killed)) < 10

    resumed = run_poet("pretrain", "--out", str(killed), "--iterations", "10", "--local", "--no-progress", "--resume")
    assert resumed.returncode == 0, resumed.stderr
    a, a_stats, _ = load_policy(straight / "final.npz")
    b, b_stats, _ = load_policy(killed / "final.npz")
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(a_stats.m2, b_stats.m2)
    drop_time = lambda rows: [{k: v for k, v in r.items() if k != "wall_time_s"} for r in rows]
    assert drop_time(metrics_rows(straight)) == drop_time(metrics_rows(killed))
    # The event files: the metrics at their env steps, the resumed run's with no step twice and none missing.
    events = event_scalars(killed)
    assert events == event_scalars(straight)
    assert [step for step, _ in events["eval/distance_m"]] == [int(row["env_steps"]) for row in metrics_rows(straight)]
    assert [value for _, value in events["eval/distance_m"]] == pytest.approx(
        [float(row["eval_distance_m"]) for row in metrics_rows(straight)], abs=1e-6)


def test_second_phase_starts_from_a_policy_file(tmp_path, tiny_config):
    first = tmp_path / "first"
    assert run_poet("pretrain", "--out", str(first), "--iterations", "2", "--local", "--no-progress",
                    "--config", str(tiny_config)).returncode == 0
    start, start_stats, _ = load_policy(first / "final.npz")
    second = tmp_path / "second"
    config = tmp_path / "phase2.json"
    config.write_text(json.dumps({**TINY, "strong_push_probability": 0.5, "snapshot_every": 1}))
    result = run_poet("pretrain", "--out", str(second), "--iterations", "1", "--local", "--no-progress",
                      "--config", str(config), "--init", str(first / "final.npz"))
    assert result.returncode == 0, result.stderr
    params, stats, metadata = load_policy(second / "final.npz")
    # One ordinary ARS step away from the start (select_first's jump to a random network does not
    # apply: that would leave params nearly orthogonal to start), normaliser carried on.
    cosine = params @ start / (np.linalg.norm(params) * np.linalg.norm(start))
    assert not np.array_equal(params, start) and cosine > 0.8
    assert stats.count > start_stats.count
    assert metadata["init_policy"]["path"] == str(first / "final.npz")
    assert metadata["init_policy"]["metadata"]["iteration"] == 2
    assert metadata["config"]["strong_push_probability"] == 0.5
    # A resumed second phase no longer needs the start file.
    (first / "final.npz").rename(tmp_path / "moved.npz")
    resumed = run_poet("pretrain", "--out", str(second), "--iterations", "2", "--local", "--no-progress", "--resume")
    assert resumed.returncode == 0, resumed.stderr
    assert load_policy(second / "final.npz")[2]["init_policy"]["metadata"]["iteration"] == 2

    missing = run_poet("pretrain", "--out", str(tmp_path / "third"), "--local", "--init", str(tmp_path / "no.npz"))
    assert missing.returncode == 2 and "does not exist" in missing.stderr and "Traceback" not in missing.stderr
    assert not (tmp_path / "third").exists()
    both = run_poet("pretrain", "--out", str(second), "--local", "--resume", "--init", str(tmp_path / "moved.npz"))
    assert both.returncode == 2 and "--init starts a new run" in both.stderr


def test_bad_configs_and_resumes_are_one_line_errors(tmp_path, tiny_config):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"ars": {"directionz": 4}}))
    result = run_poet("pretrain", "--out", str(tmp_path / "a"), "--local", "--config", str(bad))
    assert result.returncode == 2 and "unknown config bad.json.ars key(s) ['directionz']" in result.stderr
    bad.write_text(json.dumps({"iteratons": 4}))
    result = run_poet("pretrain", "--out", str(tmp_path / "a"), "--local", "--config", str(bad))
    assert result.returncode == 2 and "iteratons" in result.stderr
    result = run_poet("pretrain", "--out", str(tmp_path / "nothing"), "--local", "--resume")
    assert result.returncode == 2 and "no run to resume" in result.stderr
    for result in (
        run_poet("evaluate", "--policy", str(tmp_path / "missing.npz")),
        run_poet("evaluate", "--policy", str(bad)),
    ):
        assert result.returncode == 2 and "Traceback" not in result.stderr
        assert len([line for line in result.stderr.splitlines() if line.startswith("poet:")]) == 1
    assert not (tmp_path / "a").exists()


def test_run_of_the_old_observation_layout_is_not_resumed(tmp_path, tiny_config):
    out = tmp_path / "run"
    assert run_poet("pretrain", "--out", str(out), "--iterations", "1", "--local", "--no-progress",
                    "--config", str(tiny_config)).returncode == 0
    run = json.loads((out / "run.json").read_text())
    assert run["observation_version"] == "a1-pmtg-obs-v3"
    del run["observation_version"]  # as runs from before it was recorded
    (out / "run.json").write_text(json.dumps(run))
    before = tree_digest(out)
    result = run_poet("pretrain", "--out", str(out), "--iterations", "2", "--local", "--no-progress", "--resume")
    assert result.returncode == 2 and "'a1-pmtg-obs-v1'" in result.stderr and "poet policy migrate" in result.stderr
    assert tree_digest(out) == before


def test_pretrain_through_ray(tmp_path, tiny_config):
    out = tmp_path / "ray_run"
    result = run_poet("pretrain", "--out", str(out), "--iterations", "1", "--workers", "2", "--no-progress",
                      "--config", str(tiny_config))
    assert result.returncode == 0, result.stderr
    assert len(metrics_rows(out)) == 1


def test_cluster_on_loopback(tmp_path, tiny_config):
    """A head on 127.0.0.2, a second node on 127.0.0.3, and ``poet pretrain --address``; loopback only."""
    with loopback_cluster("6391", second_node=True) as address:
        out = tmp_path / "cluster_run"
        result = run_poet("pretrain", "--out", str(out), "--iterations", "1", "--no-progress", "--config",
                          str(tiny_config), "--address", address, env={"RAY_AUTH_MODE": "disabled"})
        assert result.returncode == 0, result.stderr
        assert len(metrics_rows(out)) == 1
