#!/usr/bin/env bash
# Issues 20 and 22: the comparison at medium, 3 seeds of the open generalist, domain randomisation, the levels
# and the four teachers, as one sweep from a worktree pinned at the commit it was started with; run again to
# resume it (finished runs are skipped; drive.py runs the open generalist, random and levels first). usage: results/medium_sweep/run.sh
commit=dda3b79
if [ ! -d /work/pin/.venv ]; then  # a new machine: the worktree at the sweep's commit, with its own venv
  git -C /work/main worktree add --detach /work/pin $commit || exit 1
  (cd /work/pin && python3 -m venv .venv && . .venv/bin/activate && pip install -q -e .) || exit 1
fi
cd /work/pin && . .venv/bin/activate
out=/work/main/results/medium_sweep/sweep
if [ -f "$out/sweep.json" ]; then
  # = poet sweep ... --resume, with issue 20's three algorithms first (drive.py says why)
  python /work/main/results/medium_sweep/drive.py "$out" \
    >> "$out.log" 2>&1
else
  poet sweep --algorithms open-generalist,random,levels,alp-gmm,adr,plr,accel --seeds 0-2 --budget medium \
    --config /work/main/results/medium_sweep/config.json --out "$out" --workers 2 --no-progress > "$out.log" 2>&1
fi
