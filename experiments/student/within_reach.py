"""Hard-set success on the levels within a blind policy's reach, beside the whole set's (issue 52).

    python experiments/student/within_reach.py results/student/hard_levels.csv \
        results/student/specialists,results/student/specialists_from_levels \
        results/hard_comparison/quick/random results/student/quick/gru_16 ... > results/student/within_reach.csv

A hard level is *within reach* if some run of the hard comparison succeeded on it at least once
(``hard_levels.csv``, from experiments/student/hard_levels.py) or its specialist did (a run of ``random`` on that
level alone, experiments/student/specialists.sh, read from its own rows of its final test; the second argument
is one folder of specialists or several, comma-separated: from the shipped init, from another policy);
*unsolved* if no run solved it and none of its specialists, each trained on it alone with a quick budget,
ever succeeded either; *untried* if no run solved it and no specialist of it has been final-tested yet.
Unsolved is not shown beyond a blind policy: the control (``hard_06``, the level most runs solved) has a
specialist too, and where that one fails on its own level as well, that kind of specialist cannot tell a level
beyond reach (said on stderr, per folder). Per run given (a folder of runs: its seeds), the hard-set success
over every level and over the levels within reach, and the levels' counts; the classification goes to stderr. Every agent here is one generalist, so its episodes are its answers.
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


def specialist_successes(level, folder):
    """Its specialist's successes on its own level and its episodes there, or None if it has no final test."""
    folder = Path(folder) / level
    if not (folder / "final_test.csv").is_file():
        return None
    run = read_labelled_runs([folder], test_file="final_test.csv")[0]
    own = run["test"][(run["test"]["test_set"] == "hard") & (run["test"]["terrain"] == level)]
    return int(own["success"].sum()), len(own)


folders_of_specialists = specialists.split(",")
for level in solved.index[~solved]:
    found = {folder: specialist_successes(level, folder) for folder in folders_of_specialists}
    tried = {folder: counts for folder, counts in found.items() if counts is not None}
    reach[level] = "untried" if not tried else "within" if any(k > 0 for k, _ in tried.values()) else "unsolved"
    for folder, (successes, episodes) in tried.items():
        print(f"{level}: its specialist in {folder} succeeded in {successes} of {episodes} episodes", file=sys.stderr)
for kind in ("within", "unsolved", "untried"):
    print(f"{kind}: {' '.join(sorted(k for k, v in reach.items() if v == kind)) or '-'}", file=sys.stderr)
for folder in folders_of_specialists:
    control = specialist_successes(CONTROL, folder)
    if control is not None:
        print(f"control {CONTROL} (solved by some run): its specialist in {folder} succeeded in {control[0]} of "
              f"{control[1]} episodes" + ("; these specialists cannot tell a level beyond reach" if control[0] == 0
                                          else ""), file=sys.stderr)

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
