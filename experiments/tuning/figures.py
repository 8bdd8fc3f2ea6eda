"""A study's table and figures as it stands, from its database (read-only): for a study whose pinned code
writes them only when it ends (the learner's, results/tuning/learner).

    python experiments/tuning/figures.py results/tuning/learner results/tuning/learner_so_far

writes PREFIX.csv (a row per trial begun: state, objective, pruned step, env steps, settings), PREFIX.png (the
objective per trial, the best so far) and PREFIX_settings.png (the objective against each setting).
"""
import csv
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from poet.commands.tune import Parameter, plot_settings, plot_trials, study_status  # noqa: E402

study, prefix = Path(sys.argv[1]), Path(sys.argv[2])
status = study_status(study)
parameters = [Parameter(**{**fields, "choices": tuple(fields.get("choices", ()))})
              for fields in status["identity"]["space"].values()]
keys = [p.key for p in parameters]
rows = [{"trial": row["trial"], "state": row["state"],
         "objective": "" if row["objective"] is None else round(row["objective"], 4),
         "pruned_at_step": "" if row["pruned_at_step"] is None else row["pruned_at_step"],
         "env_steps": row["charged"], **{key: row["params"].get(key, "") for key in keys}}
        for row in status["trials"] if row["state"] != "waiting"]
with open(prefix.with_suffix(".csv"), "w", newline="") as stream:
    writer = csv.DictWriter(stream, fieldnames=["trial", "state", "objective", "pruned_at_step", "env_steps", *keys])
    writer.writeheader()
    writer.writerows(rows)
title = f"poet tune {status['identity']['algorithm']} ({status['identity']['budget']}), {len(rows)} trials begun"
plot_trials(rows, prefix.with_suffix(".png"), title=title)
plot_settings(rows, parameters, prefix.with_name(prefix.name + "_settings.png"), title=title)
