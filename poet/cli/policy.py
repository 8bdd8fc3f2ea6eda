"""poet policy show and migrate: what a policy file is, and policy files of older observation layouts."""

from __future__ import annotations

import json


def cmd_policy_show(args) -> int:
    from policies.files import load_policy, training_chain
    from policies.network import hidden_size_of

    params, stats, metadata = load_policy(args.policy)
    chain = training_chain(metadata)
    summary = {"path": str(args.policy), "hidden_size": hidden_size_of(params.size, stats.size),
               "observation_version": metadata["observation_version"], "observation_size": stats.size,
               "parameters": int(params.size), "observation_samples": stats.count, "chain": chain,
               "chain_env_steps": sum(int(link["env_steps"] or 0) for link in chain)}
    if args.json:
        print(json.dumps(summary, indent=1))
        return 0
    print(f"{args.policy}: a GRU of {summary['hidden_size']} units reading {stats.size} observation values "
          f"({summary['observation_version']}), {params.size:,} parameters, normaliser from {stats.count:,.0f} samples")
    for depth, link in enumerate(chain):
        parts = [link["kind"] or "policy"]
        if link["trained_by"]:
            parts.append(f"trained by {link['trained_by']}")
        parts += [f"{name} {link[name]}" for name in ("seed", "iteration") if link[name] is not None]
        if link["env_steps"] is not None:
            parts.append(f"{int(link['env_steps']):,} env steps")
        where = "this file" if link["path"] is None else f"from {link['path']}"
        print(f"  {where}: {', '.join(parts)}")
    print(f"{summary['chain_env_steps']:,} env steps in the {len(chain)} recorded phases")
    return 0


def cmd_policy_migrate(args) -> int:
    from policies.migrate import migrate_policy_file

    metadata = migrate_policy_file(args.policy, args.out)
    source = metadata["migrated_from"]
    if source["exact"]:
        how = "acts exactly as the old one did; it ignores the yaw-rate command until trained on it"
    else:
        how = ("acts as the old one did while on course; it used its heading input, which v3 no longer has "
               "(the heading loop sets a yaw-rate command instead, which it ignores until trained on it)")
    print(f"wrote {args.out}: {source['observation_version']} -> {metadata['observation_version']}, {how}")
    return 0


def add_parsers(commands) -> None:
    policy = commands.add_parser("policy", help="policy files").add_subparsers(
        dest="policy_command", required=True, metavar="SUBCOMMAND")
    show = policy.add_parser("show", help="what a policy file is: its layout and the training phases behind it")
    show.add_argument("policy", help="a policy .npz file")
    show.add_argument("--json", action="store_true", help="print it as JSON")
    show.set_defaults(handler=cmd_policy_show)
    migrate = policy.add_parser("migrate", help="turn a policy of an old observation layout (v1, v2) into today's (v3)")
    migrate.add_argument("policy", help="a policy .npz file of layout a1-pmtg-obs-v1 or a1-pmtg-obs-v2")
    migrate.add_argument("--out", required=True, help="the new policy file (must not exist)")
    migrate.set_defaults(handler=cmd_policy_migrate)
