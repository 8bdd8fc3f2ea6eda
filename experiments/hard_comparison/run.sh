#!/usr/bin/env bash
# Issue 42's comparison: domain randomisation on the hard region (random_target) and on the whole box
# (random), and five curricula on the whole box, 5 seeds each at quick, from a worktree pinned at one commit
# of main, each run on one core without Ray (two lanes run side by side on a 2-core machine).
#   experiments/hard_comparison/run.sh lane [BUDGET]       take the plan's next job that no live lane holds and do
#                                                      it, and so on: train a run (started or resumed) that is
#                                                      not finished, or final-test a finished one; after quick,
#                                                      the medium round: random_target and, once every quick
#                                                      run is scored, the curriculum the README's rule picks
#   experiments/hard_comparison/run.sh VARIANT SEED [BUDGET]  one run, started or resumed
#   experiments/hard_comparison/run.sh prepare             the pinned worktree only
# BUDGET is quick (default) or medium; runs go to results/hard_comparison/BUDGET/VARIANT/seed_SEED with
# their log beside them. The final test (poet final-test, its default episodes, the pinned package) goes into
# the run's final_test.csv, which report.sh then reads instead of scoring the run again. A lane claims a job
# by a folder under outputs/ (git-ignored) holding its pid, so a new machine, or a lane started after the
# others stopped, resumes the jobs that were going. VARIANTS and SEEDS change the plan (and keep a lane at its
# BUDGET).
. "$(dirname "$0")/../pinned_worktree.sh"
commit=d325882
pin=$root/outputs/pinned/$commit
pinned_worktree $commit "$pin" || exit 1
quick_variants="random_target random sfl accel levels adr open-generalist"
curricula="sfl accel levels adr open-generalist"
plan_seeds=${SEEDS:-0 1 2 3 4}

medium_curriculum() {  # the README's rule, once every quick run has its final test: the curriculum with the
  # highest P(improvement) over random_target in distance on the hard set; nothing (status 1) before that
  local quick=$root/results/hard_comparison/quick dirs=() variant seed table
  for variant in $quick_variants; do
    for seed in $plan_seeds; do
      [ -f "$quick/$variant/seed_$seed/final_test.csv" ] || return 1
      dirs+=("$quick/$variant/seed_$seed")
    done
  done
  table=$(mktemp)
  (cd "$pin" && . .venv/bin/activate && poet compare "${dirs[@]}" --final --test-set hard \
    --reference "random (region=hard)" --csv "$table" > /dev/null 2>&1) || { rm -f "$table"; return 1; }
  python3 - "$table" $curricula <<'PICK'
import csv, sys
rows = [row for row in csv.DictReader(open(sys.argv[1])) if row["algorithm"] in sys.argv[2:] and row["improvement"]]
print(max(rows, key=lambda row: float(row["improvement"]))["algorithm"])
PICK
  local picked=$?; rm -f "$table"; return $picked
}

plan_variants() {  # the variants of budget $1's plan: VARIANTS if set; at medium, random_target and the chosen
  # curriculum (random_target alone until the quick round is scored); else all seven arms
  if [ -n "${VARIANTS:-}" ]; then echo "$VARIANTS"
  elif [ "$1" = medium ]; then echo "random_target $(medium_curriculum)"
  else echo "$quick_variants"; fi
}

algorithm_of() { case $1 in random_target) echo random ;; *) echo "$1" ;; esac; }
config_of() { case $1 in random_target) echo "$root/runs/hard_comparison/random_on_target.json" ;; esac; }

finished() {  # the pinned package's word on one run directory
  [ -f "$1/run.json" ] && (cd "$pin" && . .venv/bin/activate && poet status "$1" 2>/dev/null) | grep -q "^all 1 run(s) finished"
}

run_one() {
  local variant=$1 seed=$2 budget=$3 algorithm config out
  algorithm=$(algorithm_of "$variant"); config=$(config_of "$variant")
  out=$root/results/hard_comparison/$budget/$variant/seed_$seed
  (
    cd "$pin" && . .venv/bin/activate
    if [ -f "$out/run.json" ]; then
      poet run "$algorithm" --out "$out" --resume --local --no-progress >> "$out.log" 2>&1
    else
      mkdir -p "$(dirname "$out")"
      poet run "$algorithm" --budget "$budget" ${config:+--config "$config"} --seed "$seed" --out "$out" \
        --local --no-progress > "$out.log" 2>&1
    fi
  )
}

claim() {  # take the run whose claim folder is $1 unless a live lane has it; a dead lane's claim is taken over
  (
    flock 9
    # a live lane: its pid still runs this script (not another process given the pid since)
    if [ -f "$1/lane" ] && grep -qs hard_comparison/run.sh "/proc/$(cat "$1/lane")/cmdline"; then exit 1; fi
    mkdir -p "$1" && echo $$ > "$1/lane"
  ) 9> "$(dirname "$1")/.lock"
}

score_one() {  # the final test of one finished run
  local out=$root/results/hard_comparison/$3/$1/seed_$2
  (cd "$pin" && . .venv/bin/activate && poet final-test "$out" --local >> "$out.log" 2>&1)
}

next_job() {  # "train|score VARIANT SEED": the plan's first job that no live lane holds, claimed for this lane
  local budget=$1 claims=$2 seed variant out variants
  variants=$(plan_variants "$budget")  # read again at each job: the medium curriculum is chosen on the way
  for seed in $plan_seeds; do
    for variant in $variants; do
      out=$root/results/hard_comparison/$budget/$variant/seed_$seed
      if ! finished "$out"; then
        claim "$claims/${variant}_$seed" || continue  # another lane has it, or this lane tried it and it failed
        echo "train $variant $seed"; return 0
      elif [ ! -f "$out/final_test.csv" ]; then
        claim "$claims/score_${variant}_$seed" || continue
        echo "score $variant $seed"; return 0
      fi
    done
  done
  return 1
}

case ${1:-} in
  prepare) exit 0 ;;
  lane)
    budget=${2:-quick}
    claims=$root/outputs/hard_comparison_claims/$budget
    mkdir -p "$claims"
    # the plan is read from its start after each job, so a job a stopped lane left is taken up
    while taken=$(next_job "$budget" "$claims"); do
      read -r job variant seed <<< "$taken"
      echo "$(date -u +%FT%TZ) lane $$: $job $variant seed $seed ($budget)"
      "${job/train/run}_one" "$variant" "$seed" "$budget" \
        || echo "$(date -u +%FT%TZ) lane $$: $job $variant seed $seed failed, see its log"
    done
    echo "$(date -u +%FT%TZ) lane $$: nothing left to take at $budget"
    # the quick round done (or held by the other lane), a lane goes on to the medium round
    if [ "$budget" = quick ] && [ -z "${VARIANTS:-}" ]; then exec "$0" lane medium; fi ;;
  ""|-h|--help) sed -n '2,17p' "$0"; exit 2 ;;
  *) run_one "$1" "${2:?usage: $0 VARIANT SEED [BUDGET]}" "${3:-quick}" ;;
esac
