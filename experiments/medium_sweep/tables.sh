#!/usr/bin/env bash
# The tables and figures the medium sweep's README cites (tables/), from its finished runs, with main's poet
# (which reads the pinned runs as they are): the final agents scored where they are not yet (poet final-test,
# 192 + 240 episodes each; the sweep predates the hard set, which is left out), then every comparison issues 20
# and 22 ask for and what each run trained on (poet archive --by-type, reach.py, why.py). Its page, which
# holds most of these comparisons too, is report.sh's.
# usage: experiments/medium_sweep/tables.sh [ALGORITHM,...] (default: all seven). Only finished runs are taken,
# each algorithm with the seeds it has finished, and the others are named on stderr (poet compare refuses a
# run short of its budget), so the tables can be made while the sweep runs. SWEEP, TABLES and FINAL_TEST_ARGS
# change the sweep, the output folder and poet final-test's settings (to check this script on a smoke sweep);
# SEEDS (e.g. 0 or "0 1") takes only those seeds' runs.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)  # the scripts
root=$(git -C "$here" rev-parse --show-toplevel)
results=$root/results/medium_sweep  # the sweep, and where the tables go
algorithms=${1:-open-generalist,random,levels,alp-gmm,adr,plr,accel}
sweep=${SWEEP:-$results/sweep}
dirs=()
runs=()
shopt -s nullglob  # an algorithm not started yet has no seed_* folder
for name in ${algorithms//,/ }; do
  if [ -n "${SEEDS:-}" ]; then
    for seed in $SEEDS; do dirs+=("$sweep/$name/seed_$seed"); done
  else
    runs+=("$sweep/$name"/seed_*)
  fi
done
if [ ${#runs[@]} -gt 0 ]; then  # one python for all runs: the finished ones on stdout, the others on stderr
  mapfile -t finished < <(python -c '
import sys
from poet.records.rundir import run_status
for run in sys.argv[1:]:
    status = run_status(run)["status"]
    print(run) if status == "finished" else print(f"tables.sh: {run} left out ({status})", file=sys.stderr)
' "${runs[@]}")
  dirs+=("${finished[@]}")
fi
[ ${#dirs[@]} -gt 0 ] || { echo "tables.sh: no finished run of $algorithms in $sweep" >&2; exit 2; }
out=${TABLES:-$results/tables}
mkdir -p "$out"
cd "$root"  # runs/ and the pre-trained policy

poet final-test "${dirs[@]}" --workers 2 --hard-terrain-seeds 0 ${FINAL_TEST_ARGS:-}  # skips agents already scored

for final in "" --final; do
  tag=${final:+final_}
  for metric in distance success falls; do
    poet compare "${dirs[@]}" $final --metric "$metric" --csv "$out/${tag}$metric.csv" --out "$out/${tag}$metric.png"
  done
  poet compare "${dirs[@]}" $final --types steps,stairs --csv "$out/${tag}distance_steps_stairs.csv"
  poet compare "${dirs[@]}" $final --per-terrain --csv "$out/${tag}distance_vs_random.csv"
  if [[ $algorithms == *open-generalist* && $algorithms == *,* ]]; then
    poet compare "${dirs[@]}" $final --reference open-generalist --per-terrain \
      --csv "$out/${tag}distance_vs_open_generalist.csv"
  fi
done
for set in handmade broad; do  # learning curves: IQM over runs x terrains with 95% bootstrap bands
  poet plot compare "${dirs[@]}" --test-set "$set" --out "$out/curves_$set.png" --csv "$out/curves_$set.csv"
  # against the steps that trained the agent: what a curriculum's levels teach per update, apart from its
  # cost of choosing them (the minimal criterion, PLR's scoring steps)
  poet plot compare "${dirs[@]}" --test-set "$set" --x update_steps --out "$out/curves_updates_$set.png" \
    --csv "$out/curves_updates_$set.csv"
done
python "$here/reach.py" results/flagship_long "$out/reach.csv" "${dirs[@]}"
python "$here/why.py" "$out/why.csv" "${dirs[@]}"  # per run: update share, height of what it made, final scores
python - "$out/archive_by_type.csv" "${dirs[@]}" <<'PY'  # what each run trained on (poet archive --by-type)
import json
import sys
from pathlib import Path

import pandas as pd
from poet.analysis.archives import archive_by_type, read_archive

tables = []
for run in sys.argv[2:]:
    info = json.loads((Path(run) / "run.json").read_text())
    table = archive_by_type(read_archive(run))
    table.insert(0, "seed", info["seed"])
    table.insert(0, "algorithm", info["algorithm"])
    tables.append(table)
pd.concat(tables).to_csv(sys.argv[1], index=False, float_format="%.4f")
PY
