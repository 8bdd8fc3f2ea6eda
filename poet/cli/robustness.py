"""poet robustness: policies against pushes, payload, friction and roughness."""

from __future__ import annotations

import json
from pathlib import Path

from poet.cli.common import UserError, cluster


def cmd_robustness(args) -> int:
    from poet.commands.robustness import (
        DEFAULT_LEVELS,
        check_levels,
        plot_test,
        policy_labels,
        run_suite,
        summarise,
        write_rows,
    )
    from poet.records.rundir import project_path
    from policies.files import env_settings_of, load_policy

    tests = [t.strip() for t in args.tests.split(",") if t.strip()]
    levels = {}
    for test in tests:
        levels[test] = check_levels(test, DEFAULT_LEVELS.get(test, ()))
    for text in args.levels or []:
        test, _, values = text.partition("=")
        if test not in levels:
            raise UserError(f"--levels {text!r}: {test!r} is not one of the tests run ({', '.join(tests)})")
        try:
            levels[test] = check_levels(test, [float(v) for v in values.split(",")])
        except ValueError as error:
            raise UserError(str(error) if "level" in str(error) else f"--levels {text!r}: give TEST=v1,v2,...") from None
    if args.episodes < 1:
        raise UserError("--episodes must be at least 1")
    policies, env_settings = [], []
    for path, label in zip(args.policy, policy_labels(args.policy)):
        params, stats, metadata = load_policy(path)
        policies.append((label, params, stats))
        env_settings.append(env_settings_of(metadata))
    out = Path(args.out)
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise UserError(f"{out} is not empty; give a new --out")
    from poet.learner.workers import make_pool

    pool = make_pool(workers=args.workers, address=args.address, local=args.local)
    try:
        rows = run_suite(pool, policies, levels=levels, episodes=args.episodes, seed=args.seed,
                         env_settings=env_settings)
    finally:
        pool.close()
    out.mkdir(parents=True, exist_ok=True)
    write_rows(rows, out / "robustness.csv")
    summary = summarise(rows)
    summary.to_csv(out / "summary.csv", index=False)
    (out / "suite.json").write_text(json.dumps({"policies": [project_path(p) for p in args.policy], "levels": levels,
                                                "episodes": args.episodes, "seed": args.seed}, indent=2))
    for test in levels:
        plot_test(summary, test, out / f"robustness_{test}.png")
    print(f"wrote {out}: {len(rows)} episodes; robustness.csv, summary.csv and one plot per test ({', '.join(levels)})")
    width = max(len(label) for label, _, _ in policies) + 2
    for (policy, test), own in summary.groupby(["policy", "test"], sort=False):
        print(f"  {policy:<{width}}{test:<10} survival {own['survival'].mean():.2f}, "
              f"distance {own['mean_distance_m'].mean():.2f} m (mean over levels)")
    return 0


def add_parsers(commands) -> None:
    robustness = commands.add_parser("robustness", help="survival and distance of policies against pushes, payload, "
                                     "friction and terrain roughness", parents=[cluster()])
    robustness.add_argument("--policy", required=True, action="append", metavar="FILE", help="a policy .npz (repeat)")
    robustness.add_argument("--out", required=True, help="a new directory for the CSVs and plots")
    robustness.add_argument("--tests", default="push,payload,friction,roughness", help="which tests, comma-separated")
    robustness.add_argument("--levels", action="append", metavar="TEST=v1,v2,...", help="levels of one test")
    robustness.add_argument("--episodes", type=int, default=10, help="episodes per (policy, test, level)")
    robustness.add_argument("--seed", type=int, default=0, help="seed of the episodes, push times and directions")
    robustness.set_defaults(handler=cmd_robustness)
