#!/usr/bin/env bash
# Issue 52: are the hard levels that no run of the hard comparison solved beyond a blind policy? A specialist
# per level: domain randomisation (`poet run random`) on that one level alone (runs/student/specialists/LEVEL.json,
# a region whose low and high are the level's encoding; its terrain seeds vary as any run's do), at quick,
# seed 0, from a worktree pinned at the commit that added the levels, each run on one core without Ray, then its
# final test (the hard set is there: read the level's own rows). hard_06, the level most runs solved, is the
# control.
#   experiments/student/specialists.sh [LEVEL ...]    the levels (default: all five), one after another, resumable
# Runs go to results/student/specialists/LEVEL with their log beside them.
#   FROM=levels experiments/student/specialists.sh ...  the same, each from the hard comparison's best walker on
#                                          the hard set (levels at medium, seed 0, at its budget) instead of the
#                                          shipped init, into results/student/specialists_from_levels/LEVEL
. "$(dirname "$0")/../pinned_worktree.sh"
commit=${PIN:-d011257}
pin=$root/outputs/pinned/$commit
pinned_worktree $commit "$pin" || exit 1
levels=${*:-"hard_14 hard_01 hard_02 hard_04 hard_06"}
dir=$root/results/student/specialists init=()
case ${FROM:-} in
  "") ;;
  levels) dir=$root/results/student/specialists_from_levels
    init=(--init "$root/results/hard_comparison/medium/levels/seed_0/agents_at_budget/generalist.npz") ;;
  *) echo "FROM must be levels or unset" >&2; exit 2 ;;
esac

for level in $levels; do
  out=$dir/$level
  { pinned_train "$pin" "$out" random --budget quick --config "runs/student/specialists/${level}_config.json" --seed 0 \
      "${init[@]}" && pinned_final_test "$pin" "$out"; } || echo "$(date -u +%FT%TZ) $level failed, see $out.log"
done
