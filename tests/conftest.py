"""pytest's hooks and fixtures; what the tests share otherwise is in tests/helpers.py."""

import pytest

from envs import libm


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


@pytest.fixture(scope="module")
def flat_env():
    from envs import A1TerrainEnv

    env = A1TerrainEnv()
    yield env
    env.close()


def pytest_collection_modifyitems(config, items):
    """The slow tests first, each folder and module in its order otherwise: spread over test processes
    (pytest-xdist), the long ones then start early and the session does not end with one process busy on
    them while the others are idle."""
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)
