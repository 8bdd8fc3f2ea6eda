"""poet archive and poet plot archive: a run's terrain archive."""

from __future__ import annotations

import json
from pathlib import Path

from poet.cli.common import UserError, write_csv


def _archive_run(run_dir):
    from poet.analysis.archives import read_archive

    archive = read_archive(run_dir)
    info = json.loads((Path(run_dir) / "run.json").read_text())
    return archive, int(info.get("seed", 0)), info


def _archive_options_conflict(args) -> str | None:
    """The first pair of `poet archive` options that cannot go together, said as a message; None if none."""
    views = [flag for flag, given in (("--lineage", args.lineage is not None), ("--by-type", args.by_type),
                                      ("--render", bool(args.render))) if given]
    if len(views) > 1:
        return f"{views[0]} and {views[1]} are different views; give one"
    ignored = {"--lineage": ("--sort", "--status", "--csv", "--top", "--region"), "--by-type": ("--sort", "--top"),
               "--render": ("--csv",)}.get(views[0] if views else None, ("--top",))
    given = {"--sort": args.sort != "created", "--status": args.status is not None, "--csv": bool(args.csv),
             "--top": args.top is not None, "--region": bool(args.region)}
    for flag in ignored:
        if given[flag]:
            return f"{flag} has no effect " + (f"with {views[0]}" if views else "without --render")
    return None


def _in_region(archive, spec: str):
    """The archive's entries inside the region ``spec`` names, said on stderr as a share of all of them."""
    import sys

    from poet.analysis.archives import in_region
    from poet.curricula.parts.sources import load_region

    region = load_region(spec)
    inside = in_region(archive, region)
    print(f"{len(inside)} of {len(archive)} archive entries ({len(inside) / max(len(archive), 1):.0%}) lie in region "
          f"{region.name}", file=sys.stderr)
    return inside


def cmd_archive(args) -> int:
    from poet.analysis.archives import archive_table, lineage
    from poet.analysis.plots import plot_archive_gallery
    from poet.curricula.parts.environment import Environment
    from terrains import ENCODING_NAMES

    conflict = _archive_options_conflict(args)
    if conflict:
        raise UserError(conflict)
    archive, run_seed, info = _archive_run(args.run)
    if args.region:
        archive = _in_region(archive, args.region)
    if args.lineage is not None:
        chain = lineage(archive, args.lineage)
        table = archive_table(archive.set_index("env_id").loc[[int(r["env_id"]) for r in chain]].reset_index())
        order = {int(r["env_id"]): i for i, r in enumerate(chain)}
        table = table.sort_values("env_id", key=lambda ids: ids.map(order))
        print(table.to_string(index=False))
        root = chain[-1]
        flat = all(float(root[name]) == 0.0 for name in ENCODING_NAMES)
        print(f"{len(chain) - 1} generation(s) back to env {int(root['env_id'])}" + (" (flat ground)" if flat else ""))
        return 0
    if args.by_type:
        from poet.analysis.archives import archive_by_type

        summary = archive_by_type(archive, status=args.status)
        if summary.empty:
            raise UserError("no env in the archive matches; nothing to summarise")
        if args.csv:
            write_csv(summary, args.csv)
        print(summary.to_string(index=False, float_format=lambda v: f"{v:.3f}"))
        print("mean height parameter of each type over the entries of each dominant type; entries, not steps")
        return 0
    table = archive_table(archive, sort=args.sort, status=args.status)
    if args.render:
        top = table.head(args.top) if args.top else table
        if top.empty:
            raise UserError("no env in the archive matches; nothing to render")
        seeds_per_env = int(info.get("config", {}).get("terrain_seeds_per_env", 4))
        rows = []
        for row in archive.set_index("env_id").loc[top["env_id"]].reset_index().to_dict("records"):
            env = Environment.make(int(row["env_id"]), [float(row[n]) for n in ENCODING_NAMES], run_seed=run_seed,
                                   seeds_per_env=seeds_per_env)
            rows.append({**row, "terrain_seed": env.terrain_seeds[0]})
        plot_archive_gallery(rows, args.render)
        print(f"wrote {args.render}: {len(rows)} envs (sorted by {args.sort}), each on its first training terrain seed")
        return 0
    if args.csv:
        write_csv(table, args.csv)
    import pandas as pd

    with pd.option_context("display.max_rows", None, "display.width", 200):
        print(table.to_string(index=False))
    return 0


def cmd_plot_archive(args) -> int:
    from poet.analysis.plots import plot_archive_spread

    archive, _, _ = _archive_run(args.run)
    plot_archive_spread(archive, args.out)
    print(f"wrote {args.out}: {len(archive)} envs")
    return 0


def add_parsers(commands, plots) -> None:
    archive = commands.add_parser("archive", help="a run's terrain archive: table, gallery, lineage")
    archive.add_argument("run", help="a run directory")
    archive.add_argument("--sort", default="created", choices=["novelty", "created", "score"],
                         help="novelty, created (default) or score")
    archive.add_argument("--status", choices=["active", "retired"], help="only active or retired envs")
    archive.add_argument("--csv", help="also write the table here")
    archive.add_argument("--render", metavar="FILE.png", help="draw the envs' terrains into a gallery instead")
    archive.add_argument("--top", type=int, help="with --render: only the first N of the sorted table")
    archive.add_argument("--lineage", type=int, metavar="ENV", help="the env's ancestors back to the first env")
    archive.add_argument("--by-type", action="store_true",
                         help="what the run trained on: entries per dominant type and each type's mean height")
    archive.add_argument("--region", metavar="NAME|FILE",
                         help="only the envs inside this region of the encoding space (a shipped region's name, "
                              "such as hard, or a region file), with their share of the archive")
    archive.set_defaults(handler=cmd_archive)

    spread = plots.add_parser("archive", help="how a run's terrain archive spread over the encoding space")
    spread.add_argument("run", help="a run directory")
    spread.add_argument("--out", required=True, help="PNG file to write")
    spread.set_defaults(handler=cmd_plot_archive)
