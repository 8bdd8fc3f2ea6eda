"""poet bench: the benchmarks."""

from __future__ import annotations

import json
import math

from poet.cli.common import UserError, parent, print_report, read_config_object


def cmd_bench_ars(args) -> int:
    from poet.commands.bench import bench_ars

    if args.rounds < 1 or args.directions < 1 or args.bare_episodes < 2:
        raise UserError("--rounds and --directions must be at least 1, --bare-episodes at least 2")
    return print_report(bench_ars(directions=args.directions, episodes_seed=args.seed, rounds=args.rounds,
                                   bare_episodes=args.bare_episodes), args.json)


def cmd_bench_policy(args) -> int:
    from poet.commands.bench import bench_policy

    if args.episodes < 1:
        raise UserError("--episodes must be at least 1")
    from policies import PRETRAINED_FLAT

    if args.heading_gain is not None and not (math.isfinite(args.heading_gain) and args.heading_gain > 0):
        raise UserError("--heading-gain must be a positive number")
    policies = args.policy or [PRETRAINED_FLAT]
    if len(policies) == 1:
        return print_report(bench_policy(policies[0], episodes=args.episodes, seed=args.seed,
                                          heading_gain=args.heading_gain), args.json)
    # Several policies (choosing among snapshots): one line each, as they finish.
    for policy in policies:
        report = bench_policy(policy, episodes=args.episodes, seed=args.seed, heading_gain=args.heading_gain)
        if args.json:
            print(json.dumps(report), flush=True)
        else:
            print(f"{report['policy']}: flat {report['flat']['mean_distance_m']:.2f} m, falls: flat "
                  f"{report['flat']['falls']}, random pushes {report['random_pushes']['falls']}, strong push "
                  f"{report['strong_push']['falls']} of {args.episodes}; flat |heading| median "
                  f"{report['flat']['median_abs_heading_deg']:.1f} max {report['flat']['max_abs_heading_deg']:.1f} deg; "
                  f"|yaw rate error| at +-0.5: {report['tracking']['+0.50']['mean_abs_error']:.3f}, "
                  f"{report['tracking']['-0.50']['mean_abs_error']:.3f} rad/s; all goals met: {all(report['goals_met'].values())}", flush=True)
    return 0


def cmd_bench_gait(args) -> int:
    from poet.commands.bench import bench_gait
    from policies import PRETRAINED_FLAT

    if args.episodes < 1:
        raise UserError("--episodes must be at least 1")
    return print_report(bench_gait(args.policy or PRETRAINED_FLAT, episodes=args.episodes, seed=args.seed), args.json)


def cmd_bench_curriculum(args) -> int:
    from poet.commands.bench import bench_curriculum

    if args.pairs < 1:
        raise UserError("--pairs must be at least 1")
    return print_report(bench_curriculum(pairs=args.pairs, workers=args.workers, seed=args.seed), args.json)


def cmd_bench_grid(args) -> int:
    from poet.commands.bench import bench_grid

    if args.episodes < 1:
        raise UserError("--episodes must be at least 1")
    overrides = None
    if args.config:
        overrides = read_config_object(args.config, "config file")
    report = bench_grid(policy_path=args.policy, episodes=args.episodes, workers=args.workers, seed=args.seed,
                        grid_file=args.grid, config_overrides=overrides)
    if args.json:
        print(json.dumps(report))
        return 0
    print(f"{'cell':<14}{'score':>8}{'distance_m':>12}{'falls':>7}")
    for row in report["cells"]:
        print(f"{row['name']:<14}{row['score']:>8.2f}{row['distance_m']:>12.3f}{row['falls']:>4}/{report['episodes_per_cell']}")
    return 0


def cmd_bench_env(args) -> int:
    from poet.commands.bench import bench_env

    return print_report(bench_env(steps=args.steps, rounds=args.rounds), args.json)


def add_parsers(commands) -> None:
    bench = commands.add_parser("bench", help="benchmarks").add_subparsers(
        dest="bench_command", required=True, metavar="SUBCOMMAND")
    as_json = parent("json")
    bench_env = bench.add_parser("env", help="simulation speed against bare physics", parents=[as_json])
    bench_env.add_argument("--steps", type=int, default=1200)
    bench_env.add_argument("--rounds", type=int, default=5)
    bench_env.set_defaults(handler=cmd_bench_env)
    bench_ars = bench.add_parser("ars", help="ARS iteration time with 1 and 2 Ray workers and in-process",
                                 parents=[as_json])
    bench_ars.add_argument("--directions", type=int, default=32)
    bench_ars.add_argument("--seed", type=int, default=0)
    bench_ars.add_argument("--rounds", type=int, default=1, help="repeat the timings, report medians")
    bench_ars.add_argument("--bare-episodes", type=int, default=24,
                           help="episodes for the machine's own two-process scaling (no Ray)")
    bench_ars.set_defaults(handler=cmd_bench_ars)
    bench_policy = bench.add_parser("policy", help="a policy file on flat ground: walking, random pushes, the 4000 N "
                                    "strong push, against the goals", parents=[as_json])
    bench_policy.add_argument("--policy", nargs="+", default=None, metavar="FILE",
                              help="policy .npz files (default: the shipped pre-trained one); several: one line each")
    bench_policy.add_argument("--episodes", type=int, default=10, help="episodes (seeds) per condition")
    bench_policy.add_argument("--seed", type=int, default=0, help="first episode seed")
    bench_policy.add_argument("--heading-gain", type=float, help="the heading loop's gain (1/s; default "
                              "envs.commands.HEADING_GAIN)")
    bench_policy.set_defaults(handler=cmd_bench_policy)
    bench_curriculum = bench.add_parser("curriculum", help="one open-poet iteration: worker time in episodes and "
                                        "terrain changes", parents=[parent("workers", "json")])
    bench_curriculum.add_argument("--pairs", type=int, default=8)
    bench_curriculum.add_argument("--seed", type=int, default=0)
    bench_curriculum.set_defaults(handler=cmd_bench_curriculum)
    bench_grid = bench.add_parser("grid", help="a policy on every grid cell: the curricula's score, distance, falls",
                                  parents=[parent("workers", "json")])
    bench_grid.add_argument("--policy", help="a policy .npz file (default: the shipped pre-trained one)")
    bench_grid.add_argument("--grid", help="a grid file (default runs/grid.json)")
    bench_grid.add_argument("--config", help="curriculum config keys that change the score (e.g. the reward)")
    bench_grid.add_argument("--episodes", type=int, default=4, help="episodes per cell (one per terrain seed)")
    bench_grid.add_argument("--seed", type=int, default=0)
    bench_grid.set_defaults(handler=cmd_bench_grid)
    bench_gait = bench.add_parser("gait", help="a policy's gait on flat ground in numbers: base rocking, foot lift",
                                  parents=[as_json])
    bench_gait.add_argument("--policy", default=None, help="a policy .npz file (default: the shipped pre-trained one)")
    bench_gait.add_argument("--episodes", type=int, default=5)
    bench_gait.add_argument("--seed", type=int, default=0, help="first episode seed")
    bench_gait.set_defaults(handler=cmd_bench_gait)
