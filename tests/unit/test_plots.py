import pandas as pd
import pytest

from poet.analysis.plots import chain_metrics, plot_pretrain_curve


def write_metrics(path, rows, time_per_row, steps_per_row):
    pd.DataFrame({
        "iteration": range(rows), "wall_time_s": [time_per_row * (i + 1) for i in range(rows)],
        "env_steps": [steps_per_row * (i + 1) for i in range(rows)], "eval_distance_m": [0.1 * i for i in range(rows)],
        "eval_reward": [1.0] * rows, "mean_rollout_reward": [0.5] * rows,
    }).to_csv(path, index=False)
    return path


def test_chain_continues_time_steps_and_iterations(tmp_path):
    first = write_metrics(tmp_path / "a.csv", 10, 2.0, 100)
    second = write_metrics(tmp_path / "b.csv", 5, 3.0, 50)
    frame = chain_metrics([f"{first}:4", str(second)])
    assert list(frame["phase"]) == [1] * 4 + [2] * 5
    assert list(frame["iteration"]) == list(range(9))
    # The second phase starts where the kept part of the first ended (iteration 4: 8 s, 400 steps).
    assert frame["wall_time_s"].iloc[4] == pytest.approx(8.0 + 3.0)
    assert frame["env_steps"].iloc[-1] == 400 + 250
    assert len(chain_metrics([str(first)])) == 10
    plot_pretrain_curve([f"{first}:4", str(second)], tmp_path / "chain.png")
    assert (tmp_path / "chain.png").read_bytes()[:4] == b"\x89PNG"


def test_chain_rejects_bad_input(tmp_path):
    first = write_metrics(tmp_path / "a.csv", 3, 1.0, 10)
    with pytest.raises(ValueError, match="has 3 iterations, cannot keep 7"):
        chain_metrics([f"{first}:7"])
    (tmp_path / "bad.csv").write_text("iteration,wall_time_s\n0,1\n")
    with pytest.raises(ValueError, match="lacks rows or columns"):
        chain_metrics([str(tmp_path / "bad.csv")])


def test_comparison_figure_shows_zero_width_intervals_inside_the_axes(tmp_path, monkeypatch):
    # One run per algorithm gives intervals of zero width; the lowest and highest IQM must not sit on the
    # axis edge, where the bars' sticky edges would hide them.
    import numpy as np

    import poet.analysis.plots as plots

    saved = []
    monkeypatch.setattr(plots, "_save", lambda figure, out: saved.append(figure) or out)
    table = pd.DataFrame({"algorithm": ["open-generalist", "random"], "at_steps": [4_000_000] * 2,
                          "iqm": [1.4, 1.6], "iqm_low": [1.4, 1.6], "iqm_high": [1.4, 1.6],
                          "reference": ["random"] * 2, "improvement": [0.2, np.nan],
                          "improvement_low": [0.2, np.nan], "improvement_high": [0.2, np.nan]})
    taus = np.linspace(0, 3, 5)
    profiles = {a: (np.ones(5), np.ones(5), np.ones(5)) for a in table["algorithm"]}
    plots.plot_comparison([("handmade", table, profiles, taus)], tmp_path / "c.png", metric="distance")
    low, high = saved[0].axes[0].get_xlim()
    assert low < 1.4 - 0.01 and high > 1.6 + 0.01
    # the probability of improvement on its whole scale, so that 0.2 (and 0 or 1) is not on the edge
    low, high = saved[0].axes[1].get_xlim()
    assert low < 0 and high > 1
