"""poet report's words: the reference it chooses and says why, each comparison's headline sentence computed
from the comparison's table, and numbers shown whole."""

import math

import pandas as pd
import pytest

from poet.commands.report import ReportError, _number, choose_reference, headline


def test_the_reference_is_the_one_asked_for_else_random_else_the_first_arm_said_so():
    assert choose_reference(["levels", "random"]) == ("random", "random (domain randomisation), the default reference")
    reference, why = choose_reference(["levels", "sfl"])
    assert reference == "levels" and "no arm is labelled random" in why and "--reference" in why
    assert choose_reference(["levels", "sfl"], "sfl")[0] == "sfl"
    with pytest.raises(ReportError, match="unknown reference 'adr'; the runs' arms are levels, sfl"):
        choose_reference(["levels", "sfl"], "adr")


def table(rows):
    return pd.DataFrame([dict(zip(("algorithm", "iqm", "iqm_low", "iqm_high", "improvement", "improvement_low",
                                   "improvement_high"), row), reference="random") for row in rows])


def test_the_headline_names_the_arm_likeliest_to_beat_the_reference_with_both_intervals():
    rows = [("random", 0.10, 0.05, 0.15, math.nan, math.nan, math.nan), ("levels", 0.30, 0.20, 0.40, 0.80, 0.70, 0.90),
            ("sfl", 0.40, 0.10, 0.60, 0.60, 0.45, 0.75)]
    assert headline(table(rows), "success") == ("levels likeliest to beat random, P = 0.80 [0.70, 0.90], clearly "
                                                "better; IQM 30.0% [20.0, 40.0] against 10.0% [5.0, 15.0]")
    rows[1] = ("levels", 0.3, 0.2, 0.4, 0.55, 0.40, 0.70)
    assert "sfl likeliest to beat random, P = 0.60 [0.45, 0.75], not told apart; IQM 0.40 m [0.10, 0.60]" in \
        headline(table(rows), "distance")
    worse = [rows[0], ("sfl", 0.0, 0.0, 0.1, 0.30, 0.20, 0.40)]
    assert ", none clearly better;" in headline(table(worse), "falls")
    assert headline(table(rows[:1]), "success") == "random alone, IQM 10.0% [5.0, 15.0]"


def test_numbers_are_shown_whole():
    assert [_number(v) for v in (1030.4, 1_300_000.0, 123.4, 1.234, 0.1234, 0.5, 0.0, 0.00012)] == \
        ["1,030", "1,300,000", "123", "1.23", "0.123", "0.5", "0", "0.00012"]
