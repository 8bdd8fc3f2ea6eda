"""The robustness suite: levels checked, cases and draws fixed, a tiny suite end to end, any worker count."""

import csv
import re

import numpy as np
import pytest

from poet.commands.robustness import RobustnessError, cases, check_levels, episode_draws, policy_labels
from policies import PRETRAINED_FLAT
from tests.helpers import run_poet


def test_levels_outside_what_the_env_accepts_are_refused():
    assert check_levels("payload", [0, 2.5]) == (0.0, 2.5)
    for test, levels, message in [("payload", [-1], "outside"), ("friction", [0.0], "above 0"),
                                  ("roughness", [1.2], "in [0, 1]"), ("push", [float("nan")], "finite"),
                                  ("wind", [1], "unknown test"), ("push", [], "finite")]:
        with pytest.raises(RobustnessError, match=re.escape(message)):
            check_levels(test, levels)


def test_cases_and_draws():
    suite = cases({"roughness": (0.0, 0.6), "friction": (0.3,), "payload": (4.0,), "push": (2000.0,)})
    rough = [c for c in suite if c.test == "roughness" and c.level == 0.6]
    assert {c.variant for c in rough} == {"mountains", "steps", "hills", "stairs"}
    steps = next(c for c in rough if c.variant == "steps")
    assert steps.encoding == (0.0, 0.0, 0.6, 0.5, 0.0, 0.0, 0.0, 0.0)
    assert all(c.encoding == (0.0,) * 8 for c in suite if c.test == "roughness" and c.level == 0.0)
    friction = next(c for c in suite if c.test == "friction")
    assert friction.settings == {"randomize_friction": False, "foot_friction": 0.3}
    draws = episode_draws(3, 5)
    assert draws == episode_draws(3, 5) and draws != episode_draws(4, 5)
    assert all(1.0 <= d["push_time"] <= 6.0 and np.hypot(*d["push_direction"][:2]) == pytest.approx(1.0) for d in draws)


def test_policies_with_the_same_file_name_get_distinct_labels(tmp_path):
    # Two runs' agents are both agents/generalist.npz: the labels go up to the folder that differs.
    first, second = tmp_path / "og" / "seed_0" / "agents", tmp_path / "random" / "seed_0" / "agents"
    assert policy_labels([PRETRAINED_FLAT, first / "generalist.npz", second / "generalist.npz"]) == [
        "a1_flat", "og/seed_0/agents/generalist", "random/seed_0/agents/generalist"]
    with pytest.raises(RobustnessError, match="more than once"):
        policy_labels([first / "generalist.npz", first / ".." / "agents" / "generalist.npz"])


@pytest.mark.slow
def test_a_tiny_suite_gives_the_same_rows_on_one_and_two_workers(tmp_path):
    copy = tmp_path / "other.npz"
    copy.write_bytes(PRETRAINED_FLAT.read_bytes())
    outputs = []
    for workers in ("1", "2"):
        out = tmp_path / f"suite_{workers}"
        result = run_poet("robustness", "--policy", str(PRETRAINED_FLAT), "--policy", str(copy), "--out", str(out),
                          "--tests", "push,payload", "--levels", "push=0,6000", "--levels", "payload=0,8",
                          "--episodes", "2", "--workers", workers, timeout=600)
        assert result.returncode == 0, result.stderr
        with open(out / "robustness.csv", newline="") as stream:
            rows = list(csv.DictReader(stream))
        outputs.append(rows)
        assert (out / "robustness_push.png").stat().st_size > 10_000 and (out / "robustness_payload.png").is_file()
    rows = outputs[0]
    assert outputs[0] == outputs[1]
    assert len(rows) == 2 * (2 + 2) * 2  # policies x levels x episodes
    # The same file under two names acts the same; level 0 of both tests is the same flat episode.
    by = {(r["policy"], r["test"], r["level"], r["episode"]): r["distance_m"] for r in rows}
    assert all(by[("a1_flat", t, l, e)] == by[("other", t, l, e)] for (_, t, l, e) in by)
    assert by[("a1_flat", "push", "0.0", "0")] == by[("a1_flat", "payload", "0.0", "0")]
    # 6000 N or 8 kg changes the episode.
    assert by[("a1_flat", "push", "6000.0", "0")] != by[("a1_flat", "push", "0.0", "0")]


def test_bad_input_is_one_line(tmp_path):
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"junk")
    taken = tmp_path / "taken"
    taken.mkdir()
    (taken / "keep.txt").write_text("mine")
    for args, message in [(["--policy", str(junk), "--out", str(tmp_path / "a")], "not a readable .npz"),
                          (["--policy", str(PRETRAINED_FLAT), "--out", str(taken)], "not empty"),
                          (["--policy", str(PRETRAINED_FLAT), "--out", str(tmp_path / "b"), "--tests", "wind"],
                           "unknown test"),
                          (["--policy", str(PRETRAINED_FLAT), "--out", str(tmp_path / "c"), "--tests", "payload",
                            "--levels", "payload=-2"], "outside what the env accepts")]:
        result = run_poet("robustness", *args, "--local")
        lines = [line for line in result.stderr.splitlines() if line.startswith("poet:")]
        assert result.returncode == 2 and len(lines) == 1 and message in lines[0], (args, result.stderr)
    assert (taken / "keep.txt").read_text() == "mine" and not (tmp_path / "a").exists()
