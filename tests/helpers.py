"""What the tests share: the project's root, running ``poet`` in a subprocess, the tiny run settings and the
readers of a run's outcome, kills and resumes, a loopback Ray cluster."""

import contextlib
import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def run_poet(*args, cwd=None, timeout=300, env=None):
    """Run the ``poet`` console entry point in a subprocess; returns CompletedProcess."""
    full_env = dict(os.environ)
    full_env.update(env or {})
    return subprocess.run(
        [sys.executable, "-m", "poet", *args],
        capture_output=True,
        text=True,
        cwd=cwd or ROOT,
        timeout=timeout,
        env=full_env,
    )


@contextlib.contextmanager
def made_once(path: Path):
    """Hold an exclusive lock on ``path``'s ``.lock`` file while the caller makes ``path`` if it is missing:
    with the tests spread over processes (pytest-xdist), a shared run is made by the first that needs it and
    read by the others."""
    import fcntl

    path.parent.mkdir(parents=True, exist_ok=True)
    with open(f"{path}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


def shared_folder(tmp_path_factory, name: str) -> Path:
    """A temporary folder that every test process of this session shares (one per session, not per worker)."""
    base = tmp_path_factory.getbasetemp()
    root = base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base
    return root / name


def shared_fixture(tmp_path_factory, name: str, make) -> Path:
    """The folder ``name`` that ``make(folder)`` fills, made once in the session by whichever test process
    needs it first and shared by the others (the fixture of a module whose tests are spread over processes)."""
    import shutil

    folder = shared_folder(tmp_path_factory, name)
    made = folder.with_name(f"{name}.made")
    with made_once(made):
        if not made.is_file():
            shutil.rmtree(folder, ignore_errors=True)
            folder.mkdir(parents=True)
            make(folder)
            made.write_text("")
    return folder


def run_tiny(folder, algorithm, *extra):
    """``poet run ALGORITHM`` at the tiny test budget (``test_curricula_runs.TINY``) into ``folder/ALGORITHM``,
    in a subprocess without Ray; fails the test if it does not finish.  Returns the run directory."""
    import json

    config = folder / "tiny.json"
    config.write_text(json.dumps(TINY))
    out = folder / algorithm
    result = run_poet("run", algorithm, "--out", str(out), "--config", str(config), "--local", "--no-progress", *extra)
    assert result.returncode == 0, result.stderr
    return out


def ray_start(env, *args) -> None:
    """``ray start ARGS`` with ``env`` (a loopback node of a test cluster); one retry, since a loaded machine
    can make a node miss its registration deadline."""
    import time

    ray = [str(Path(sys.executable).parent / "ray")]
    for _ in range(2):
        done = subprocess.run(ray + ["start", *args], capture_output=True, text=True, env=env, timeout=180)
        if done.returncode == 0:
            return
        time.sleep(5)
    raise AssertionError(f"ray start {' '.join(args)} failed:\n{done.stdout[-2000:]}\n{done.stderr[-2000:]}")


@contextlib.contextmanager
def loopback_cluster(port: str, *, second_node: bool = False):
    """A Ray cluster on loopback addresses only: a head on 127.0.0.2 (and a second node on 127.0.0.3), one CPU
    each; yields the head's address and kills what it started."""
    import shutil
    import tempfile

    temp_dir = tempfile.mkdtemp(prefix="rayt", dir="/tmp")  # short: Ray's socket paths have a length limit
    # poet.learner.workers sets RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0 in this process (a local Ray then stays on
    # 127.0.0.1); `ray start` of a second node refuses to run with it, so the cluster's nodes get 1.
    env = dict(os.environ, RAY_AUTH_MODE="disabled", RAY_USAGE_STATS_ENABLED="0", RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER="1")
    try:
        ray_start(env, "--head", "--node-ip-address=127.0.0.2", f"--port={port}", "--num-cpus=1",
                  "--include-dashboard=false", "--disable-usage-stats", f"--temp-dir={temp_dir}")
        if second_node:
            ray_start(env, f"--address=127.0.0.2:{port}", "--node-ip-address=127.0.0.3", "--num-cpus=1")
        yield f"127.0.0.2:{port}"
    finally:
        kill_processes_mentioning(temp_dir)
        shutil.rmtree(temp_dir, ignore_errors=True)


def kill_processes_mentioning(text: str) -> None:
    """SIGKILL every process of this user whose command line contains ``text`` (a test cluster's temp dir)."""
    import signal

    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            command = (entry / "cmdline").read_bytes().decode(errors="replace")
        except OSError:
            continue
        if text in command:
            try:
                os.kill(int(entry.name), signal.SIGKILL)
            except OSError:
                pass


def _builtin_algorithms() -> tuple:
    from poet.curricula.interface.registry import BUILTIN  # the one list of the built-in teachers

    return tuple(BUILTIN)


ALGORITHMS = _builtin_algorithms()


# Short episodes and tiny populations; the criterion's bounds fit 30-step episodes (scores ~1-3), and so do
# the levels' and the ramp's distances (a few cm in 0.5 s), so that they move in a tiny run.
TINY = {"budget_env_steps": 2500, "episode_steps": 30, "population": 2, "children": 3, "ars_steps": 1,
        "eval_episodes": 1, "ars": {"directions": 2, "top_directions": 1}, "test_every": 2, "test_episodes": 1,
        "test_terrain_seeds": 1, "transfer_every": 1, "mc_lower": -5.0, "mc_upper": 5.0,
        "levels_promote_m": 0.005, "levels_demote_m": -1.0, "ramp_success_m": 0.005, "ramp_step": 0.25,
        "test_set_file": "tests/data/test_set_tiny.json", "broad_test_set_file": "tests/data/test_set_broad_tiny.json",
        "broad_test_terrains": 1}


# The teachers' own sections: buffers, fits and queues small enough to replay, fit and decide within a tiny run
# (apart from TINY, since a sweep refuses sections for algorithms it does not run).
TINY_SECTIONS = {"plr": {"buffer_size": 3}, "accel": {"buffer_size": 3},
                 "alp-gmm": {"fit_every": 4, "max_components": 3}, "adr": {"queue_length": 2},
                 "sfl": {"refresh_every": 1, "keep": 2}}


def rows(path):
    with open(path, newline="") as stream:
        return list(csv.DictReader(stream))


def run_outcome(run_dir) -> dict:
    """Everything a run produced except wall-clock times."""
    metrics = [{k: v for k, v in row.items() if k != "wall_time_s"} for row in rows(run_dir / "metrics.csv")]
    with np.load(run_dir / "checkpoint.npz", allow_pickle=False) as data:
        state = json.loads(str(data["state"]))
        arrays = {k: data[k].tobytes() for k in data.files if k != "state"}
    state.pop("wall_time")
    agents = {}
    for path in sorted((run_dir / "agents").glob("*.npz")):
        with np.load(path, allow_pickle=False) as data:
            agents[path.name] = data["params"].tobytes()
    progress = rows(run_dir / "progress.csv") if (run_dir / "progress.csv").exists() else None
    transfers = rows(run_dir / "transfers.csv") if (run_dir / "transfers.csv").exists() else None
    return {"metrics": metrics, "test": rows(run_dir / "test.csv"), "archive": rows(run_dir / "archive.csv"),
            "progress": progress, "transfers": transfers,
            "state": json.dumps(state, sort_keys=True), "arrays": arrays, "agents": agents}


def fingerprint(run_dir) -> dict:
    """A hash of each part of what a run produced except wall-clock times (``run_outcome``), so that a
    mismatch names the part that changed."""
    import hashlib

    parts = {}
    for key, value in run_outcome(run_dir).items():
        digest = hashlib.sha256()
        if key in ("arrays", "agents"):
            for name in sorted(value):
                digest.update(name.encode() + hashlib.sha256(value[name]).digest())
        else:
            digest.update(json.dumps(value, sort_keys=True).encode())
        parts[key] = digest.hexdigest()[:16]
    return parts


# The fingerprints of each algorithm's tiny run at seed 3: a change that is not meant to change what runs
# produce leaves them as they are, on any machine and wherever the project is checked out.  tests/make_fingerprints.py
# writes them anew, on purpose only, when a change is meant to change what runs produce.
FINGERPRINTS = ROOT / "tests" / "data" / "run_fingerprints.json"


def kill_after_two_iterations(command, out, env=None) -> None:
    """Start ``command`` (a run into ``out``; ``env`` added to the environment) and SIGKILL it once
    ``metrics.csv`` has two rows."""
    import os

    process = subprocess.Popen(command, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                               env={**os.environ, **(env or {})})
    deadline = time.time() + 120
    while time.time() < deadline and process.poll() is None:
        if (out / "metrics.csv").exists() and len(rows(out / "metrics.csv")) >= 2:
            break
        time.sleep(0.05)
    process.send_signal(signal.SIGKILL)
    process.wait()
    assert process.returncode == -signal.SIGKILL  # killed mid-run: a run that had ended would test no resume


def rewrite(path, **changes):
    with np.load(path, allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}
    metadata = json.loads(str(arrays["metadata"]))
    for key, value in changes.items():
        if key in metadata:
            metadata[key] = value
        else:
            arrays[key] = value
    arrays["metadata"] = np.array(json.dumps(metadata))
    np.savez(path, **arrays)


# The pre-training config of the tests: tiny episodes and populations.
TINY_PRETRAIN = {
    "episode_steps": 60,
    "snapshot_every": 2,
    "warmup_episodes": 2,
    "eval_episodes": 1,
    "ars": {"directions": 3, "top_directions": 2, "step_size": 0.02, "noise": 0.03, "select_first": True,
            "first_directions": 4},
}


def event_scalars(run_dir, *, leave_out=("time/",)) -> dict:
    """A run's TensorBoard scalars as TensorBoard's own reader gives them (a resumed run's purge honoured):
    {tag: [(step, value), ...]}, the tags starting with ``leave_out`` (wall-clock times) left out."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    reader = EventAccumulator(str(run_dir), size_guidance={"scalars": 0, "images": 0})
    reader.Reload()
    return {tag: [(event.step, event.value) for event in reader.Scalars(tag)]
            for tag in reader.Tags()["scalars"] if not tag.startswith(tuple(leave_out))}


def event_images(run_dir) -> dict:
    """{tag: [step, ...]} of a run's TensorBoard images."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    reader = EventAccumulator(str(run_dir), size_guidance={"scalars": 0, "images": 0})
    reader.Reload()
    return {tag: [event.step for event in reader.Images(tag)] for tag in reader.Tags()["images"]}


_HOLD = "import sys, time\nfrom poet.records.rundir import held\nwith held(sys.argv[1]):\n" \
        "    print('held', flush=True)\n    time.sleep(600)\n"


def hold_in_another_process(folder) -> subprocess.Popen:
    """A process that holds ``folder`` as a writer does (``poet.records.rundir.held``) until it is killed."""
    holder = subprocess.Popen([sys.executable, "-c", _HOLD, str(folder)], cwd=ROOT, stdout=subprocess.PIPE, text=True)
    assert holder.stdout.readline().strip() == "held"
    return holder
