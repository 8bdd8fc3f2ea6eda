"""A markdown table, one column per policy, of `poet evaluate --json` reports: distance and falls per terrain.

    python experiments/scripts/evaluation_table.py NAME=REPORT.json [NAME=REPORT.json ...]

For example the flagship's table on fresh terrain seeds (docs/curricula.md):

    python experiments/scripts/evaluation_table.py \
        pre-trained=results/flagship_long/fresh_seeds_pretrained.json \
        flagship=results/flagship_long/fresh_seeds_flagship.json
"""
import json
import sys

columns = []
for argument in sys.argv[1:]:
    name, _, path = argument.partition("=")
    with open(path) as stream:
        columns.append((name, json.load(stream)["summary"]))  # poet evaluate's own totals, per terrain and in all
terrains = list(dict.fromkeys(terrain for _, summary in columns for terrain in summary["per_terrain"]))


def cell(scores: dict, episodes: int) -> str:
    return f"{scores['mean_distance_m']:.2f} m, {scores['falls']}/{episodes}"


print("| terrain | " + " | ".join(name for name, _ in columns) + " |")
print("| --- |" + " --- |" * len(columns))
for terrain in terrains:
    # Every terrain of a report has as many episodes (--episodes x --terrain-seeds).
    print(f"| {terrain} | " + " | ".join(cell(summary["per_terrain"][terrain],
                                              summary["episodes"] // len(summary["per_terrain"]))
                                         for _, summary in columns) + " |")
print("| all | " + " | ".join(f"**{cell(summary, summary['episodes'])}**" for _, summary in columns) + " |")
