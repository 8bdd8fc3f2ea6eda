"""``poet report``: one self-contained HTML page of runs and sweeps.

``FOLDER/index.html`` and what it shows sit in one folder (figures, rollouts and the tables as CSV beside the
page), so it opens with no network and travels as one folder.  It opens with a summary computed from the
comparisons (``headline``: for each test set and metric, the arm likeliest to beat the reference, with the
probability's and both IQMs' intervals) and names the reference and why (``choose_reference``); then the
comparisons at equal env steps (``poet compare``'s interval estimates of the interquartile mean, probability
of improvement over the reference and performance profiles, for success, distance and falls, on the final
test where every run has one and on the runs' own tests), each figure captioned; learning curves with their
bands; per-terrain tables; what each arm trained on (its archive by type); a rollout of each arm's best agent
on the hardest hand-made test terrain; and last what was run (arms, seeds, budget, commit, machine, loop
time).  Long tables are folded (``<details>``).

A run still going is shown as far as it is and marked so: in the curves, and in the comparisons once it has
passed the env steps they are made at (the smallest budget); if no run has got there, the comparisons are
made as far as every run has been tested.  Everything is checked before anything is written, and the page is
built in a temporary folder that replaces ``FOLDER`` at the end.
"""

from __future__ import annotations

import datetime
import html
import shutil
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from poet.analysis.archives import archive_by_type, read_archive
from poet.analysis.comparisons import (
    DEFAULT_REFERENCE,
    available_test_sets,
    check_same_tests,
    compare,
    per_terrain,
    performance_profiles,
    score_matrices,
)
from poet.analysis.curves import curve_table
from poet.analysis.metrics import COMPARE_METRICS
from poet.analysis.plots import plot_compare, plot_comparison
from poet.analysis.runs import AnalysisError, read_labelled_runs, read_run
from poet.analysis.statistics import IQM_REPS
from poet.commands.render import render_gif
from poet.records.rundir import FINAL_TEST
from poet.records.scores import settings_of
from policies.files import load_policy

PAGE = "index.html"
# The rollouts' GIFs: small and at 12 frames per second, since rendering them is most of a report's time.
ROLLOUT_FPS, ROLLOUT_WIDTH = 12, 256
METRICS = ("distance", "success", "falls")


class ReportError(AnalysisError):
    """Runs or a folder a report cannot be made of; the message is one line."""


def load_runs(paths, *, across_inits: bool = False, labels=None) -> list[dict]:
    """The runs under ``paths``, read and labelled; ReportError (one line) if there is none, one has no
    test yet, or they were tested on different test sets or started from different init policies."""
    runs = read_labelled_runs(paths, labels=labels)
    for run in runs:
        init = Path(str(run["info"].get("init_policy", {}).get("path", "?"))).name
        run["label"] = f"{run['label']} from {init}" if across_inits else run["label"]
        run["reached"] = int(run["metrics"]["env_steps"].max()) if not run["metrics"].empty else 0
    for test_set in ("handmade", "broad"):
        if all((run["test"]["test_set"] == test_set).any() for run in runs):
            check_same_tests(runs, test_set=test_set, across_inits=across_inits)
    return runs


def comparison_point(runs: list[dict]) -> tuple[int, list[dict], str]:
    """(the env steps the comparisons are made at, the runs compared there, a note on the others)."""
    at_steps = min(int(run["config"].get("budget_env_steps", 0)) for run in runs)
    compared = [run for run in runs if run["finished"] or run["reached"] >= at_steps]
    if compared:
        left = [run for run in runs if run not in compared]
        note = "" if not left else "left out, still short of {:,} env steps: {}".format(
            at_steps, ", ".join(f"{r['label']} seed {r['seed']} ({r['reached']:,})" for r in left))
        return at_steps, compared, note
    handmade = [run["test"][run["test"]["test_set"] == "handmade"]["env_steps"] for run in runs]
    at_steps = min(int(steps.max()) for steps in handmade)
    return at_steps, runs, f"no run has reached its budget yet: compared at {at_steps:,} env steps, as far as every run has been tested"


def final_runs(compared: list[dict]) -> list[dict] | None:
    """The compared runs scored by their final test, if every one of them has taken it with one setting."""
    if not all((run["path"] / FINAL_TEST).is_file() for run in compared):
        return None
    finals = []
    for run in compared:
        final = read_run(run["path"], test_file=FINAL_TEST)
        final.update(label=run["label"], reached=run["reached"])
        finals.append(final)
    if len({settings_of(run["test"]) for run in finals}) > 1:
        return None
    return finals


def check_folder(out: Path) -> None:
    if out.exists() and (not out.is_dir() or (any(out.iterdir()) and not (out / PAGE).is_file())):
        raise ReportError(f"{out} exists and holds no report; give an empty or new folder")


def write_report(paths, out, *, across_inits: bool = False, rollouts: bool = True, reps: int | None = None,
                 seed: int = 0, workers: int = 2, reference: str | None = None, labels=None) -> Path:
    """Write the report of the runs under ``paths`` into the folder ``out``; returns its page.

    ``reference``: the arm the others are compared with (``choose_reference``); ``labels``: one per path, naming
    every run below it (``poet.analysis.runs.read_labelled_runs``).

    The comparisons (a job per test set) and the rollouts run side by side in ``workers`` processes
    while this one draws the curves; each comparison is seeded, so the numbers do not depend on the order."""
    reps = reps or IQM_REPS
    out = Path(out)
    check_folder(out)
    runs = load_runs(paths, across_inits=across_inits, labels=labels)
    reference, why = choose_reference(list(dict.fromkeys(run["label"] for run in runs)), reference)
    at_steps, compared, note = comparison_point(runs)
    finals = final_runs(compared)
    building = out.with_name(out.name + ".building")
    shutil.rmtree(building, ignore_errors=True)
    building.mkdir(parents=True)
    try:
        with ProcessPoolExecutor(max_workers=max(1, workers)) as pool:
            # The rollouts first (the longest jobs): the agents as the last comparison scores them.
            rendering = _start_rollouts(pool, finals or compared, at_steps, building) if rollouts else None
            own = _start_comparisons(pool, compared, at_steps, reference=reference, reps=reps, seed=seed)
            final = (_start_comparisons(pool, finals, at_steps, reference=reference, reps=reps, seed=seed)
                     if finals else None)
            curves, archives = _curves_section(runs, building), _archive_section(runs)  # while the pool works
            summary = _summary_section(runs, at_steps, reference, why, note, own=own, final=final)
            sections = [summary]
            if final:
                sections.append(_comparison_section(final, finals, at_steps, building, final=True, note=note,
                                                    reps=reps, reference=reference))
            sections.append(_comparison_section(own, compared, at_steps, building, final=False, note=note,
                                                reps=reps, reference=reference))
            sections += [curves, archives] + ([_rollout_section(*rendering)] if rendering else [])
            sections.append(_runs_section(runs))
        (building / PAGE).write_text(_page(paths, sections))
    except BaseException:
        shutil.rmtree(building, ignore_errors=True)
        raise
    if out.exists():
        shutil.rmtree(out)
    building.replace(out)
    return out / PAGE


def compared_with_profiles(runs, *, test_set: str, at_steps: int, reference: str, seed: int, reps: int) -> dict:
    """``{metric: (table, matrices, terrains, profiles, taus)}``: ``poet compare``'s table and matrices of each
    metric on one test set, with the performance profiles of its figure.  A job of the report's process pool;
    the metrics share the runs' answers (``scores_at``'s), made once in the job."""
    out = {}
    for metric in METRICS:
        table, matrices, terrains = compare(runs, metric=metric, test_set=test_set, at_steps=at_steps,
                                            reference=reference, seed=seed, reps=reps)
        top = max(float(np.max(m)) for m in matrices.values())
        taus = np.linspace(0.0, 1.0 if metric != "distance" else max(top, 1e-9), 41)
        out[metric] = (table, matrices, terrains, performance_profiles(matrices, taus, seed=seed), taus)
    return out


def choose_reference(labels: list[str], asked: str | None = None) -> tuple[str, str]:
    """(the arm the others are compared with, why: a sentence for the page): ``asked`` if given, else
    ``random`` (domain randomisation) when an arm has that label, else the first arm, said so."""
    if asked is not None:
        if asked not in labels:
            raise ReportError(f"unknown reference {asked!r}; the runs' arms are {', '.join(labels)}")
        return asked, f"{asked}, as asked (--reference)"
    if DEFAULT_REFERENCE in labels:
        return DEFAULT_REFERENCE, f"{DEFAULT_REFERENCE} (domain randomisation), the default reference"
    return labels[0], (f"{labels[0]}, the first arm given, since no arm is labelled {DEFAULT_REFERENCE} "
                       "(choose another with --reference)")


def _start_comparisons(pool, runs, at_steps, *, reference: str, reps: int, seed: int) -> dict:
    """{test set: future} of the comparisons of ``runs`` on each test set they share."""
    runs = [{key: value for key, value in run.items() if key != "answers_at"} for run in runs]  # rebuilt there
    return {test_set: pool.submit(compared_with_profiles, runs, test_set=test_set, at_steps=at_steps,
                                  reference=reference, seed=seed, reps=reps)
            for test_set in available_test_sets(runs)}


# The summary's order: success first (upright and at least 1 m, the primary metric), the hard set first.
SUMMARY_METRICS = ("success", "distance", "falls")
SUMMARY_TEST_SETS = ("hard", "handmade", "broad")


def headline(table, metric: str) -> str:
    """One sentence of a comparison's table (``poet.analysis.comparisons.compare``) on one test set: the arm
    likeliest to beat the reference, that probability with its interval, and both arms' IQM with theirs."""
    reference = str(table["reference"].iloc[0])
    ref = table[table["algorithm"] == reference].iloc[0]
    others = table.dropna(subset=["improvement"]) if "improvement" in table else table.iloc[:0]
    if others.empty:
        return f"{reference} alone, IQM {_interval(ref, metric)}"
    best = others.loc[others["improvement"].idxmax()]
    verdict = ("clearly better" if best.improvement_low > 0.5 else "none clearly better"
               if best.improvement_high < 0.5 else "not told apart")
    return (f"{best.algorithm} likeliest to beat {reference}, P = {best.improvement:.2f} "
            f"[{best.improvement_low:.2f}, {best.improvement_high:.2f}], {verdict}; IQM {_interval(best, metric)} "
            f"against {_interval(ref, metric)}")


def _interval(row, metric: str) -> str:
    """A row's IQM and its interval: metres for distance, per cent for the rates."""
    if metric == "distance":
        return f"{row.iqm:.2f} m [{row.iqm_low:.2f}, {row.iqm_high:.2f}]"
    return f"{100 * row.iqm:.1f}% [{100 * row.iqm_low:.1f}, {100 * row.iqm_high:.1f}]"


SUMMARY_NAMES = {"success": "success", "distance": "distance", "falls": "falls (lower is better)"}


def _summary_section(runs, at_steps: int, reference: str, why: str, note: str, *, own: dict, final) -> str:
    arms = list(dict.fromkeys(run["label"] for run in runs))
    going = sum(not run["finished"] for run in runs)
    parts = [f"<section id=summary><h2>Summary</h2><p>{len(runs)} runs of {len(arms)} arms "
             f"({html.escape(', '.join(arms))}), compared at {at_steps:,} env steps"
             + (f"; <span class=going>{going} still in progress</span>" if going else "") + ". "
             f"Reference: {html.escape(why)}. Each line: the arm likeliest to score better than the reference "
             "on a random test terrain, that probability P, and both arms' interquartile means (IQM over runs x "
             "terrains), each with its 95% stratified bootstrap interval.</p>"]
    if note:
        parts.append(f"<p class=going>{html.escape(note)}</p>")
    compared = [(futures, title) for futures, title in
                ((final, "On the final tests (each run's agents at its budget, poet final-test)"),
                 (own, "On the runs' own tests")) if futures]
    for index, (futures, title) in enumerate(compared):
        lines = []
        for test_set in sorted(futures, key=lambda t: SUMMARY_TEST_SETS.index(t) if t in SUMMARY_TEST_SETS else 9):
            results = futures[test_set].result()
            lines += [f"<li><b>{html.escape(test_set)}, {SUMMARY_NAMES[metric]}</b>: "
                      f"{html.escape(headline(results[metric][0], metric))}</li>" for metric in SUMMARY_METRICS]
        if index == 0:
            parts.append(f"<h3>{title}</h3><ul>{''.join(lines)}</ul>")
        else:  # the own tests under the final ones: fewer episodes, the same question
            parts.append(f"<details><summary>{title}</summary><ul>{''.join(lines)}</ul></details>")
    parts.append("</section>")
    return "\n".join(parts)


# ---------------------------------------------------------------------------------------------- sections
def _runs_section(runs: list[dict]) -> str:
    import pandas as pd

    rows = []
    for run in runs:
        info, metrics = run["info"], run["metrics"]
        provenance = info.get("provenance", {})
        arithmetic = info.get("arithmetic", {})
        budget = int(run["config"].get("budget_env_steps", 0))
        rows.append({
            "algorithm": run["label"], "seed": run["seed"], "budget": run["budget"],
            "status": "finished" if run["finished"] else f"in progress ({run['reached']:,} of {budget:,} env steps)",
            "env steps": run["reached"],
            "loop time (h)": round(float(metrics["wall_time_s"].iloc[-1]) / 3600, 2) if not metrics.empty else 0.0,
            "commit": provenance.get("commit") or "not recorded",
            "machine": provenance.get("host") or arithmetic.get("machine") or "not recorded",
            "cpu": provenance.get("cpu") or "not recorded",
            "version": info.get("project_version", ""),
            "run": str(run["path"]),
        })
    table = pd.DataFrame(rows)
    unfinished = sum(not run["finished"] for run in runs)
    mark = f" <span class=going>{unfinished} still in progress</span>" if unfinished else ""
    algorithms = ", ".join(dict.fromkeys(run["label"] for run in runs))
    return (f"<h2>What was run</h2><p>{len(runs)} runs of {html.escape(algorithms)}.{mark}</p>"
            + _folded(table, f"each run: budget, status, loop time, commit, machine ({len(table)} rows)"))


def _comparison_section(futures: dict, runs, at_steps, folder: Path, *, final: bool, note: str, reps: int,
                        reference: str) -> str:
    """The comparisons on every shared test set and metric (``futures`` from ``_start_comparisons``)."""
    import pandas as pd

    tag = "final" if final else "own"
    labels = list(dict.fromkeys(run["label"] for run in runs))
    title = "on the final tests (each run's agents at its budget, poet final-test)" if final else \
        "on the runs' own tests"
    parts = [f"<h2>Comparison at {at_steps:,} env steps, {title}</h2>"]
    if note and not final:
        parts.append(f"<p class=going>{html.escape(note)}</p>")
    parts.append(f"<p>Reference: {html.escape(reference)}. Intervals: 95% stratified bootstrap ({reps:,} "
                 "replicates for the IQM).</p>")
    test_sets = available_test_sets(runs)
    found = {}
    for metric in METRICS:
        tables, figures = [], []
        for test_set in test_sets:
            table, matrices, terrains, profiles, taus = futures[test_set].result()[metric]
            tables.append(table)
            figures.append((test_set, table, profiles, taus))
            if metric == "distance":
                found[test_set] = (matrices, terrains)
        pngs = plot_comparison(figures, folder / f"{tag}_{metric}.png", metric=metric)
        table = pd.concat(tables, ignore_index=True)
        table.to_csv(folder / f"{tag}_{metric}.csv", index=False)
        name = COMPARE_METRICS[metric][2]
        lower = "" if COMPARE_METRICS[metric][1] else " (lower is better)"
        parts.append(f"<h3>{html.escape(name)}</h3>")
        parts.append(_figure(pngs[0].name, f"{name}, {tag} tests",
                             f"Top: each arm's interquartile mean of the {name}{lower} over runs x terrains, the bar "
                             "its 95% interval, the black tick the IQM. Bottom: the probability that the arm scores "
                             f"better than {reference} on a random test terrain; 0.5 (dashed) is neither better, an "
                             "interval wholly on one side a clear difference. One column per test set."))
        parts.append(_figure(pngs[1].name, f"{name} profiles, {tag} tests",
                             f"Performance profiles: the share of run x terrain scores above each value of the {name}, "
                             "shaded its 95% interval; a curve above another is better everywhere."
                             + (" For the fall rate, a lower curve is better." if lower else "")))
        parts.append(_folded(table[["test_set", "algorithm", "runs", "terrains", "iqm", "iqm_low", "iqm_high", "mean",
                                    "update_share", "improvement", "improvement_low", "improvement_high"]
                                   if "improvement" in table else ["test_set", "algorithm", "runs", "iqm"]],
                             f"the numbers ({tag}_{metric}.csv)", always=True))
    for test_set, (matrices, terrains) in found.items():
        place = per_terrain(matrices, terrains, reference)
        place.to_csv(folder / f"{tag}_distance_per_terrain_{test_set}.csv", index=False)
        wide = place.pivot(index="terrain", columns="algorithm", values="mean").reindex(terrains)[labels]
        wide.columns.name = None
        parts.append(_folded(wide.reset_index(), f"distance per {test_set} test terrain, each arm's mean over "
                             f"runs in m ({len(wide)} terrains)", always=True))
    return "\n".join(parts)


def _curves_section(runs: list[dict], folder: Path) -> str:
    parts = ["<h2>Learning curves</h2><p>The distance on each test set against charged env steps: the IQM over "
             "seeds x terrains, shaded its 95% stratified bootstrap interval; each run up to its budget, a run in "
             "progress as far as it is.</p>"]
    for test_set in available_test_sets(runs):
        if test_set == "hard":
            continue
        table, summaries = curve_table(runs, metric="distance", x="env_steps", test_set=test_set)
        table.to_csv(folder / f"curves_{test_set}.csv", index=False)
        path = plot_compare(table, summaries, folder / f"curves_{test_set}.png", x="env_steps", metric="distance",
                            test_set=test_set)
        parts.append(_figure(path.name, f"learning curves, {test_set} test set",
                             f"The {test_set} test set: each arm's interquartile mean distance over seeds x terrains "
                             "at each test, against the env steps charged to it, shaded its 95% interval."))
    return "\n".join(parts)


def _archive_section(runs: list[dict]) -> str:
    import pandas as pd

    tables = []
    for run in runs:
        try:
            table = archive_by_type(read_archive(run["path"]))
        except AnalysisError:
            continue  # a run without an archive yet
        tables.append(table.assign(algorithm=run["label"]))
    if not tables:
        return "<h2>What each algorithm trained on</h2><p>No run has an archive yet.</p>"
    table = pd.concat(tables, ignore_index=True)
    numbers = [c for c in table.columns if c not in ("algorithm", "dominant_type") and pd.api.types.is_numeric_dtype(table[c])]
    mean = table.groupby(["algorithm", "dominant_type"], sort=False)[numbers].mean().reset_index()
    return ("<h2>What each algorithm trained on</h2><p>Each run's terrain archive by dominant type, the mean over "
            "an algorithm's runs (<code>poet archive RUN --by-type</code>).</p>"
            + _folded(mean, f"the archives by type ({len(mean)} rows)"))


def _start_rollouts(pool, runs, at_steps, folder: Path):
    """Start rendering each algorithm's best agent on the hardest hand-made terrain; returns what
    ``_rollout_section`` needs, or None without a hand-made test set."""
    if "handmade" not in available_test_sets(runs):
        return None
    scores, terrains, _ = score_matrices(runs, metric="distance", test_set="handmade", at_steps=at_steps)
    means = {terrain: sum(float(m[:, t].mean()) for m in scores.values()) / len(scores)
             for t, terrain in enumerate(terrains)}
    hardest = min(means, key=means.get)
    listed = {t["name"]: t for t in runs[0]["info"].get("test_set", [])}
    if hardest not in listed:
        return None
    terrain = listed[hardest]
    jobs = {label: best_agent(runs, label, at_steps) for label in dict.fromkeys(run["label"] for run in runs)}
    names = {label: f"rollout_{index}.gif" for index, label in enumerate(jobs)}
    futures = {label: pool.submit(render_gif, path, terrain["encoding"], folder / names[label], seed=0,
                                  terrain_seed=int(terrain["seed"]), fps=ROLLOUT_FPS, width=ROLLOUT_WIDTH)
               for label, (path, _) in jobs.items()}
    return hardest, terrain, jobs, names, futures


def _rollout_section(hardest, terrain, jobs, names, futures) -> str:
    parts = [f"<h2>The best agent of each algorithm on the hardest hand-made terrain</h2><p>{html.escape(hardest)} "
             f"(the lowest mean distance over the algorithms), terrain seed {int(terrain['seed'])}, one episode "
             "(seed 0) without pushes; each algorithm's agent with the best mean distance on the hand-made set.</p>"
             "<div class=gifs>"]
    for label, (path, description) in jobs.items():
        result = futures[label].result()
        caption = (f"{label}: {description}; {result['distance']:.2f} m" + (", fell" if result["fell"] else ""))
        parts.append(f"<figure><img src='{names[label]}' alt='{html.escape(label)}'><figcaption>"
                     f"{html.escape(caption)}</figcaption></figure>")
    parts.append("</div>")
    return "\n".join(parts)


def best_agent(runs: list[dict], label: str, at_steps: int) -> tuple[Path, str]:
    """(policy file, description) of the agent of ``label`` with the best mean hand-made distance in the test
    the comparison used (the final test, or the run's last test at or before ``at_steps``)."""
    best = None
    for run in (r for r in runs if r["label"] == label):
        test = run["test"]
        test = test[(test["test_set"] == "handmade") & (test["env_steps"] <= at_steps)]
        if test.empty:
            continue
        chosen = test[test["iteration"] == test["iteration"].max()]
        for agent, score in chosen.groupby("agent")["distance_m"].mean().items():
            if best is None or score > best[0]:
                best = (score, run, str(agent), int(chosen["iteration"].iloc[0]))
    if best is None:
        raise ReportError(f"no run of {label} has a hand-made test at or before {at_steps} env steps")
    score, run, agent, iteration = best
    for folder in ("agents_at_budget", "agents"):
        path = run["path"] / folder / f"{agent}.npz"
        if path.is_file():
            steps = int(load_policy(path)[2].get("env_steps", 0))  # agents/ holds a run's latest agents
            return path, (f"seed {run['seed']}, {agent} at {steps:,} env steps ({score:.2f} m mean in the test at "
                          f"iteration {iteration})")
    raise ReportError(f"{run['path']} has no policy file for its agent {agent}")


# ---------------------------------------------------------------------------------------------- HTML
STYLE = """
body { font-family: system-ui, sans-serif; margin: 1em auto; max-width: 1240px; padding: 0 1em; color: #222; }
h1 { font-size: 1.5em; margin: .3em 0; } h2 { border-bottom: 1px solid #ccc; padding-bottom: .2em; margin-top: 1.6em; }
#summary h2 { margin-top: .5em; } #summary li { margin: .15em 0; } .made { color: #666; margin: 0; }
details { margin: .5em 0; } summary { cursor: pointer; color: #245; }
table { border-collapse: collapse; font-size: .85em; margin: .8em 0; }
td, th { border: 1px solid #ddd; padding: .25em .5em; text-align: right; }
th { background: #f3f3f3; } td:first-child, th:first-child { text-align: left; }
img { max-width: 100%; border: 1px solid #eee; margin: .5em 0; }
.going { color: #a60; } .gifs { display: flex; flex-wrap: wrap; gap: 1em; }
figure { margin: .8em 0; } figcaption { font-size: .9em; color: #444; max-width: 1200px; }
.gifs figcaption { font-size: .8em; max-width: 256px; }
"""


def _page(paths, sections: list[str]) -> str:
    made = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    given = ", ".join(map(str, paths))
    body = "\n".join(section for section in sections if section)
    return (f"<!doctype html>\n<html lang=en><head><meta charset=utf-8><meta name=generator content='poet report'>"
            f"<title>poet report: {html.escape(given)}</title><style>{STYLE}</style></head><body>"
            f"<h1>poet report</h1><p class=made>{html.escape(given)}; made {made}.</p>\n{body}\n</body></html>\n")


# A table longer than this is folded (``<details>``), so that the figures stay near their sections' headings.
SHORT_TABLE = 12


def _table(frame) -> str:
    return frame.to_html(index=False, border=0, na_rep="", float_format=_number, escape=True)


def _folded(frame, caption: str, *, always: bool = False) -> str:
    """``frame`` as a table, inside ``<details>`` under ``caption`` when it is long (or ``always``)."""
    if not always and len(frame) <= SHORT_TABLE:
        return _table(frame)
    return f"<details><summary>{html.escape(caption)}</summary>{_table(frame)}</details>"


def _number(value: float) -> str:
    """A number whole, never in exponent form: thousands grouped, small ones to three significant digits."""
    if abs(value) >= 100:
        return f"{value:,.0f}"
    if value == 0 or abs(value) >= 0.001:
        return f"{value:.3g}" if abs(value) >= 1 else f"{value:.3f}".rstrip("0").rstrip(".")
    return f"{value:.6f}".rstrip("0")


def _figure(name: str, alt: str, caption: str) -> str:
    return (f"<figure><img src='{html.escape(name)}' alt='{html.escape(alt)}'><figcaption>{html.escape(caption)}"
            "</figcaption></figure>")


__all__ = ["ReportError", "best_agent", "choose_reference", "headline", "load_runs", "write_report"]
