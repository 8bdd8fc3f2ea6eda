#!/usr/bin/env bash
# Issues 20 and 22: the comparison at medium, 3 seeds of the open generalist, domain randomisation, the levels
# and the four teachers, as one sweep from a worktree pinned at the commit it was started with; run again to
# resume it (finished runs are skipped; drive.py runs the open generalist, random and levels first). usage: experiments/medium_sweep/run.sh
. "$(dirname "$0")/../pinned_worktree.sh"
pin=$root/outputs/pinned/dda3b79
pinned_worktree dda3b79 "$pin" || exit 1
cd "$pin" && . .venv/bin/activate
out=$root/results/medium_sweep/sweep
if [ -f "$out/sweep.json" ]; then
  # = poet sweep ... --resume, with issue 20's three algorithms first (drive.py says why)
  python "$root/experiments/medium_sweep/drive.py" "$out" \
    >> "$out.log" 2>&1
else
  poet sweep --algorithms open-generalist,random,levels,alp-gmm,adr,plr,accel --seeds 0-2 --budget medium \
    --config "$root/runs/medium_sweep/config.json" --out "$out" --workers 2 --no-progress > "$out.log" 2>&1
fi
