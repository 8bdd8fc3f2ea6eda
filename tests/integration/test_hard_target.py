"""The hard test set: its choice reproducible from its seeds, its test seeds apart from its choosing seeds."""

import json
import subprocess
import sys

from tests.helpers import ROOT

SCRIPT = ROOT / "experiments" / "hard_target" / "choose_hard_set.py"


def choose(out, *args):
    done = subprocess.run([sys.executable, str(SCRIPT), "--out", str(out), *args], capture_output=True, text=True,
                          cwd=ROOT, timeout=300)
    assert done.returncode == 0, done.stderr
    return json.loads(out.read_text())


def test_the_choice_is_reproducible_and_scored_on_other_seeds(tmp_path):
    sys.path.insert(0, str(SCRIPT.parent))
    import choose_hard_set as script

    first = choose(tmp_path / "a.json", "--draw", "4", "--keep", "2", "--seed", "7")
    again = choose(tmp_path / "b.json", "--draw", "4", "--keep", "2", "--seed", "7")
    for document in (first, again):
        document["chosen_with"].pop("command")  # names its own --out
    assert first == again and len(first["terrains"]) == 2
    drawn = script.draw_levels(json.loads((ROOT / "runs" / "region_hard.json").read_text()), 4, 7)
    choosing = {script.CHOOSE_SEED + 10 * i + k for i in range(4) for k in (0, 1)}
    for terrain in first["terrains"]:
        assert terrain["encoding"] in drawn
        # A test adds at most 9 to a terrain's seed (poet final-test's 8 seeds): never a choosing seed.
        assert not {terrain["seed"] + k for k in range(10)} & choosing
    other = choose(tmp_path / "c.json", "--draw", "4", "--keep", "2", "--seed", "8")
    assert other["terrains"] != first["terrains"]


def test_the_shipped_hard_set_lies_in_the_region_and_loads_by_name():
    from poet.curricula.parts.sources import load_region
    from terrains import named_test_set

    region, hard = load_region("hard"), named_test_set("hard")
    assert len(hard) == 24 and all(region.contains(t["encoding"]) for t in hard)
    assert len({t["seed"] for t in hard}) == 24
