"""Where and why, from issue 42's runs and report.sh's tables: which hard terrains separate the arms, what the
runs trained on, and how domain randomisation on the target changed while it trained.

usage: python experiments/hard_comparison/why.py [BUDGET [TARGET]]   (after report.sh BUDGET, which passes
TARGET: random_target's label in its tables; quick and "random (region=hard)" by default)

Writes into results/hard_comparison/tables/BUDGET/:
- hard_terrains.csv: each hard-set terrain's encoding, every arm's mean distance and falls over its runs,
  and the curricula's mean and random on the box (where it ran), each minus random_target;
- hard_terrain_correlations.csv: Spearman correlation over the 24 terrains of each encoding parameter with
  those columns (which terrain features the differences follow);
- training_drift.csv: per run of the two `random` arms, falls of the training rollouts per iteration (same
  rollouts per iteration in both) and the periodic hand-made test distance, at the start and at the end;
- levels_reached.csv: per `levels` run and ladder, the level at the end and the highest reached
  (hills level 5 and up, amplitude 0.625 and up, lies in the hard region);
- archive_hills.csv: per run, its archive's steepest hills and the share of its entries with hills as steep
  as the hard region's (amplitude 0.6 and up), whatever the other parameters;
- hard_outcomes.csv: per arm, how its final agents' hard-set episodes ended (final_test.csv): the share that
  stayed upright, the share that stayed upright and went less than 0.25 m forward (stood rather than walked),
  and the median distance of the upright and of the fallen ones.
"""

from __future__ import annotations

import pathlib
import sys

import pandas as pd

from terrains import ENCODING_NAMES, named_test_set

ROOT = pathlib.Path(__file__).resolve().parents[2]
PARAMETERS = list(ENCODING_NAMES)
# random_target's label in poet compare's tables beside random on the box; alone with a curriculum (medium) it is
# plain "random", as nothing tells it apart from another run of `random`
TARGET = "random (region=hard)"
BOX = "random (region=none)"
CURRICULA = ["sfl", "accel", "levels", "adr", "open-generalist"]
EDGE = 3  # iterations averaged at the start and at the end of a run
STOOD = 0.25  # m in a 7-s episode: an upright episode this short stood rather than walked


def hard_terrains(tables: pathlib.Path, target: str = TARGET) -> pd.DataFrame:
    terrains = named_test_set("hard")
    encodings = pd.DataFrame([t["encoding"] for t in terrains], index=[t["name"] for t in terrains],
                             columns=PARAMETERS)
    means = {}
    for metric in ("distance", "falls"):
        table = pd.read_csv(tables / f"final_{metric}_per_terrain.csv").query("test_set == 'hard'")
        means[metric] = table.pivot(index="terrain", columns="algorithm", values="mean")
    distance, falls = means["distance"], means["falls"]
    curricula = [name for name in CURRICULA if name in distance]  # at medium, one
    out = encodings.copy()
    out["distance_all_arms"] = distance.mean(axis=1)
    out["distance_curricula_minus_target"] = distance[curricula].mean(axis=1) - distance[target]
    out["falls_curricula_minus_target"] = falls[curricula].mean(axis=1) - falls[target]
    if BOX in distance:
        out["distance_box_minus_target"] = distance[BOX] - distance[target]
        out["falls_box_minus_target"] = falls[BOX] - falls[target]
    for metric, table in means.items():
        out = out.join(table.add_prefix(f"{metric} "))
    out.index.name = "terrain"
    return out


def run_folders(runs: pathlib.Path, variant: str = "*", holding: str = ""):
    """(variant, seed, folder) of each run under ``runs`` (VARIANT/seed_SEED; not the logs beside them) that
    holds the file ``holding`` (any, without it), in order."""
    for run in sorted(runs.glob(f"{variant}/seed_*")):
        if run.is_dir() and (run / holding).exists():
            yield run.parent.name, int(run.name.removeprefix("seed_")), run


def training_drift(runs: pathlib.Path) -> pd.DataFrame:
    rows = []
    for variant in ("random_target", "random"):
        for _, seed, run in run_folders(runs, variant):
            metrics = pd.read_csv(run / "metrics.csv")
            rows.append({"variant": variant, "seed": seed, "iterations": len(metrics),
                         "rollout_falls_start": metrics.rollout_falls.head(EDGE).mean(),
                         "rollout_falls_end": metrics.rollout_falls.tail(EDGE).mean(),
                         "test_distance_start": metrics.test_distance_m.iloc[0],
                         "test_distance_min": metrics.test_distance_m.min(),
                         "test_distance_end": metrics.test_distance_m.iloc[-1]})
    return pd.DataFrame(rows)


def levels_reached(runs: pathlib.Path) -> pd.DataFrame:
    rows = []
    for _, seed, run in run_folders(runs, "levels"):
        progress = pd.read_csv(run / "progress.csv")
        for name, ladder in progress[progress.name.str.startswith("level_")].groupby("name"):
            rows.append({"seed": seed, "ladder": name.removeprefix("level_"),
                         "level_end": int(ladder.value.iloc[-1]), "level_highest": int(ladder.value.max())})
    return pd.DataFrame(rows)


def archive_hills(runs: pathlib.Path, steep: float = 0.6) -> pd.DataFrame:
    rows = []
    for variant, seed, run in run_folders(runs, holding="archive.csv"):
        hills = pd.read_csv(run / "archive.csv").hills_amplitude
        rows.append({"variant": variant, "seed": seed, "entries": len(hills),
                     "hills_amplitude_max": hills.max(), "share_steep_hills": (hills >= steep).mean()})
    return pd.DataFrame(rows)


def hard_outcomes(runs: pathlib.Path) -> pd.DataFrame:
    episodes = pd.concat([pd.read_csv(run / "final_test.csv").assign(variant=variant, seed=seed)
                          for variant, seed, run in run_folders(runs, holding="final_test.csv")])
    episodes = episodes[(episodes.test_set == "hard") & (episodes.at_budget == 1)]
    rows = []
    for variant, arm in episodes.groupby("variant"):
        fell = arm.fell.astype(bool)
        upright = arm[~fell]
        rows.append({"variant": variant, "runs": arm.seed.nunique(), "episodes": len(arm),
                     "share_upright": len(upright) / len(arm),
                     "share_stood": (upright.distance_m < STOOD).sum() / len(arm),
                     "median_distance_upright_m": upright.distance_m.median(),
                     "median_distance_fallen_m": arm[fell].distance_m.median()})
    return pd.DataFrame(rows)


def main(budget: str = "quick", target: str = TARGET) -> None:
    runs = ROOT / "results" / "hard_comparison" / budget
    tables = ROOT / "results" / "hard_comparison" / "tables" / budget
    terrains = hard_terrains(tables, target)
    terrains.round(4).to_csv(tables / "hard_terrains.csv")
    differences = [c for c in terrains.columns[len(PARAMETERS):] if c.startswith(("distance_", "falls_"))]
    correlations = terrains[PARAMETERS + differences].corr(method="spearman").loc[PARAMETERS, differences]
    correlations.index.name = "parameter"
    correlations.round(2).to_csv(tables / "hard_terrain_correlations.csv")
    training_drift(runs).round(4).to_csv(tables / "training_drift.csv", index=False)
    levels_reached(runs).to_csv(tables / "levels_reached.csv", index=False)
    archive_hills(runs).round(4).to_csv(tables / "archive_hills.csv", index=False)
    hard_outcomes(runs).round(4).to_csv(tables / "hard_outcomes.csv", index=False)
    print(f"wrote hard_terrains.csv, hard_terrain_correlations.csv, training_drift.csv, levels_reached.csv, "
          f"archive_hills.csv, hard_outcomes.csv in {tables}")
    print(correlations.round(2).to_string())


if __name__ == "__main__":
    main(*sys.argv[1:3])
