import contextlib
import os
import subprocess
import sys
from pathlib import Path

import pytest

from envs import libm

ROOT = Path(__file__).resolve().parent.parent


def pytest_configure(config):
    """Start the tests again with glibc's maths pinned, as every `poet` command is (envs.libm): what a test
    computes in this process is then what the commands it starts compute.  Capture is suspended first, so that
    the started-again process writes to the terminal, not to this one's capture files."""
    if libm.is_pinned() or libm.already_started_again() or not libm.uses_glibc():
        return
    capture = config.pluginmanager.getplugin("capturemanager")
    if capture is not None:
        capture.suspend_global_capture(in_=True)
    libm.pin_by_reexec()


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


@pytest.fixture(scope="module")
def flat_env():
    from envs import A1TerrainEnv

    env = A1TerrainEnv()
    yield env
    env.close()


def run_tiny(folder, algorithm, *extra):
    """``poet run ALGORITHM`` at the tiny test budget (``test_curricula_runs.TINY``) into ``folder/ALGORITHM``,
    in a subprocess without Ray; fails the test if it does not finish.  Returns the run directory."""
    import json

    from tests.test_curricula_runs import TINY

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
    # poet.workers sets RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0 in this process (a local Ray then stays on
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
