"""Regions of the encoding space: draws inside their bounds, bad ones refused in one line."""

import json

import numpy as np
import pytest

from poet.curricula.parts.sources import REGIONS, Region, load_region


def test_draws_lie_inside_the_bounds_and_cover_them():
    low = (0.0, 0.0, 0.6, 0.0, 0.0, 0.0, 0.0, 0.0)
    high = (0.2, 1.0, 1.0, 1.0, 0.0, 0.0, 0.5, 1.0)
    region = Region(low, high)
    rng = np.random.default_rng(3)
    draws = np.array([region.draw(rng) for _ in range(500)])
    assert np.all(draws >= np.array(low)) and np.all(draws <= np.array(high))
    assert np.all(draws.max(axis=0) - draws.min(axis=0) >= 0.9 * (np.array(high) - np.array(low)))
    assert all(region.contains(d) for d in draws) and not region.contains([0.5] * 8)


@pytest.mark.parametrize("low, high, message", [
    ((0.0,) * 8, (1.2,) + (1.0,) * 7, "outside [0, 1]^8"),
    ((-0.1,) + (0.0,) * 7, (1.0,) * 8, "outside [0, 1]^8"),
    ((0.5,) * 8, (0.4,) + (1.0,) * 7, "lower bound is above its upper one at entry 0"),
    ((), (), "is empty"),
    ((0.0,) * 7, (1.0,) * 8, "8 numbers each"),
    ((float("nan"),) + (0.0,) * 7, (1.0,) * 8, "finite"),
])
def test_bad_regions_are_refused(low, high, message):
    with pytest.raises(ValueError, match=message.replace("[", r"\[").replace("^", r"\^")):
        Region(low, high)


def test_a_region_file_is_read_and_checked(tmp_path):
    path = tmp_path / "r.json"
    path.write_text(json.dumps({"name": "mine", "low": [0.0] * 8, "high": [0.5] * 8}))
    assert load_region(str(path)).high == (0.5,) * 8
    path.write_text(json.dumps({"name": "mine", "low": [0.0] * 8, "high": [0.5] * 8, "width": 1}))
    with pytest.raises(ValueError, match="unknown key"):
        load_region(str(path))
    with pytest.raises(ValueError, match="does not exist"):
        load_region(str(tmp_path / "none.json"))


def test_the_shipped_hard_region_loads():
    region = load_region("hard")
    assert region.name == "hard" and REGIONS["hard"].is_file()
