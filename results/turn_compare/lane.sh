#!/usr/bin/env bash
# One lane of the issue-19 comparison: the open generalist at quick from one init policy, seeds in turn,
# one Ray worker, from the worktree pinned at the commit the runs were started with (resumes where it stopped).
# usage: lane.sh NAME POLICY SEED...
if [ ! -d /work/turncmp/.venv ]; then  # a new machine: the worktree at the runs' commit, with its own venv
  git -C /work/main worktree add --detach /work/turncmp aecf256 || exit 1
  (cd /work/turncmp && python3 -m venv .venv && . .venv/bin/activate && pip install -q -e .) || exit 1
fi
cd /work/turncmp && . .venv/bin/activate
name=$1; policy=$2; shift 2
for s in "$@"; do
  out=/work/main/results/turn_compare/${name}_s$s
  if [ -f "$out/run.json" ]; then
    poet run open-generalist --out "$out" --resume --workers 1 --no-progress >> "$out.log" 2>&1
  else
    poet run open-generalist --budget quick --seed "$s" --init "$policy" --out "$out" --workers 1 --no-progress > "$out.log" 2>&1
  fi
done
