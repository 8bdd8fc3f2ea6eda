import os
import subprocess
import sys
from pathlib import Path

import pytest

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


@pytest.fixture(scope="module")
def flat_env():
    from envs import A1TerrainEnv

    env = A1TerrainEnv()
    yield env
    env.close()
