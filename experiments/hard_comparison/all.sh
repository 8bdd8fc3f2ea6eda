#!/usr/bin/env bash
# Both lanes of issue 42's comparison in the background (one run per core, without Ray), each taking the
# plan's runs in order; run again after a stop or on a new machine to resume. usage: experiments/hard_comparison/all.sh [BUDGET]
here=$(cd "$(dirname "$0")" && pwd)
"$here/run.sh" prepare || exit 1
root=$(git -C "$here" rev-parse --show-toplevel)
mkdir -p "$root/outputs"
for lane in 1 2; do
  nohup "$here/run.sh" lane "${1:-quick}" >> "$root/outputs/hard_comparison_lane$lane.log" 2>&1 &
  sleep 20  # the first lane claims its run before the second looks
done
echo "two lanes started; watch them with: poet status $root/results/hard_comparison/${1:-quick}"
