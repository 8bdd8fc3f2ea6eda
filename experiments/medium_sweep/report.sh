#!/usr/bin/env bash
# The medium sweep's page, results/medium_sweep/report/index.html: the final agents scored where they are not
# yet (poet final-test, 192 hand-made + 240 broad episodes each; the sweep predates the hard set, which is left
# out), then one poet report of the whole sweep. usage: experiments/medium_sweep/report.sh [DIR ...]
# (default: the sweep). REPORT changes the output folder; FINAL_TEST_ARGS adds poet final-test flags.
# The tables the page does not hold (issue 22's reach, why.csv, curves against update steps) come from tables.sh.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(git -C "$here" rev-parse --show-toplevel)
cd "$root"  # runs/ and the pre-trained policy; the page names the runs by their paths from here
[ $# -gt 0 ] || set -- results/medium_sweep/sweep
poet final-test "$@" --workers 2 --hard-terrain-seeds 0 ${FINAL_TEST_ARGS:-}  # skips agents already scored
poet report "$@" --out "${REPORT:-results/medium_sweep/report}"
