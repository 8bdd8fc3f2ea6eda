"""poet rollout, poet evaluate, poet render: episodes of the trajectory generators or of a policy file."""

from __future__ import annotations

import json
import math

from poet.cli.common import UserError, parent, parse_encoding


def cmd_rollout(args) -> int:
    from envs import A1TerrainEnv
    from poet.learner.rollout import ZeroPolicy, run_episode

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


def _terrains_from_args(args) -> list[dict]:
    from terrains import load_encodings, named_test_set

    chosen = [bool(args.encoding), bool(args.encodings), bool(args.test_set)]
    if sum(chosen) > 1:
        raise UserError("give at most one of --encoding, --encodings and --test-set")
    if args.test_set:
        return named_test_set(args.test_set)
    if args.encodings:
        return load_encodings(args.encodings)
    text = args.encoding or "0,0,0,0,0,0,0,0"
    return [{"name": "flat" if text == "0,0,0,0,0,0,0,0" else text, "encoding": parse_encoding(text), "seed": args.seed}]


def cmd_evaluate(args) -> int:
    from poet.commands.evaluate import evaluate_policy_file

    if (args.push_force is None) != (args.push_time is None):
        raise UserError("--push-force and --push-time go together")
    if args.episodes < 1 or args.terrain_seeds < 1:
        raise UserError("--episodes and --terrain-seeds must be at least 1")
    heading_gain = args.heading_gain
    if args.yaw_rate is not None:
        if heading_gain not in (None, 0.0):
            raise UserError("--yaw-rate turns the heading loop off; leave out --heading-gain or give 0")
        if not math.isfinite(args.yaw_rate):
            raise UserError("--yaw-rate must be a finite number (rad/s)")
        heading_gain = 0.0
    if heading_gain is not None and not (math.isfinite(heading_gain) and heading_gain >= 0):
        raise UserError("--heading-gain must be a number at least 0")
    report = evaluate_policy_file(
        args.policy, _terrains_from_args(args), episodes=args.episodes, seed=args.seed, pushes=args.pushes,
        push_force=args.push_force, push_time=args.push_time, friction=args.friction, frames_dir=args.frames,
        terrain_seeds=args.terrain_seeds, heading_gain=heading_gain, yaw_rate=args.yaw_rate or 0.0,
    )
    if args.json:
        print(json.dumps(report))
        return 0
    print(f"{'terrain':<16}{'t_seed':>7}{'seed':>6}{'distance_m':>12}{'fell':>7}{'steps':>7}{'reward':>10}{'heading_deg':>13}")
    for row in report["episodes"]:
        print(f"{row['terrain'][:15]:<16}{row['terrain_seed']:>7}{row['seed']:>6}{row['distance_m']:>12.3f}{str(row['fell']):>7}"
              f"{row['steps']:>7}{row['reward']:>10.3f}{row['final_heading_deg']:>13.1f}")
    summary = report["summary"]
    print(f"summary: mean distance {summary['mean_distance_m']:.3f} m, falls {summary['falls']}/{summary['episodes']}, "
          f"mean reward {summary['mean_reward']:.3f}, final |heading| median {summary['median_abs_heading_deg']:.1f} "
          f"max {summary['max_abs_heading_deg']:.1f} deg, mean |yaw rate - command| "
          f"{summary['mean_abs_yaw_rate_error']:.3f} rad/s")
    return 0


def cmd_render(args) -> int:
    from poet.commands.render import render_gif

    encoding = parse_encoding(args.encoding)
    summary = render_gif(args.policy, encoding, args.out, seed=args.seed, fps=args.fps, width=args.width,
                         terrain_seed=args.terrain_seed, seconds=args.seconds)
    print(f"wrote {args.out}: {summary['frames']} frames at {args.fps} fps, {summary['bytes'] / 1e6:.2f} MB; "
          f"the robot walked {summary['distance']:.2f} m" + (" and fell" if summary["fell"] else ""))
    return 0


def add_parsers(commands) -> None:
    from terrains.test_set import TEST_SETS

    rollout = commands.add_parser("rollout", help="run one zero-action episode (trajectory generators alone)",
                                  parents=[parent("json")])
    rollout.add_argument("--encoding", default="0,0,0,0,0,0,0,0", help="8 comma-separated values in [0,1]")
    rollout.add_argument("--seed", type=int, default=0, help="episode and terrain seed")
    rollout.add_argument("--reward", default="thesis", choices=["thesis", "energy"])
    rollout.add_argument("--frames", help="write PNG frames to this folder")
    rollout.set_defaults(handler=cmd_rollout)

    evaluate = commands.add_parser("evaluate", help="run a policy file's episodes without learning",
                                   parents=[parent("json")])
    evaluate.add_argument("--policy", required=True, help="a policy .npz file")
    evaluate.add_argument("--encoding", help="8 comma-separated values in [0,1] (default flat)")
    evaluate.add_argument("--encodings", help="a JSON file of terrains")
    evaluate.add_argument("--test-set", nargs="?", const="handmade", choices=tuple(TEST_SETS), metavar="NAME",
                          help="a shipped held-out test set: handmade (the default), broad or hard")
    evaluate.add_argument("--episodes", type=int, default=10, help="episodes per terrain")
    evaluate.add_argument("--seed", type=int, default=0, help="first episode seed (and terrain seed for --encoding)")
    evaluate.add_argument("--pushes", action="store_true", help="random N(0, 30 N) pushes at every action")
    evaluate.add_argument("--push-force", type=float, help="one sideways (+y) push of this many newtons ...")
    evaluate.add_argument("--push-time", type=float, help="... for one physics step at this time (s)")
    evaluate.add_argument("--friction", type=float, help="fixed foot friction (default U(0.4, 0.8) per episode)")
    evaluate.add_argument("--terrain-seeds", type=int, default=1, metavar="K",
                          help="run each terrain on its terrain seed and the K-1 after it (default 1)")
    evaluate.add_argument("--heading-gain", type=float,
                          help="the heading loop's gain (1/s; default envs.commands.HEADING_GAIN; 0 = off)")
    evaluate.add_argument("--yaw-rate", type=float,
                          help="a constant yaw-rate command (rad/s, + = left) with the heading loop off")
    evaluate.add_argument("--frames", help="write PNG frames of every episode under this folder")
    evaluate.set_defaults(handler=cmd_evaluate)

    render = commands.add_parser("render", help="an animated GIF of one rollout, the camera following the robot")
    render.add_argument("--policy", required=True, help="a policy .npz file")
    render.add_argument("--encoding", default="0,0,0,0,0,0,0,0", help="8 comma-separated values in [0,1]")
    render.add_argument("--out", required=True, help="GIF file to write")
    render.add_argument("--seed", type=int, default=0, help="episode seed")
    render.add_argument("--terrain-seed", type=int, default=0, help="terrain seed")
    render.add_argument("--fps", type=int, default=15, help="frames per second of the GIF (at most 60)")
    render.add_argument("--width", type=int, default=240, help="frame width in pixels (height is 3/4 of it)")
    render.add_argument("--seconds", type=float, default=7.0, help="how much of the 7-s episode to show")
    render.set_defaults(handler=cmd_render)
