"""poet.records.rundir's hold on a directory being written: a second writer is refused until the first ends,
however it ends; a folder holding only the lock counts as new."""

import pytest

from poet.records.rundir import LOCK_FILE, RunDirectoryError, held, holds_nothing, require_new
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
