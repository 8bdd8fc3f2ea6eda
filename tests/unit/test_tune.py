"""poet tune's parts on hand-made numbers: the space file, its config layer, the median pruner against a
history, the scores read off a trial's test.csv, the validation terrains disjoint from every test set, and
`poet status` on a hand-made study database, which it reads without writing."""

import hashlib
import json

import numpy as np
import optuna
import pandas as pd
import pytest
from optuna.trial import TrialState, create_trial

import poet.cli
from poet.commands.tune import (
    Parameter,
    TuneError,
    base_values,
    check_resume,
    check_space,
    draw_settings,
    overrides_of,
    plot_settings,
    read_space,
    should_prune,
    space_file,
    study_identity,
    study_status,
    study_time_left_s,
    trial_scores,
)
from poet.records.rundir import LOCK_FILE, held
from terrains.test_set import TEST_SETS, VALIDATION_SETS, load_encodings

SPACE = [Parameter("ars.step_size", "float", low=0.001, high=0.03, log=True)]


def finished(value, steps, state=optuna.trial.TrialState.COMPLETE):
    return optuna.trial.create_trial(params={"ars.step_size": 0.01}, distributions={"ars.step_size": SPACE[0].distribution()},
                                     value=value, intermediate_values=steps, state=state)


def test_the_median_pruner_stops_a_trial_below_the_median_of_its_history_after_the_warm_up():
    history = [finished(0.5, {s: 0.1 * s for s in range(10)}) for _ in range(4)]
    assert should_prune(history, SPACE, {0: 0.0, 1: 0.0, 2: 0.0, 3: 0.2, 4: 0.1}) == 3  # steps 0-2 are warm-up
    assert should_prune(history, SPACE, {0: 0.0, 3: 0.35, 4: 0.45}) is None  # above the median (0.3, 0.4): kept
    assert should_prune(history[:3], SPACE, {3: 0.0, 4: 0.0}) is None  # fewer than 4 finished trials: no pruning


def test_settings_are_a_function_of_the_seed_and_the_history():
    history = [finished(0.1 * k, {}) for k in range(3)]
    assert draw_settings(history, SPACE, 7) == draw_settings(list(history), SPACE, 7)
    assert draw_settings(history, SPACE, 7) != draw_settings(history, SPACE, 8)


def test_a_space_file_is_read_and_refused_in_one_line(tmp_path):
    path = tmp_path / "space.json"
    path.write_text(json.dumps({"ars.noise": {"float": [0.01, 0.1], "log": True}, "ars_steps": {"int": [1, 4]},
                                "ars.directions": {"choice": [16, 32]}}))
    assert read_space(path) == [Parameter("ars.noise", "float", 0.01, 0.1, True), Parameter("ars_steps", "int", 1, 4),
                                Parameter("ars.directions", "choice", choices=(16, 32))]
    for bad, words in (({"x": {"float": [1, 0]}}, "low < high"), ({"x": {"int": [0.5, 2]}}, "int numbers"),
                       ({"x": {"choice": []}}, "non-empty"), ({"x": {"range": [0, 1]}}, "must be"),
                       ({"x": {"float": [0, 1], "log": True}}, "low > 0"), ([], "non-empty JSON object")):
        path.write_text(json.dumps(bad))
        with pytest.raises(TuneError, match=words):
            read_space(path)
    path.write_text("{not json")
    with pytest.raises(TuneError, match="not valid JSON"):
        read_space(path)


def test_parameters_become_a_config_layer_and_top_fraction_follows_directions():
    layer = overrides_of({"ars.step_size": 0.01, "ars.directions": 64, "ars.top_fraction": 0.25, "fall_penalty": 5.0,
                          "random.population": 12})
    assert layer == {"ars": {"step_size": 0.01, "directions": 64, "top_directions": 16}, "fall_penalty": 5.0,
                     "random": {"population": 12}}


def test_a_trials_scores_are_its_first_test_in_each_tenth_and_its_budget_test(tmp_path):
    rows = []
    for iteration, steps, at_budget, distances in ((0, 0, 0, (2.0, 2.0)), (2, 120, 0, (2.0, 0.5)),
                                                   (3, 150, 0, (0.0, 0.0)), (5, 390, 0, (2.0, 2.0)),
                                                   (9, 990, 1, (2.0, 0.5))):
        for test_set, distance in zip(("handmade", "broad"), distances):
            rows.append({"iteration": iteration, "env_steps": steps, "agent": "generalist", "terrain": f"t_{test_set}",
                         "terrain_seed": 1, "episode": 0, "reward": 1.0, "distance_m": distance, "fell": 0,
                         "final_heading_deg": 0.0, "test_set": test_set, "at_budget": at_budget})
    run = tmp_path / "trial"
    run.mkdir()
    pd.DataFrame(rows).to_csv(run / "test.csv", index=False)
    (run / "metrics.csv").write_text("iteration,wall_time_s\n8,1.0\n")  # iteration 8 logged: every test is whole
    steps, objective = trial_scores(run, 1000)
    assert steps == {1: 0.5, 3: 1.0} and objective == 0.5  # iteration 3 is in the same tenth as 2: the first kept


def test_the_validation_terrains_share_no_level_and_no_terrain_seed_with_any_test_set():
    from poet.commands.final_tests import FinalTestSettings

    most = max(FinalTestSettings().handmade_seeds, FinalTestSettings().broad_seeds, FinalTestSettings().hard_seeds, 8)
    tests = [t for path in TEST_SETS.values() for t in load_encodings(path)]
    validation = [t for path in VALIDATION_SETS.values() for t in load_encodings(path)]
    assert len(validation) == 36
    test_levels = {tuple(t["encoding"]) for t in tests}
    assert not {tuple(t["encoding"]) for t in validation} & test_levels
    test_seeds = {t["seed"] + k for t in tests for k in range(most)}  # every terrain seed a test or final test uses
    validation_seeds = {t["seed"] + k for t in validation for k in range(most)}
    assert not test_seeds & validation_seeds and len({t["seed"] for t in validation}) == 36


def test_a_test_not_yet_followed_by_its_metrics_row_is_not_read(tmp_path):
    """The test at iteration i is whole once metrics.csv has iteration i - 1: one still being written waits."""
    rows = [{"iteration": i, "env_steps": s, "agent": "generalist", "terrain": "t", "terrain_seed": 1, "episode": 0,
             "reward": 1.0, "distance_m": 2.0, "fell": 0, "final_heading_deg": 0.0, "test_set": "handmade",
             "at_budget": 0} for i, s in ((2, 120), (5, 390))]
    run = tmp_path / "trial"
    run.mkdir()
    pd.DataFrame(rows).to_csv(run / "test.csv", index=False)
    (run / "metrics.csv").write_text("iteration,wall_time_s\n1,1.0\n3,1.0\n")
    assert trial_scores(run, 1000) == ({1: 1.0}, None)
    (run / "metrics.csv").write_text("iteration,wall_time_s\n4,1.0\n")
    assert trial_scores(run, 1000) == ({1: 1.0, 3: 1.0}, None)


def test_the_baseline_is_the_untuned_settings_and_must_lie_in_the_space():
    from poet.curricula.engine.run_config import resolve

    config, _ = resolve("quick", {}, algorithms=("random",))
    values = base_values(read_space(space_file("learner", "random")), "random", "quick", {})
    assert values["ars.step_size"] == config.ars.step_size and values["fall_penalty"] == config.fall_penalty
    assert values["ars.top_fraction"] == config.ars.top_directions / config.ars.directions
    assert base_values(read_space(space_file("random", "random")), "random", "quick",
                       {"random": {"population": 12}}) == {"random.population": 12, "random.random_type_probability": 0.5}
    narrow = [Parameter("ars.step_size", "float", low=0.01, high=0.03)]
    with pytest.raises(TuneError, match=r"untuned ars.step_size = 0.003 lies outside the space"):
        base_values(narrow, "random", "quick", {})


@pytest.mark.parametrize("budget", ["quick", "medium"])
def test_every_shipped_space_is_valid_for_its_algorithm_and_holds_the_untuned_settings(budget):
    """The studies of the fair comparison start from these: a space its own check refuses would stop one."""
    from poet.commands.tune import SPACES_DIR

    for path in sorted(SPACES_DIR.glob("*.json")):
        algorithm = "random" if path.stem == "learner" else path.stem
        parameters = read_space(path)
        check_space(parameters, algorithm, budget, {})
        assert set(base_values(parameters, algorithm, budget, {})) == {p.key for p in parameters}


def test_bounds_whose_ranges_meet_pass_the_check_and_ranges_whose_ends_cross_do_not():
    meeting = [Parameter("open-generalist.mc_lower", "float", low=5.0, high=25.0),
               Parameter("open-generalist.mc_upper", "float", low=25.0, high=45.0)]
    check_space(meeting, "open-generalist", "quick", {})  # each end beside the other's middle (15 or 35)
    crossing = [Parameter("open-generalist.mc_lower", "float", low=5.0, high=40.0),
                Parameter("open-generalist.mc_upper", "float", low=10.0, high=45.0)]
    with pytest.raises(TuneError, match="mc_lower = 40.0 is not a valid value"):
        check_space(crossing, "open-generalist", "quick", {})
    assert [Parameter("x", "float", 0.001, 0.1, log=True).middle(), Parameter("x", "int", 4, 9).middle(),
            Parameter("x", "choice", choices=(64, 16)).middle()] == [pytest.approx(0.01), 6, 64]


def test_a_study_with_a_baseline_resumes_only_as_one(tmp_path):
    wanted = study_identity("random", "quick", SPACE, {}, 0, 4, 2, baseline=True)
    with pytest.raises(TuneError, match="another baseline"):
        check_resume({**wanted, "baseline": False}, wanted, tmp_path)
    older = {key: value for key, value in wanted.items() if key != "baseline"}  # a tune.json from before it
    check_resume(older, {**wanted, "baseline": False}, tmp_path)


def test_status_reads_a_study_as_it_stands_and_never_writes_to_it(tmp_path, capsys):
    out = tmp_path / "study"
    (out / "trials").mkdir(parents=True)
    (out / "tune.json").write_text(json.dumps(study_identity("random", "quick", SPACE, {}, 0, 5, 2)))
    study = optuna.create_study(study_name="poet-tune", storage=f"sqlite:///{out / 'study.db'}", direction="maximize")
    distributions = {"ars.step_size": SPACE[0].distribution()}

    def add(index, step_size, state, value=None, **attrs):
        study.add_trial(create_trial(params={"ars.step_size": step_size}, distributions=distributions, value=value,
                                     state=state, user_attrs={"index": index, **attrs}))

    add(0, 0.002, TrialState.COMPLETE, 0.25, env_steps=1300)
    add(1, 0.02, TrialState.PRUNED, pruned_at_step=3)
    add(2, 0.005, TrialState.FAIL, cut_short=True)  # the tuner killed during it: not counted
    running = study.ask(distributions)
    running.set_user_attr("index", 2)  # its attempt since --resume
    add(3, 0.004, TrialState.COMPLETE, 0.5, env_steps=1310)
    pruned = out / "trials" / "0001"  # tidied: its checkpoint gone, its metrics kept
    pruned.mkdir()
    (pruned / "run.json").write_text(json.dumps({"config": {"budget_env_steps": 1300}}))
    (pruned / "metrics.csv").write_text("iteration,env_steps\n0,350\n1,700\n")
    before = hashlib.sha256((out / "study.db").read_bytes()).hexdigest()

    rows = study_status(out)["trials"]
    assert [row["state"] for row in rows] == ["complete", "pruned", "running", "complete", "waiting"]
    assert [row["objective"] for row in rows] == [0.25, None, None, 0.5, None]
    assert rows[1]["pruned_at_step"] == 3 and rows[0]["charged"] == 1300 and rows[1]["charged"] == 700
    assert rows[2]["params"]["ars.step_size"] == running.params["ars.step_size"]
    assert poet.cli.main(["status", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "3 of 5 finished (2 complete, 1 pruned, 0 failed), 1 running" in printed and "1 waiting" in printed
    assert "best so far: trial 3, 0.500" in printed and "step_size" in printed
    assert "h left at the pace of the last 4 finished trials, 2 trials side by side to one at a time" in printed
    assert "(a trial the tuner was killed during shows as running until --resume)" in printed  # no lock: no telling
    (out / LOCK_FILE).touch()  # a tuner that held the study has ended: its running trial was cut short
    assert poet.cli.main(["status", str(out)]) == 0
    assert "1 running (no tuner runs this study now: they were cut short" in capsys.readouterr().out
    with held(out):  # a live tuner: its trial runs
        assert poet.cli.main(["status", str(out)]) == 0
    assert "1 running, 1 waiting" in capsys.readouterr().out
    assert hashlib.sha256((out / "study.db").read_bytes()).hexdigest() == before

    (out / "tune.json").write_text(json.dumps({"kind": "something else"}))
    with pytest.raises(TuneError, match="not a poet tune study"):
        study_status(out)


def test_the_time_left_is_at_the_recent_trials_pace_with_the_trials_side_by_side_it_is_given():
    def row(state, charged, loop_s=0.0, budget=1000):
        return {"state": state, "charged": charged, "loop_s": loop_s, "budget": budget}

    slow = [row("complete", 1000, 9000.0)]  # an old machine's trial: older than the last four, its pace not counted
    recent = [row("complete", 1000, 100.0), row("pruned", 500, 50.0), row("complete", 1000, 100.0),
              row("fail", 500, 50.0)]  # 0.1 s a step
    rows = slow + recent + [row("running", 400), row("running", 900), row("waiting", 0), row("waiting", 0)]
    # (600 + 100 steps of the running two, 2 x 800 of the waiting: every finished trial's mean) x 0.1 s, two at once
    assert study_time_left_s(rows, 2) == pytest.approx((700 + 1600) * 0.1 / 2)
    assert study_time_left_s(rows) == pytest.approx((700 + 1600) * 0.1)  # one at a time by default
    assert study_time_left_s(recent + [row("waiting", 0)], 2) == pytest.approx(37.5)
    assert np.isnan(study_time_left_s([row("running", 10), row("waiting", 0)]))


def test_the_settings_figure_draws_every_kind_of_setting_and_skips_what_it_cannot_place(tmp_path):
    parameters = [SPACE[0], Parameter("random.population", "int", low=4, high=24),
                  Parameter("levels.generalist_step", "choice", choices=("sequential", "batched"))]
    rows = [{"trial": 0, "state": "complete", "objective": 0.25, "ars.step_size": 0.002, "random.population": 8,
             "levels.generalist_step": "batched"},
            {"trial": 1, "state": "pruned", "objective": 0.0, "ars.step_size": 0.02, "random.population": 12,
             "levels.generalist_step": "sequential"},
            {"trial": 2, "state": "fail", "objective": "", "ars.step_size": 0.01, "random.population": 4,
             "levels.generalist_step": ""},
            {"trial": 3, "state": "running", "objective": "", "ars.step_size": "", "random.population": "",
             "levels.generalist_step": ""}]
    path = tmp_path / "settings.png"
    plot_settings(rows, parameters, path, title="a study")
    with open(path, "rb") as stream:
        assert stream.read(8) == b"\x89PNG\r\n\x1a\n"
    assert not list(tmp_path.glob(".*.tmp.png"))  # written whole, then moved into place
