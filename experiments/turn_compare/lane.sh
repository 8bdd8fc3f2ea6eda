#!/usr/bin/env bash
# One lane of the issue-19 comparison: the open generalist at quick from one init policy, seeds in turn,
# one Ray worker, from the worktree pinned at the commit the runs were started with (resumes where it stopped).
# usage: lane.sh NAME POLICY SEED...
. "$(dirname "$0")/../pinned_worktree.sh"
pin=$root/outputs/pinned/aecf256
pinned_worktree aecf256 "$pin" || exit 1
cd "$pin" && . .venv/bin/activate
name=$1; policy=$2; shift 2
for s in "$@"; do
  out=$root/results/turn_compare/${name}_s$s
  if [ -f "$out/run.json" ]; then
    poet run open-generalist --out "$out" --resume --workers 1 --no-progress >> "$out.log" 2>&1
  else
    poet run open-generalist --budget quick --seed "$s" --init "$policy" --out "$out" --workers 1 --no-progress > "$out.log" 2>&1
  fi
done
