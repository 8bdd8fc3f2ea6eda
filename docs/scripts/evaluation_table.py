"""A markdown table, one column per policy, of `poet evaluate --json` reports: distance and falls per terrain.

    python docs/scripts/evaluation_table.py NAME=REPORT.json [NAME=REPORT.json ...]

For example the flagship's table on fresh terrain seeds (docs/curricula.md):

    python docs/scripts/evaluation_table.py \
        pre-trained=docs/flagship_open_generalist/fresh_seeds_pretrained.json \
        flagship=docs/flagship_open_generalist/fresh_seeds_flagship.json
"""
import json
import sys

columns = []
for argument in sys.argv[1:]:
    name, _, path = argument.partition("=")
    with open(path) as stream:
        columns.append((name, json.load(stream)["episodes"]))
terrains = list(dict.fromkeys(row["terrain"] for _, episodes in columns for row in episodes))


def cell(episodes) -> str:
    distance = sum(row["distance_m"] for row in episodes) / len(episodes)
    return f"{distance:.2f} m, {sum(bool(row['fell']) for row in episodes)}/{len(episodes)}"


print("| terrain | " + " | ".join(name for name, _ in columns) + " |")
print("| --- |" + " --- |" * len(columns))
for terrain in terrains:
    print(f"| {terrain} | " + " | ".join(cell([r for r in episodes if r["terrain"] == terrain])
                                        for _, episodes in columns) + " |")
print("| all | " + " | ".join(f"**{cell(episodes)}**" for _, episodes in columns) + " |")
