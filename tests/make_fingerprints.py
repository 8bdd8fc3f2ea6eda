"""Write tests/data/run_fingerprints.json: each algorithm's tiny run at seed 3 (the one that
``test_each_algorithm_runs_and_leaves_its_run_directory`` makes), hashed.  Run it only when a change is meant to
change what runs produce, and say so in the commit:  python -m tests.make_fingerprints"""

import json
import sys
import tempfile
from pathlib import Path

from tests.helpers import ALGORITHMS, FINGERPRINTS, TINY, TINY_SECTIONS, fingerprint, run_poet


def main() -> int:
    prints = {}
    with tempfile.TemporaryDirectory() as folder:
        config = Path(folder) / "tiny.json"
        config.write_text(json.dumps({**TINY, **TINY_SECTIONS}))
        for algorithm in ALGORITHMS:
            out = Path(folder) / algorithm
            done = run_poet("run", algorithm, "--out", str(out), "--config", str(config), "--local", "--no-progress",
                            "--seed", "3")
            if done.returncode != 0:
                sys.stderr.write(done.stderr)
                return 1
            prints[algorithm] = fingerprint(out)
            print(algorithm, prints[algorithm], flush=True)
    FINGERPRINTS.parent.mkdir(exist_ok=True)
    FINGERPRINTS.write_text(json.dumps(prints, indent=1, sort_keys=True) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
