"""A study's table and figures as it stands, from its database (read-only): for a study whose pinned code
writes them only when it ends (the learner's, results/tuning/learner).

    python experiments/tuning/figures.py results/tuning/learner results/tuning/learner_so_far

writes PREFIX.csv (a row per trial begun: state, objective, pruned step, env steps, settings), PREFIX.png (the
objective per trial, the best so far) and PREFIX_settings.png (the objective against each setting).
"""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from poet.commands.tune import (  # noqa: E402
    plot_settings,
    plot_trials,
    space_of,
    study_status,
    trials_table,
    write_trials_csv,
)

study, prefix = Path(sys.argv[1]), Path(sys.argv[2])
status = study_status(study)
parameters = space_of(status["identity"])
rows = trials_table(status["trials"], parameters)
write_trials_csv(rows, parameters, prefix.with_suffix(".csv"))
title = f"poet tune {status['identity']['algorithm']} ({status['identity']['budget']}), {len(rows)} trials begun"
plot_trials(rows, prefix.with_suffix(".png"), title=title)
plot_settings(rows, parameters, prefix.with_name(prefix.name + "_settings.png"), title=title)
