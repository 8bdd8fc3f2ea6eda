"""The same seed gives the same files whatever BLAS kernel, NumPy vector code and glibc maths variant a CPU gets.

Other CPUs are simulated on this one: OpenBLAS told to use older kernels
(``OPENBLAS_CORETYPE``), NumPy told to forget its newest vector extensions
(``NPY_DISABLE_CPU_FEATURES``), glibc told to choose another maths variant
(``GLIBC_TUNABLES``), and, where ``qemu-x86_64`` is installed, a CPU without
AVX and FMA emulated whole.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np
import pytest

from envs import libm, portable_math
from tests.helpers import FINGERPRINTS, ROOT, TINY, TINY_PRETRAIN, TINY_SECTIONS, fingerprint, ray_start, run_poet

# Kernel selections this CPU can run, each as another machine would pick them.
SELECTIONS = {
    "default": {},
    "openblas-prescott": {"OPENBLAS_CORETYPE": "Prescott"},
    "openblas-sandybridge": {"OPENBLAS_CORETYPE": "Sandybridge"},
    "numpy-without-x86-v3": {"NPY_DISABLE_CPU_FEATURES": "X86_V3"},
    "glibc-without-fma": {"GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX2,-FMA"},
    "all-older": {"OPENBLAS_CORETYPE": "Prescott", "NPY_DISABLE_CPU_FEATURES": "X86_V3",
                  "GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX2,-FMA"},
}
# Variables by which a machine forces a kernel choice instead of letting the library detect its CPU.
KERNEL_CHOICES = ("OPENBLAS_CORETYPE", "NPY_DISABLE_CPU_FEATURES", "NPY_ENABLE_CPU_FEATURES", "GLIBC_TUNABLES")
EVALUATE = ["evaluate", "--policy", "policies/pretrained/a1_flat.npz", "--encoding", "0.5,0.5,0.3,0.4,0.4,0.5,0.2,0.5",
            "--episodes", "2", "--pushes", "--json"]


def unpinned_fingerprint(extra_env: dict) -> str:
    """The fingerprint of a plain Python process (no re-exec) started with ``extra_env``."""
    env = {k: v for k, v in os.environ.items() if k not in ("GLIBC_TUNABLES", libm.REEXEC_MARK)}
    env.update(extra_env)
    done = subprocess.run([sys.executable, "-c", "from envs import libm; print(libm.fingerprint(), libm.is_pinned())"],
                          capture_output=True, text=True, cwd=ROOT, env=env, timeout=60, check=True)
    fingerprint, pinned = done.stdout.split()
    return fingerprint, pinned == "True"


# ------------------------------------------------------------------ the arithmetic itself
def test_matvec_adds_the_rows_first_to_last():
    rng = np.random.default_rng(0)
    weights_t, x = rng.normal(size=(51, 64)), rng.normal(size=51)
    expected = []
    for j in range(64):
        total = weights_t[0, j] * x[0]
        for i in range(1, 51):
            total = total + weights_t[i, j] * x[i]
        expected.append(total)
    assert portable_math.matvec(weights_t, x).tobytes() == np.array(expected).tobytes()
    assert portable_math.dot([1e16, 1.0, -1e16], [1.0, 1.0, 1.0]) == 1.0  # exactly rounded, unlike a plain sum
    assert portable_math.rotate_transposed(np.eye(3)[[1, 2, 0]], [1.0, 2.0, 3.0]).tolist() == [3.0, 1.0, 2.0]


def test_transcendentals_are_the_c_librarys_and_total():
    import math

    x = np.array([-800.0, -1.5, 0.0, 0.3, 800.0, np.nan])
    assert portable_math.exp(x)[:4].tolist() == [math.exp(v) for v in x[:4]]
    assert portable_math.exp(x)[4] == np.inf and np.isnan(portable_math.exp(x)[5])
    assert portable_math.tanh(x)[:5].tolist() == [math.tanh(v) for v in x[:5]]
    assert portable_math.sigmoid(np.array([-800.0, 0.0]))[1] == 0.5
    assert portable_math.log(np.array([0.0, -1.0, 1.0]))[0] == -np.inf


def test_the_compiled_step_gives_the_bits_of_the_numpy_one():
    from policies.network import NUM_PARAMETERS, GRUPolicy, _forward
    from policies.normalizer import Normalizer, RunningStats

    if _forward is None:
        pytest.skip("policies._forward is not built")
    rng = np.random.default_rng(5)
    params = rng.normal(0, 0.3, NUM_PARAMETERS)
    stats = RunningStats(count=10, mean=rng.normal(size=43), m2=rng.uniform(1, 5, 43))
    compiled, numpy_path = GRUPolicy(params, Normalizer(stats)), GRUPolicy(params, Normalizer(stats), compiled=False)
    assert compiled.compiled and not numpy_path.compiled
    for _ in range(50):
        observation = rng.normal(size=43).astype(np.float32)
        assert compiled.act(observation).tobytes() == numpy_path.act(observation).tobytes()
    assert compiled.hidden.tobytes() == numpy_path.hidden.tobytes()


def test_the_shipped_policy_acts_within_rounding_of_the_blas_arithmetic():
    """Against the step as it was computed before (``@`` and NumPy's tanh): the same policy, 1e-14 apart."""
    from policies import PRETRAINED_FLAT, load_policy
    from policies.network import HIDDEN_SIZE, GRUPolicy, unflatten
    from policies.normalizer import Normalizer

    params, stats, _ = load_policy(PRETRAINED_FLAT)
    w, normalizer = unflatten(params), Normalizer(stats)
    policy, h = GRUPolicy(params, normalizer), np.zeros(HIDDEN_SIZE)
    rng = np.random.default_rng(1)
    worst = 0.0
    for _ in range(200):
        observation = (stats.mean + np.sqrt(stats.variance) * rng.normal(size=43)).astype(np.float32)
        x = normalizer.normalize(observation)
        from_input = w["gru_input"] @ x[:29]
        gates = 1.0 / (1.0 + np.exp(-(from_input[:16] + w["gru_hidden"][:16] @ h)))
        candidate = np.tanh(from_input[16:] + w["gru_hidden"][16:] @ (gates[8:] * h))
        h = (1.0 - gates[:8]) * h + gates[:8] * candidate
        y = np.tanh(w["mlp_1"] @ np.tanh(w["mlp_0"] @ np.concatenate([h, x])))
        worst = max(worst, float(np.abs(np.tanh(w["mlp_2"] @ y) - policy.act(observation)).max()))
    assert worst < 1e-14


# ------------------------------------------------------------------ glibc's maths
def test_tunables_keep_the_users_others_and_replace_hwcaps():
    assert libm.pinned_tunables(None) == libm.PINNED_TUNABLE
    merged = libm.pinned_tunables("glibc.malloc.arena_max=2:glibc.cpu.hwcaps=-AVX2")
    assert merged == f"{libm.PINNED_TUNABLE}:glibc.malloc.arena_max=2"


def test_a_process_pins_itself_by_starting_again_once():
    code = "import os; from envs import libm; print('start'); libm.pin_by_reexec(); print(libm.is_pinned())"
    env = {k: v for k, v in os.environ.items() if k not in ("GLIBC_TUNABLES", libm.REEXEC_MARK)}
    env["GLIBC_TUNABLES"] = "glibc.malloc.arena_max=4"  # a user's own tunable, kept
    done = subprocess.run([sys.executable, "-c", code + "; print(os.environ['GLIBC_TUNABLES'])"], capture_output=True,
                          text=True, cwd=ROOT, env=env, timeout=60)
    assert done.stdout.split() == ["start", "start", "True", f"{libm.PINNED_TUNABLE}:glibc.malloc.arena_max=4"]


def test_this_process_and_a_pinned_one_agree_and_the_pin_is_what_makes_them():
    assert libm.is_pinned()  # conftest started the tests pinned
    pinned, is_pinned = unpinned_fingerprint({"GLIBC_TUNABLES": libm.PINNED_TUNABLE})
    assert is_pinned and pinned == libm.fingerprint()
    native, is_pinned = unpinned_fingerprint({})
    assert not is_pinned
    if native == pinned:
        pytest.skip("this CPU has no FMA: glibc's default maths variant is the pinned one")
    assert native != pinned


# ------------------------------------------------------------------ whole commands
def selection_env(selection: str) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("GLIBC_TUNABLES", libm.REEXEC_MARK)}
    env.update(SELECTIONS[selection])
    return env


def run_clean(*args, selection: str, timeout=600):
    return subprocess.run([sys.executable, "-m", "poet", *args], capture_output=True, text=True, cwd=ROOT,
                          timeout=timeout, env=selection_env(selection))


def test_an_evaluation_prints_the_same_bytes_under_every_kernel_selection():
    outputs = {}
    for selection in SELECTIONS:
        done = run_clean(*EVALUATE, selection=selection)
        assert done.returncode == 0, done.stderr
        outputs[selection] = done.stdout
    assert len(set(outputs.values())) == 1, {name: text[:200] for name, text in outputs.items()}


@pytest.mark.slow
@pytest.mark.parametrize("algorithm", ["open-poet", "alp-gmm"])
def test_a_tiny_curriculum_run_leaves_the_same_files_under_other_kernels(tmp_path, algorithm):
    # The stored fingerprints were made with this machine's default kernels.
    config = tmp_path / "tiny.json"
    config.write_text(json.dumps({**TINY, **TINY_SECTIONS}))
    for selection in ("all-older", "openblas-sandybridge"):
        out = tmp_path / selection
        done = run_clean("run", algorithm, "--out", str(out), "--config", str(config), "--local", "--no-progress",
                         "--seed", "3", selection=selection)
        assert done.returncode == 0, done.stderr
        assert json.loads((out / "run.json").read_text())["arithmetic"]["libm_pinned"]
        assert fingerprint(out) == json.loads(FINGERPRINTS.read_text())[algorithm], selection


def test_pretraining_from_the_shipped_policy_ends_with_the_same_parameters(tmp_path):
    tiny_config = tmp_path / "tiny.json"
    tiny_config.write_text(json.dumps(TINY_PRETRAIN))
    finals = {}
    for selection in ("default", "all-older"):
        out = tmp_path / selection
        done = run_clean("pretrain", "--out", str(out), "--iterations", "2", "--config", str(tiny_config), "--local",
                         "--no-progress", "--init", "policies/pretrained/a1_flat.npz", selection=selection)
        assert done.returncode == 0, done.stderr
        with np.load(out / "final.npz", allow_pickle=False) as data:
            finals[selection] = {key: data[key].tobytes() for key in data.files if key != "metadata"}
    assert finals["default"] == finals["all-older"]


def test_a_worker_that_computes_otherwise_is_refused():
    """A Ray worker whose glibc maths is not the driver's: one line naming it, no episode run."""
    native, _ = unpinned_fingerprint({})
    if native == libm.fingerprint():
        pytest.skip("this CPU has no FMA: an unpinned worker computes as a pinned one")
    script = (
        "import ray\n"
        "from poet.learner.workers import RayPool\n"
        "from envs.libm import LibmMismatch\n"
        "ray.init(num_cpus=1, include_dashboard=False, _node_ip_address='127.0.0.1', log_to_driver=False,\n"
        "         runtime_env={'env_vars': {'GLIBC_TUNABLES': 'glibc.cpu.hwcaps=-AVX512F'}})\n"
        "try:\n"
        "    RayPool(1)\n"
        "except LibmMismatch as error:\n"
        "    print('refused:', error)\n"
    )
    env = dict(os.environ, RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER="0", RAY_USAGE_STATS_ENABLED="0")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=ROOT, env=env, timeout=180)
    assert "refused: the Ray worker on" in done.stdout and "not pinned" in done.stdout, done.stdout + done.stderr


@pytest.mark.slow
def test_a_cluster_whose_nodes_pick_other_kernels_gives_the_run_of_one_process(tmp_path):
    """Two loopback nodes, one as this CPU, one with older OpenBLAS and NumPy kernels and glibc's FMA maths off."""
    from tests.helpers import kill_processes_mentioning

    tiny_config = tmp_path / "tiny.json"
    tiny_config.write_text(json.dumps({**TINY, **TINY_SECTIONS}))
    port = "6393"
    temp_dir = tempfile.mkdtemp(prefix="rayx", dir="/tmp")
    base = {k: v for k, v in os.environ.items() if k not in ("GLIBC_TUNABLES", libm.REEXEC_MARK)}
    base.update(RAY_AUTH_MODE="disabled", RAY_USAGE_STATS_ENABLED="0", RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER="1")
    try:
        ray_start(base, "--head", "--node-ip-address=127.0.0.2", f"--port={port}", "--num-cpus=1",
                  "--include-dashboard=false", "--disable-usage-stats", f"--temp-dir={temp_dir}")
        ray_start({**base, **SELECTIONS["all-older"]}, f"--address=127.0.0.2:{port}", "--node-ip-address=127.0.0.3",
                  "--num-cpus=1")
        out = tmp_path / "cluster"
        done = run_poet("run", "open-generalist", "--out", str(out), "--config", str(tiny_config), "--no-progress",
                        "--seed", "3", "--address", f"127.0.0.2:{port}", env={"RAY_AUTH_MODE": "disabled"})
        assert done.returncode == 0, done.stderr
        assert fingerprint(out) == json.loads(FINGERPRINTS.read_text())["open-generalist"]  # the in-process run's
    finally:
        kill_processes_mentioning(temp_dir)
        shutil.rmtree(temp_dir, ignore_errors=True)


@pytest.mark.skipif(shutil.which("qemu-x86_64") is None, reason="qemu-user is not installed")
def test_an_emulated_cpu_without_avx_and_fma_prints_the_same_evaluation():
    """The whole process on an emulated Nehalem: OpenBLAS, NumPy, glibc and PyBullet all see that CPU."""
    args = ["evaluate", "--policy", "policies/pretrained/a1_flat.npz", "--encoding", "0.5,0.5,0.3,0.4,0.4,0.5,0.2,0.5",
            "--episodes", "1", "--json"]
    native = run_clean(*args, selection="default")
    assert native.returncode == 0, native.stderr
    site = [path for path in sys.path if path.endswith("site-packages")]
    # Pinned from the start: a re-exec would leave the emulator and run natively. Without the machine's own kernel
    # choices (a CI machine may set OPENBLAS_CORETYPE=Haswell), so that each library detects the emulated CPU itself.
    env = {k: v for k, v in selection_env("default").items() if k not in KERNEL_CHOICES}
    env.update(GLIBC_TUNABLES=libm.PINNED_TUNABLE, PYTHONPATH=os.pathsep.join([str(ROOT), *site]))
    emulated = subprocess.run(["qemu-x86_64", "-cpu", "Nehalem", os.path.realpath(sys.executable), "-m", "poet", *args],
                              capture_output=True, text=True, cwd=ROOT, env=env, timeout=900)
    assert emulated.returncode == 0, emulated.stderr
    assert emulated.stdout == native.stdout


@pytest.mark.slow
def test_a_run_killed_on_one_cpu_and_resumed_on_another_equals_an_uninterrupted_run(tmp_path):
    from tests.helpers import kill_after_two_iterations

    config = tmp_path / "tiny.json"
    config.write_text(json.dumps({**TINY, **TINY_SECTIONS}))
    killed = tmp_path / "killed"
    args = ["--config", str(config), "--local", "--no-progress", "--seed", "3"]
    # Killed where this CPU's kernels ran; resumed where the older ones do, as on a new machine.
    kill_after_two_iterations([sys.executable, "-m", "poet", "run", "open-generalist", "--out", str(killed), *args],
                              killed)
    resumed = run_clean("run", "open-generalist", "--out", str(killed), "--local", "--no-progress", "--resume",
                        selection="all-older")
    assert resumed.returncode == 0, resumed.stderr
    assert "may differ" not in resumed.stderr  # the same fingerprint: nothing to warn of
    assert fingerprint(killed) == json.loads(FINGERPRINTS.read_text())["open-generalist"]  # the uninterrupted run's
