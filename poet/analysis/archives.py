"""A run's terrain archive (``archive.csv``) as tables: sorted, by dominant type, inside a region of the
encoding space, the lineage of one env.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from poet.analysis.runs import AnalysisError
from terrains import ENCODING_NAMES, TERRAIN_TYPES

# ---------------------------------------------------------------- the archive
ARCHIVE_SORTS = {"novelty": ("novelty", False), "created": ("created", True), "score": ("best_score", False)}
# The columns of archive.csv that only the teachers measuring them write (POET's: a teacher's archive_columns).
MEASURED_COLUMNS = ("novelty", "criterion_score")


def read_archive(run_dir):
    """A run's ``archive.csv`` as a DataFrame (one row per env ever admitted)."""
    import pandas as pd

    run_dir = Path(run_dir)
    if not (run_dir / "run.json").is_file():
        raise AnalysisError(f"{run_dir} is not a run directory (no run.json)")
    try:
        archive = pd.read_csv(run_dir / "archive.csv")
    except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError) as error:
        raise AnalysisError(f"{run_dir} has no readable archive.csv ({error})") from None
    archive["parent"] = archive["parent"].astype("Int64")
    archive["name"] = archive["name"].fillna("")  # open-ended children have no name
    for column in MEASURED_COLUMNS:  # a teacher that measures none writes none (archives of older runs have both)
        if column not in archive:
            archive[column] = float("nan")
    archive.attrs["measured"] = [c for c in MEASURED_COLUMNS if archive[c].notna().any()]
    return archive


def _with_status(archive, status):
    if status is None:
        return archive
    if status not in ("active", "retired"):
        raise AnalysisError(f"unknown status {status!r}; choose from active, retired")
    return archive[archive["status"] == status]


def in_region(archive, region):
    """The archive's entries whose encoding lies inside ``region`` (``Region.contains``: bounds included)."""
    inside = [region.contains(encoding) for encoding in archive[list(ENCODING_NAMES)].to_numpy()]
    return archive[np.array(inside, dtype=bool)]  # a mask even when empty (a bare [] would select columns)


def archive_table(archive, *, sort: str = "created", status: str | None = None):
    """The archive with a compact ``encoding`` column, filtered by ``status`` and sorted by ``sort``."""
    if sort not in ARCHIVE_SORTS:
        raise AnalysisError(f"unknown sort key {sort!r}; choose from {', '.join(ARCHIVE_SORTS)}")
    table = _with_status(archive, status).copy()
    table["encoding"] = [",".join(f"{v:.2f}" for v in row) for row in table[list(ENCODING_NAMES)].to_numpy()]
    column, ascending = ARCHIVE_SORTS[sort]
    measured = archive.attrs.get("measured") or [c for c in MEASURED_COLUMNS if archive[c].notna().any()]
    if column in MEASURED_COLUMNS and column not in measured:
        raise AnalysisError(f"this run's archive has no {column} (its teacher measures none); sort by "
                            "created or score")
    table = table.sort_values([column, "env_id"], ascending=[ascending, True], na_position="last")
    columns = ["env_id", "name", "encoding", "dominant_type", "parent", "created",
               *[c for c in MEASURED_COLUMNS if c in measured], "status", "best_agent", "best_score"]
    return table[columns].reset_index(drop=True)


def archive_by_type(archive, *, status: str | None = None):
    """What a run trained on, by dominant terrain type: one row per type present, then ``all``.

    Columns: ``envs`` (how many archive entries have that dominant type), ``share`` (of all entries) and, for
    each terrain type, the mean of its height parameter over those entries (``mountains`` is
    ``mountains_amplitude``, ``steps`` ``steps_height``, ``hills`` ``hills_amplitude``, ``stairs``
    ``stairs_height``; each in [0, 1]). It counts entries, not the steps spent on them: an open-ended run keeps
    an env for many iterations, domain randomisation draws new ones every iteration.
    """
    import pandas as pd

    archive = _with_status(archive, status)
    heights = {kind: ENCODING_NAMES[2 * index] for index, kind in enumerate(TERRAIN_TYPES)}
    groups = [(kind, archive[archive["dominant_type"] == kind]) for kind in ("flat", *TERRAIN_TYPES)]
    rows = []
    for kind, part in [*groups, ("all", archive)]:
        if part.empty:
            continue
        rows.append({"dominant_type": kind, "envs": len(part), "share": len(part) / len(archive),
                     **{kind_: float(part[column].mean()) for kind_, column in heights.items()}})
    return pd.DataFrame(rows, columns=["dominant_type", "envs", "share", *heights])


def lineage(archive, env_id: int) -> list[dict]:
    """The env and its ancestors, oldest last, each as a row dict (stops at an env without a parent)."""
    import pandas as pd

    by_id = {int(row["env_id"]): row for row in archive.to_dict("records")}
    if env_id not in by_id:
        raise AnalysisError(f"env {env_id} is not in the archive (ids {min(by_id)}..{max(by_id)})")
    chain, current = [], env_id
    while current is not None and current in by_id and all(current != row["env_id"] for row in chain):
        row = by_id[current]
        chain.append(row)
        current = None if pd.isna(row["parent"]) else int(row["parent"])
    return chain
