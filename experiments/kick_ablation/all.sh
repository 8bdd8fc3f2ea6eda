#!/usr/bin/env bash
# The six runs in two lanes, one per core: seeds 0-2, with and without the kick. The pinned worktree is made
# first, once, so that the lanes do not race to make it.
here=$(dirname "$0")
"$here/run.sh" prepare || exit 1
(for seed in 0 1 2; do "$here/run.sh" kick $seed; done) &
(for seed in 0 1 2; do "$here/run.sh" no_kick $seed; done) &
wait
