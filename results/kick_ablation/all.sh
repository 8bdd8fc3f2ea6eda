#!/usr/bin/env bash
# The six runs in two lanes, one per core: seeds 0-2, with and without the kick.
here=$(dirname "$0")
(for seed in 0 1 2; do "$here/run.sh" kick $seed; done) &
(for seed in 0 1 2; do "$here/run.sh" no_kick $seed; done) &
wait
