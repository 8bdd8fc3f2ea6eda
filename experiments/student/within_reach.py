"""Hard-set success on the levels within a blind policy's reach, beside the whole set's (issue 52).

    python experiments/student/within_reach.py results/student/hard_levels.csv results/student/specialists \
        results/hard_comparison/quick/random results/student/quick/gru_16 ... > results/student/within_reach.csv

A hard level is *within reach* if some run of the hard comparison succeeded on it at least once
(``hard_levels.csv``, from experiments/student/hard_levels.py) or its specialist did (a run of ``random`` on that
level alone, experiments/student/specialists.sh, read from its own rows of its final test); *unsolved* if no run
solved it and its specialist, trained on it alone with a quick budget, never succeeded either; *untried* if no
run solved it and its specialist has not been final-tested yet. Unsolved is not shown beyond a blind policy:
the control (``hard_06``, the level most runs solved) has a specialist too, and where that one fails on its own
level as well, the specialists' test cannot tell a level beyond reach (said on stderr). Per run given (a folder
of runs: its seeds), the hard-set success over every level and over the levels within reach, and the levels'
counts; the classification goes to stderr. Every agent here is one generalist, so its episodes are its answers.
"""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
import pandas as pd  # noqa: E402

from poet.analysis.runs import read_labelled_runs  # noqa: E402

CONTROL = "hard_06"  # the level most runs of the hard comparison solved (31 of 45)
levels_file, specialists, *folders = sys.argv[1:]
solved = pd.read_csv(levels_file, index_col="terrain")["runs_with_a_success"] > 0
reach = {level: "within" for level in solved.index[solved]}


def specialist_success(level):
    """Its specialist's success share on its own level and its episodes, or None if it has no final test."""
    folder = Path(specialists) / level
    if not (folder / "final_test.csv").is_file():
        return None
    run = read_labelled_runs([folder], test_file="final_test.csv")[0]
    own = run["test"][(run["test"]["test_set"] == "hard") & (run["test"]["terrain"] == level)]
    return own["success"].mean(), len(own)


for level in solved.index[~solved]:
    found = specialist_success(level)
    reach[level] = "untried" if found is None else "within" if found[0] > 0 else "unsolved"
    if found is not None:
        print(f"{level}: its specialist succeeded in {found[0]:.2f} of {found[1]} episodes", file=sys.stderr)
for kind in ("within", "unsolved", "untried"):
    print(f"{kind}: {' '.join(sorted(k for k, v in reach.items() if v == kind)) or '-'}", file=sys.stderr)
control = specialist_success(CONTROL)
if control is not None:
    print(f"control {CONTROL} (solved by some run): its specialist succeeded in {control[0]:.2f} of {control[1]} "
          "episodes" + ("; the specialists' test cannot tell a level beyond reach" if control[0] == 0 else ""),
          file=sys.stderr)

rows = []
within = {level for level, kind in reach.items() if kind == "within"}
for run in read_labelled_runs(folders, test_file="final_test.csv"):
    hard = run["test"][run["test"]["test_set"] == "hard"]
    reachable = hard[hard["terrain"].isin(within)]
    rows.append({"arm": run["label"], "seed": run["seed"], "success_hard": round(hard["success"].mean(), 3),
                 "success_within_reach": round(reachable["success"].mean(), 3),
                 "levels": hard["terrain"].nunique(), "levels_within_reach": reachable["terrain"].nunique(),
                 "levels_unsolved": sum(kind == "unsolved" for kind in reach.values()),
                 "levels_untried": sum(kind == "untried" for kind in reach.values())})
pd.DataFrame(rows).to_csv(sys.stdout, index=False)
