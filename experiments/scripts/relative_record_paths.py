"""Issue 51: the records under results/ named the init policy (and the robustness suites their policies) by the
absolute path it had on the machine that made them; this rewrites each such path relative to the project it
was in (a checkout or a pinned worktree of one), as runs record them now (``poet.records.rundir.project_path``).
Only those strings change: run.json, the agents' policy-file metadata (weights untouched), suite.json and the
grid calibration tables. Prints what it changed; run again, it changes nothing.

    python experiments/scripts/relative_record_paths.py
"""

import json
import re
import sys
from pathlib import Path

import numpy as np

from policies import atomic_save_npz

ROOT = Path(__file__).resolve().parents[2]
# The project roots the records were made in: this workplace's checkouts and the worktrees pinned inside them.
MACHINE_ROOT = re.compile(r'"/work/(?:main/outputs/pinned/[0-9a-f]+|main|pin|pin_seeds)/')


def relative(text: str) -> str:
    return MACHINE_ROOT.sub('"', text)


def rewrite_json(path: Path) -> bool:
    text = path.read_text()
    new = relative(text)
    if new != text:
        json.loads(new)  # still a document
        path.write_text(new)
    return new != text


def rewrite_policy_file(path: Path) -> bool:
    with np.load(path, allow_pickle=False) as data:
        arrays = {key: data[key] for key in data.files}
    if "metadata" not in arrays:
        return False
    text = str(arrays["metadata"])
    new = relative(text)
    if new == text:
        return False
    json.loads(new)
    arrays["metadata"] = np.array(new)
    atomic_save_npz(path, **arrays)
    return True


def main() -> int:
    changed = 0
    for path in sorted((ROOT / "results").rglob("*")):
        if path.suffix == ".json":
            done = rewrite_json(path)
        elif path.suffix == ".npz" and path.name != "checkpoint.npz":
            done = rewrite_policy_file(path)
        else:
            continue
        if done:
            changed += 1
            print(path.relative_to(ROOT))
    left = [p for p in (ROOT / "results").rglob("*.json") if MACHINE_ROOT.search(p.read_text())]
    print(f"{changed} files rewritten; {len(left)} JSON files still name a machine root", file=sys.stderr)
    return 1 if left else 0


if __name__ == "__main__":
    raise SystemExit(main())
