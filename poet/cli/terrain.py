"""poet terrain render, poet terrain sample: pictures of terrains and broad test sets."""

from __future__ import annotations

import json
from pathlib import Path

from poet.cli.common import UserError, parse_encoding


def cmd_terrain_render(args) -> int:
    from terrains import heightfield, load_encodings, named_test_set
    from terrains.render import render_heightmaps

    items = []
    if args.test_set:
        items += named_test_set(args.test_set)
    if args.encodings:
        items += load_encodings(args.encodings)
    for text in args.encoding:
        items.append({"name": text, "encoding": parse_encoding(text), "seed": args.seed})
    if not items:
        raise UserError("give at least one encoding, --encodings FILE or --test-set")
    pictures = []
    for item in items:
        label = f"{item['name']}  seed {item['seed']}\n[" + ", ".join(f"{v:.2f}" for v in item["encoding"]) + "]"
        pictures.append((label, heightfield(item["encoding"], item["seed"])))
    path = render_heightmaps(pictures, args.out)
    print(f"wrote {path} ({len(pictures)} terrains)")
    return 0


def cmd_terrain_sample(args) -> int:
    from terrains.test_set import draw_broad_test_set

    out = Path(args.out)
    if out.exists():
        raise UserError(f"{out} exists; choose another --out")
    terrains = draw_broad_test_set(args.count, seed=args.seed, first_terrain_seed=args.first_terrain_seed)
    document = {"version": 1, "description": (
        f"Broad held-out test terrains: {args.count} encodings drawn by 'poet terrain sample --count {args.count} "
        f"--seed {args.seed} --first-terrain-seed {args.first_terrain_seed}' (terrains.test_set.draw_broad_test_set: "
        "k of the four types present, k uniform in 1..4, the k types uniform among subsets of that size, their "
        "parameters uniform in [0, 1]). Never trained on."), "seed": args.seed, "terrains": terrains}
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(document, indent=1) + "\n")
    print(f"wrote {out} ({len(terrains)} terrains)")
    return 0


def add_parsers(commands) -> None:
    from terrains.test_set import TEST_SETS

    terrain = commands.add_parser("terrain", help="terrain tools").add_subparsers(
        dest="terrain_command", required=True, metavar="SUBCOMMAND")
    render = terrain.add_parser("render", help="draw heightmaps of encodings to a PNG")
    render.add_argument("encoding", nargs="*", help="8 comma-separated values in [0,1]")
    render.add_argument("--seed", type=int, default=0, help="terrain seed for encodings given here")
    render.add_argument("--test-set", nargs="?", const="handmade", choices=tuple(TEST_SETS), metavar="NAME",
                        help="also draw a shipped test set: handmade (the default), broad or hard")
    render.add_argument("--encodings", help="a JSON file of terrains to draw")
    render.add_argument("--out", required=True, help="PNG file to write")
    render.set_defaults(handler=cmd_terrain_render)
    sample = terrain.add_parser("sample", help="draw a broad test set: encodings from the broad test distribution")
    sample.add_argument("--count", type=int, default=60, help="terrains to draw (default 60)")
    sample.add_argument("--seed", type=int, required=True, help="the draw's seed")
    sample.add_argument("--first-terrain-seed", type=int, default=200, help="terrain seed of the first terrain")
    sample.add_argument("--out", required=True, help="JSON file to write (never overwritten)")
    sample.set_defaults(handler=cmd_terrain_sample)
