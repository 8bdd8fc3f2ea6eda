"""Run directories, for pre-training and the curricula alike: run.json, CSV logs and the checkpoint.

A new run refuses a directory that holds anything; a resumed one needs its
``run.json``, written with the observation layout this code has.  A process
that writes a directory holds it (``held``): a second one is refused.  Every
file a resume trusts is replaced atomically (a temporary file, then
``os.replace``), so a killed run loses at most the iteration in flight;
on resume the logs drop the rows written after the checkpoint.  Nothing
here loads a pickle: checkpoints are ``.npz`` read with
``allow_pickle=False``, with their structure in one JSON string.
"""

from __future__ import annotations

import contextlib
import csv
import fcntl
import hashlib
import json
import os
import platform
import subprocess
import sys
from pathlib import Path

import numpy as np

from envs import libm
from envs.observation import CURRENT_LAYOUTS, OBSERVATION_SIZE, PREVIOUS_OBSERVATION_VERSIONS, observation_version_of
from poet import __version__
from poet.records.budget import CHARGED, Budget
from poet.records.run_folders import RUN_FILE
from policies.files import atomic_save_npz

CHECKPOINT_FILE = "checkpoint.npz"
LOCK_FILE = ".poet-lock"  # empty; its flock marks the directory as being written (git-ignored)
# The folder holding poet/, envs/ and policies/: a checkout, or site-packages for an installed toolkit.
PROJECT_ROOT = Path(__file__).resolve().parents[2]


def project_path(path) -> str:
    """How a run records a file it read (an init policy): relative to the project when the file is inside it,
    so that the same run made in two checkouts records the same text; absolute otherwise."""
    path = Path(path).resolve()
    try:
        return path.relative_to(PROJECT_ROOT).as_posix()
    except ValueError:
        return str(path)


def recorded_path(recorded) -> Path:
    """The file a record names (``project_path``'s text): a relative one is inside the project."""
    path = Path(str(recorded))
    return path if path.is_absolute() else PROJECT_ROOT / path


def file_sha256(path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def init_policy_record(path, metadata: dict) -> dict:
    """What a run records of its init policy: its path (``project_path``), its bytes' SHA-256 and its metadata."""
    return {"path": project_path(path), "sha256": file_sha256(path), "metadata": metadata}


class RunDirectoryError(ValueError):
    """A run directory that cannot be used as asked; the message is one line."""


@contextlib.contextmanager
def held(folder):
    """Hold ``folder`` while this process writes it: an exclusive ``flock`` on its ``LOCK_FILE``, which the
    system releases when the process ends, however it ends (no stale lock after ``kill -9``).  A second writer
    (a run resumed twice, a study's tuner started twice) gets RunDirectoryError, one line, before it writes."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    descriptor = os.open(folder / LOCK_FILE, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(descriptor, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(descriptor)
        raise RunDirectoryError(f"{folder} is being written by another poet process: wait for it to end or stop "
                                "it first") from None
    try:
        yield folder
    finally:
        os.close(descriptor)  # releases the lock


def being_written(folder) -> bool:
    """Whether a live process holds ``folder`` (``held``) now; read only: a folder without a lock file has no
    writer, and the check never creates one."""
    try:
        descriptor = os.open(Path(folder) / LOCK_FILE, os.O_RDONLY)
    except OSError:
        return False
    try:
        fcntl.flock(descriptor, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except BlockingIOError:
        return True
    finally:
        os.close(descriptor)  # releases the shared lock it may have taken
    return False


def holds_nothing(folder: Path) -> bool:
    """An absent or empty directory, or one holding only its lock file (a writer killed before it wrote)."""
    folder = Path(folder)
    return not folder.exists() or (folder.is_dir() and all(p.name == LOCK_FILE for p in folder.iterdir()))


def require_new(out: Path) -> None:
    """A new run goes only into an absent or empty directory."""
    out = Path(out)
    if not holds_nothing(out):
        raise RunDirectoryError(f"{out} is not empty (it holds another run); use --resume or another --out")


def read_run_json(out: Path, *, required=("seed", "config"), advice: str = "") -> dict:
    """The stored run description; RunDirectoryError if absent, unreadable, lacking ``required`` keys, or of
    another observation layout (``advice`` says what to do instead)."""
    path = Path(out) / RUN_FILE
    if not path.is_file():
        raise RunDirectoryError(f"{out} holds no run to resume (no {RUN_FILE})")
    try:
        stored = json.loads(path.read_text())
        # Runs from before the layout was recorded are of the first one.
        layout = stored.get("observation_version", PREVIOUS_OBSERVATION_VERSIONS[0])
        missing = [key for key in required if key not in stored]
    except (json.JSONDecodeError, UnicodeDecodeError, AttributeError, OSError) as error:
        raise RunDirectoryError(f"{path} is unreadable ({error})") from None
    if missing:
        raise RunDirectoryError(f"{path} is unreadable (it lacks {', '.join(missing)})")
    if layout not in CURRENT_LAYOUTS.values():
        raise RunDirectoryError(f"{out} was trained on observation layout {layout!r}; this code has "
                                f"{' and '.join(map(repr, CURRENT_LAYOUTS.values()))}: it cannot be resumed{advice}")
    return stored


def warn_if_other_arithmetic(out: Path, stored: dict) -> None:
    """On resume: say so on stderr if this machine's C library computes otherwise than the run's first one.

    The run goes on (a run cannot always come back to its machine), but from
    here it may differ from an uninterrupted run; ``run.json`` keeps the first.
    """
    recorded = (stored.get("arithmetic") or {}).get("libm_fingerprint")
    here = libm.fingerprint()
    if recorded is not None and recorded != here:
        print(f"poet: warning: {out} was started where the C library's maths has fingerprint {recorded}, here it is "
              f"{here} ({'pinned' if libm.is_pinned() else 'not pinned'}): the resumed run may differ from an "
              f"uninterrupted one", file=sys.stderr)


def write_run_json(out: Path, document: dict, *, observation_size: int = OBSERVATION_SIZE) -> None:
    """``run.json`` (the directory made if needed), with the project version, the observation layout of
    ``observation_size`` values and the C library's maths (``envs.libm.describe``: equal on machines that
    compute a run alike) added."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    document = {**document, "project_version": __version__, "observation_version": observation_version_of(observation_size),
                "arithmetic": libm.describe(), "provenance": provenance()}
    temporary = out / f".{RUN_FILE}.tmp"
    temporary.write_text(json.dumps(document, indent=2))
    os.replace(temporary, out / RUN_FILE)


def provenance() -> dict:
    """Where a run was made: the code's git commit (and whether it had uncommitted changes), the machine's
    name and CPU, Python's version; what git cannot tell (an installed package, no git) is null."""
    here = Path(__file__).resolve().parent

    def git(*args):
        try:
            done = subprocess.run(["git", "-C", str(here), *args], capture_output=True, text=True, timeout=10)
        except (OSError, subprocess.SubprocessError):
            return None
        return done.stdout.strip() if done.returncode == 0 else None

    commit = git("rev-parse", "HEAD")
    changes = git("status", "--porcelain", "--untracked-files=no") if commit else None
    return {"commit": commit, "dirty": None if changes is None else bool(changes), "host": platform.node(),
            "cpu": _cpu_model(), "python": platform.python_version()}


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def write_checkpoint(out: Path, document: dict, arrays: dict) -> None:
    """The checkpoint: ``arrays`` plus ``document`` as one JSON string, replaced atomically."""
    atomic_save_npz(Path(out) / CHECKPOINT_FILE, state=np.array(json.dumps(document)), **arrays)


def read_checkpoint(out: Path, *, with_arrays: bool = True) -> tuple[dict, dict]:
    """(document, arrays) of the checkpoint (arrays {} without ``with_arrays``); RunDirectoryError (one line)
    if missing or unreadable."""
    path = Path(out) / CHECKPOINT_FILE
    try:
        with np.load(path, allow_pickle=False) as data:
            document = json.loads(str(data["state"])) if "state" in data.files else {}
            arrays = {key: data[key] for key in data.files if key != "state"} if with_arrays else {}
    except (OSError, ValueError, KeyError, EOFError) as error:
        raise RunDirectoryError(f"checkpoint {path} is missing or unreadable ({error})") from None
    return document, arrays


def start_csv(path: Path, columns) -> None:
    with open(path, "w", newline="") as stream:
        csv.writer(stream).writerow(columns)


def append_csv(path: Path, rows, *, columns=None) -> None:
    """Append ``rows``; a log that does not exist yet starts with ``columns`` (logs only some runs write)."""
    path = Path(path)
    new = not path.is_file()
    with open(path, "a", newline="") as stream:
        writer = csv.writer(stream)
        if new and columns is not None:
            writer.writerow(columns)
        writer.writerows(rows)


def csv_header(path: Path) -> list[str]:
    with open(path, newline="") as stream:
        return next(csv.reader(stream), [])


def truncate_csv(path: Path, keep) -> None:
    """Keep the header and the rows (lists of strings) for which ``keep(row)`` holds; replaced atomically."""
    path = Path(path)
    with open(path, newline="") as stream:
        rows = list(csv.reader(stream))
    kept = rows[:1] + [row for row in rows[1:] if row and keep(row)]
    temporary = path.with_name(f".{path.name}.tmp")
    with open(temporary, "w", newline="") as stream:
        csv.writer(stream).writerows(kept)
    os.replace(temporary, path)


def charged_without_checkpoint(run_dir: Path) -> tuple[int, int] | None:
    """(charged env steps of the last ``metrics.csv`` row, budget) of a run whose checkpoint is gone (a finished
    run's leaves the tree in ``results/``); None if it has a checkpoint or its files do not say."""
    run_dir = Path(run_dir)
    if (run_dir / "checkpoint.npz").exists():
        return None
    try:
        budget = int(json.loads((run_dir / "run.json").read_text())["config"]["budget_env_steps"])
        with open(run_dir / "metrics.csv", newline="") as stream:
            last = list(csv.DictReader(stream))[-1]
        return int(last["env_steps"]), budget
    except (OSError, ValueError, KeyError, IndexError, TypeError):
        return None


def run_status(run_dir: Path) -> dict:
    """``{"status": "pending" | "in progress" | "stopped" | "finished", "charged": env steps, "budget": env steps}``.

    A run without a checkpoint whose ``metrics.csv`` reaches its budget is finished (a finished run's
    checkpoint may leave the tree); one without a checkpoint and short of it, with iterations logged, is stopped
    (a study's pruned trial, tidied; ``--resume`` starts it again from the beginning), its charged steps those of
    its last logged iteration; one with neither was killed before its first iteration ended (or is in it).
    """
    run_dir = Path(run_dir)
    if not (run_dir / "run.json").is_file():
        return {"status": "pending", "charged": 0, "budget": None}
    copied = charged_without_checkpoint(run_dir)
    if copied is not None:
        return {"status": "finished" if copied[0] >= copied[1] else "stopped", "charged": copied[0],
                "budget": copied[1]}
    try:
        budget = Budget.from_json(read_checkpoint(run_dir, with_arrays=False)[0]["budget"])
    except (RunDirectoryError, KeyError):  # killed before its first checkpoint: it will start again
        return {"status": "in progress", "charged": 0, "budget": None}
    return {"status": "finished" if budget.exhausted else "in progress", "charged": budget.charged,
            "budget": budget.limit}


FINAL_TEST = "final_test.csv"  # the final agents' scores, written by poet final-test (poet.commands.final_tests)


def run_progress(run_dir: Path) -> dict:
    """``run_status`` and what ``metrics.csv`` says so far: ``iterations`` (rows), ``loop_s`` (the last row's
    ``wall_time_s``, the run's own loop time summed over its sessions) and ``last_test_m``, the mean hand-made
    test distance at the last iteration tested (NaN before the first test), and ``train_share``, the share of
    the charged steps that went into ARS updates (the last row's ``steps_optimisation`` over its charged
    ``steps_*`` columns, ``budget.CHARGED``; the rest went to the minimal criterion, evaluations and transfers;
    NaN without those columns), and ``final_tested``, whether ``poet final-test`` has scored it
    (``FINAL_TEST``)."""
    run_dir = Path(run_dir)
    out = {**run_status(run_dir), "iterations": 0, "loop_s": 0.0, "last_test_m": float("nan"),
           "train_share": float("nan"), "final_tested": (run_dir / FINAL_TEST).is_file()}
    try:
        with open(run_dir / "metrics.csv", newline="") as stream:
            rows = list(csv.DictReader(stream))
        if rows:
            out["iterations"], out["loop_s"] = len(rows), float(rows[-1]["wall_time_s"])
            last = rows[-1]  # the steps_* columns are running totals
            charged = [f"steps_{purpose}" for purpose in CHARGED if f"steps_{purpose}" in last]
            total = sum(float(last[key]) for key in charged)
            if "steps_optimisation" in charged and total > 0:
                out["train_share"] = float(last["steps_optimisation"]) / total
        with open(run_dir / "test.csv", newline="") as stream:
            tests = [row for row in csv.DictReader(stream) if row.get("test_set", "handmade") == "handmade"]
        if tests:
            last = max(int(row["iteration"]) for row in tests)
            distances = [float(row["distance_m"]) for row in tests if int(row["iteration"]) == last]
            out["last_test_m"] = sum(distances) / len(distances)
    except (OSError, ValueError, KeyError):  # not started, or killed before its first row
        pass
    return out
