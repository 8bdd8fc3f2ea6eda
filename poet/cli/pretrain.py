"""poet pretrain and poet plot pretrain: the flat-ground policy and its learning curve."""

from __future__ import annotations

import dataclasses

from poet.cli.common import UserError, cluster, parent, write_csv


def cmd_pretrain(args) -> int:
    from poet.learner.pretrain import PretrainConfig, Pretraining
    from poet.learner.workers import make_pool
    from poet.records.config import load_config

    config = load_config(PretrainConfig, args.config) if args.config else None
    if args.init:
        if args.resume:
            raise UserError("--init starts a new run; a resumed run keeps its own start")
        config = dataclasses.replace(config or PretrainConfig(), init_policy=args.init)
    run = Pretraining(args.out, config=config, seed=args.seed, iterations=args.iterations, resume=args.resume)
    pool = make_pool(workers=args.workers, address=args.address, local=args.local)
    try:
        state = run.run(pool, progress=not args.no_progress, tensorboard=not args.no_tensorboard)
    finally:
        pool.close()
    print(f"done: {state['iteration']} iterations, {state['env_steps']} env steps, "
          f"best eval reward {state['best_eval_reward']:.3f}; policies in {args.out}")
    return 0


def cmd_plot_pretrain(args) -> int:
    from poet.analysis.plots import chain_metrics, plot_metrics_frame

    frame = chain_metrics(args.metrics)  # read once, for the figure and the CSV
    path = plot_metrics_frame(frame, args.out, window=args.window)
    if args.write_csv:
        write_csv(frame, args.write_csv)
        print(f"wrote {args.write_csv}")
    print(f"wrote {path}")
    return 0


def add_parsers(commands, plots) -> None:
    pretrain = commands.add_parser("pretrain", help="train the flat-ground policy with ARS from zero parameters",
                                   parents=[cluster(), parent("resume", "no-progress", "no-tensorboard")])
    pretrain.add_argument("--out", required=True, help="run directory (never overwritten without --resume)")
    pretrain.add_argument("--iterations", type=int, help="total ARS iterations (default from the config)")
    pretrain.add_argument("--seed", type=int, help="run seed (default 0)")
    pretrain.add_argument("--config", help="JSON file overriding PretrainConfig fields")
    pretrain.add_argument("--init", metavar="POLICY",
                          help="start from this policy file instead of zero parameters (a second training phase)")
    pretrain.set_defaults(handler=cmd_pretrain)

    plot = plots.add_parser("pretrain", help="learning curve of a pre-training run")
    plot.add_argument("--metrics", required=True, nargs="+", metavar="CSV[:N]",
                      help="a run's metrics.csv, or the phases of a training in order, each but the last "
                           "as PATH:N (N = iterations of the policy the next phase started from)")
    plot.add_argument("--write-csv", help="also write the (chained) metrics to this CSV")
    plot.add_argument("--out", required=True, help="PNG file to write")
    plot.add_argument("--window", type=int, default=10, help="rolling-mean window (iterations)")
    plot.set_defaults(handler=cmd_plot_pretrain)
