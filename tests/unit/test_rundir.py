"""poet.records.rundir's hold on a directory being written: a second writer is refused until the first ends,
however it ends; a folder holding only the lock counts as new.  A run's status read from its files when its
checkpoint has gone."""

import json

import pytest

from poet.records.rundir import (
    LOCK_FILE,
    RunDirectoryError,
    being_written,
    held,
    holds_nothing,
    require_new,
    run_status,
)
from tests.helpers import hold_in_another_process


def test_a_held_directory_refuses_a_second_writer_until_the_holder_is_killed(tmp_path):
    folder = tmp_path / "run"
    holder = hold_in_another_process(folder)
    try:
        with pytest.raises(RunDirectoryError, match="being written by another poet process"):
            with held(folder):
                pass
    finally:
        holder.kill()  # SIGKILL: nothing of the holder's own runs, the system releases the lock
        holder.wait()
    with held(folder):
        with pytest.raises(RunDirectoryError):  # one writer, even within a process
            with held(folder):
                pass
    assert [path.name for path in folder.iterdir()] == [LOCK_FILE] and holds_nothing(folder)
    require_new(folder)  # a writer killed before it wrote leaves a folder a new run may use
    (folder / "run.json").write_text("{}")
    assert not holds_nothing(folder)
    with pytest.raises(RunDirectoryError, match="not empty"):
        require_new(folder)


def test_being_written_tells_a_live_writer_and_creates_nothing(tmp_path):
    folder = tmp_path / "run"
    assert not being_written(folder) and not folder.exists()  # nothing there: no writer, nothing made
    folder.mkdir()
    assert not being_written(folder) and not (folder / LOCK_FILE).exists()
    holder = hold_in_another_process(folder)
    try:
        assert being_written(folder)
        assert being_written(folder)  # the check takes no lock it keeps
    finally:
        holder.kill()
        holder.wait()
    assert not being_written(folder)  # the writer killed: its lock file stays, unheld
    with held(folder):
        assert being_written(folder)  # within the writer's own process too
    assert not being_written(folder)


def test_a_run_without_its_checkpoint_is_finished_at_its_budget_and_stopped_short_of_it(tmp_path):
    run = tmp_path / "run"
    assert run_status(run) == {"status": "pending", "charged": 0, "budget": None}
    run.mkdir()
    (run / "run.json").write_text(json.dumps({"config": {"budget_env_steps": 1000}}))
    # killed in its first iteration: nothing logged, nothing to resume
    assert run_status(run) == {"status": "in progress", "charged": 0, "budget": None}
    (run / "metrics.csv").write_text("iteration,env_steps\n0,350\n1,700\n")  # a pruned trial, tidied
    assert run_status(run) == {"status": "stopped", "charged": 700, "budget": 1000}
    (run / "metrics.csv").write_text("iteration,env_steps\n0,350\n1,700\n2,1050\n")  # a finished run, tidied
    assert run_status(run) == {"status": "finished", "charged": 1050, "budget": 1000}
