"""poet policy migrate: policy files of older observation layouts."""

from __future__ import annotations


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
    migrate = policy.add_parser("migrate", help="turn a policy of an old observation layout (v1, v2) into today's (v3)")
    migrate.add_argument("policy", help="a policy .npz file of layout a1-pmtg-obs-v1 or a1-pmtg-obs-v2")
    migrate.add_argument("--out", required=True, help="the new policy file (must not exist)")
    migrate.set_defaults(handler=cmd_policy_migrate)
