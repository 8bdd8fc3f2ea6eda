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
