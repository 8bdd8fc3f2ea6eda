"""The ``poet`` command line."""

from __future__ import annotations

import argparse
import json
import sys


class UserError(Exception):
    """Bad input from the user: printed as one line, exit status 2."""


def parse_encoding(text: str) -> list[float]:
    from terrains import validate_encoding

    try:
        values = [float(part) for part in text.replace(" ", "").split(",") if part != ""]
    except ValueError:
        raise UserError(f"encoding {text!r} must be 8 comma-separated numbers in [0, 1]") from None
    try:
        return [float(v) for v in validate_encoding(values)]
    except ValueError as error:
        raise UserError(str(error)) from None


# --------------------------------------------------------------------- commands
def cmd_terrain_render(args) -> int:
    from terrains import default_test_set, heightfield, load_encodings
    from terrains.render import render_heightmaps

    items = []
    if args.test_set:
        items += default_test_set()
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


def cmd_rollout(args) -> int:
    from envs import A1TerrainEnv
    from poet.rollout import ZeroPolicy, run_episode

    encoding = parse_encoding(args.encoding)
    env = A1TerrainEnv(encoding=encoding, terrain_seed=args.seed, reward=args.reward)
    result = run_episode(env, ZeroPolicy(), seed=args.seed, frames_dir=args.frames)
    env.close()
    if args.json:
        print(json.dumps(result.to_dict()))
        return 0
    print(f"encoding  {', '.join(f'{v:g}' for v in encoding)}  seed {args.seed}")
    print(f"distance  {result.distance:.3f} m along x in {result.steps} steps ({result.steps / 60:.2f} s)")
    print(f"fell      {result.fell}")
    print(f"reward    {result.reward:.3f}")
    for name, value in result.reward_parts.items():
        print(f"  {name:<18}{value:+.4f}")
    if args.frames:
        print(f"frames in {args.frames}")
    return 0


def cmd_bench_env(args) -> int:
    from poet.bench import bench_env

    result = bench_env(steps=args.steps, rounds=args.rounds)
    if args.json:
        print(json.dumps(result))
    else:
        for key, value in result.items():
            print(f"{key:<22}{value}")
    return 0


# --------------------------------------------------------------------- parser
def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="poet", description="Open-ended curriculum learning of legged locomotion.")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    terrain = commands.add_parser("terrain", help="terrain tools").add_subparsers(
        dest="terrain_command", required=True, metavar="SUBCOMMAND"
    )
    render = terrain.add_parser("render", help="draw heightmaps of encodings to a PNG")
    render.add_argument("encoding", nargs="*", help="8 comma-separated values in [0,1]")
    render.add_argument("--seed", type=int, default=0, help="terrain seed for encodings given here")
    render.add_argument("--test-set", action="store_true", help="also draw the shipped test set")
    render.add_argument("--encodings", help="a JSON file of terrains to draw")
    render.add_argument("--out", required=True, help="PNG file to write")
    render.set_defaults(handler=cmd_terrain_render)

    rollout = commands.add_parser("rollout", help="run one zero-action episode (trajectory generators alone)")
    rollout.add_argument("--encoding", default="0,0,0,0,0,0,0,0", help="8 comma-separated values in [0,1]")
    rollout.add_argument("--seed", type=int, default=0, help="episode and terrain seed")
    rollout.add_argument("--reward", default="thesis", choices=["thesis", "energy"])
    rollout.add_argument("--frames", help="write PNG frames to this folder")
    rollout.add_argument("--json", action="store_true", help="print one JSON object")
    rollout.set_defaults(handler=cmd_rollout)

    bench = commands.add_parser("bench", help="benchmarks").add_subparsers(
        dest="bench_command", required=True, metavar="SUBCOMMAND"
    )
    bench_env = bench.add_parser("env", help="simulation speed against bare physics")
    bench_env.add_argument("--steps", type=int, default=1200)
    bench_env.add_argument("--rounds", type=int, default=5)
    bench_env.add_argument("--json", action="store_true")
    bench_env.set_defaults(handler=cmd_bench_env)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.handler(args)
    except (UserError, ValueError) as error:
        print(f"poet: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
