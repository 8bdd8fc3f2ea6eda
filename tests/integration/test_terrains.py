import json
import math
import subprocess
import sys

import numpy as np
import opensimplex
import pytest

from terrains import (
    CELL_SIZE,
    COLS,
    ROWS,
    TerrainCache,
    default_test_set,
    heightfield,
    layer_parameters,
    load_encodings,
    validate_encoding,
)
from terrains.opensimplex_grid import noise2, permutation
from tests.helpers import ROOT

FLAT = [0.0] * 8


def only(index, value, base=None):
    encoding = list(base or FLAT)
    encoding[index] = value
    return encoding


def test_vectorised_opensimplex_equals_the_package():
    rng = np.random.default_rng(0)
    x = rng.uniform(-100, 100, 3000)
    y = rng.uniform(-100, 100, 3000)
    for seed in (0, 7, 123456):
        reference = opensimplex.OpenSimplex(seed=seed)
        expected = np.array([reference.noise2(a, b) for a, b in zip(x, y)])
        np.testing.assert_allclose(noise2(x, y, permutation(seed)), expected, rtol=0, atol=1e-12)


def test_shape_dtype_and_flat_at_zero():
    field = heightfield(FLAT, 3)
    assert field.shape == (ROWS, COLS) == (256, 256)
    assert field.dtype == np.float32
    assert np.all(field == 0.0)
    assert math.isclose(CELL_SIZE * COLS, 6.4)


@pytest.mark.parametrize("index", range(8))
def test_each_parameter_changes_only_its_layer(index):
    # Layer pairs: (amplitude-like, shape-like).  Turning a shape parameter on
    # with its amplitude at zero leaves the ground flat; with the amplitude on,
    # changing the shape parameter changes the field.
    amplitude_index = index - index % 2
    if index % 2 == 1:
        assert np.all(heightfield(only(index, 0.7), 5) == 0.0)
        low = heightfield(only(index, 0.1, only(amplitude_index, 0.8)), 5)
        high = heightfield(only(index, 0.9, only(amplitude_index, 0.8)), 5)
        assert not np.array_equal(low, high)
    else:
        assert np.any(heightfield(only(index, 0.5, only(index + 1, 0.5)), 5) != 0.0)
    # The layer adds the same amount whatever the other layers are.
    others = [0.4, 0.5, 0.3, 0.5, 0.4, 0.5, 0.2, 0.5]
    others[amplitude_index] = 0.0
    with_layer = list(others)
    with_layer[amplitude_index], with_layer[amplitude_index + 1] = 0.8, 0.6
    alone = only(amplitude_index + 1, 0.6, only(amplitude_index, 0.8))
    difference = heightfield(with_layer, 9).astype(np.float64) - heightfield(others, 9)
    np.testing.assert_allclose(difference, heightfield(alone, 9), atol=1e-5)


def test_stairs_rise_and_tread():
    for height, width in [(1.0, 0.0), (0.4, 0.6), (0.2, 1.0)]:
        field = heightfield(only(7, width, only(6, height)), 0).astype(np.float64)
        params = layer_parameters(only(7, width, only(6, height)))
        rise, tread = params["stairs_rise_m"], params["stairs_tread_cells"]
        assert tread == math.ceil(8 + 30 * width) + 1
        assert math.isclose(rise, 0.05 * height)
        profile = field[0]
        assert np.all(field == profile)  # constant along y
        steps = np.diff(profile)
        assert np.all(steps >= -1e-7)  # monotone along +x
        jumps = np.flatnonzero(steps > 1e-7)
        np.testing.assert_allclose(steps[jumps], rise, atol=1e-6)
        np.testing.assert_array_equal(np.diff(jumps), tread)
        assert profile[COLS // 2 - 1] == profile[COLS // 2] == 0.0  # the robot spawns on a tread


def test_steps_blocks_and_heights():
    encoding = only(3, 0.5, only(2, 0.8))
    params = layer_parameters(encoding)
    side = params["steps_side_cells"]
    assert side == math.ceil(30 * 0.5) + 1
    field = heightfield(encoding, 4)
    assert field.min() >= 0.0 and field.max() <= 0.1 * 0.8 + 1e-7
    assert field.max() > 0.5 * 0.08  # heights fill the range
    blocks = field[: side * (ROWS // side), : side * (COLS // side)].reshape(ROWS // side, side, COLS // side, side)
    assert np.all(blocks == blocks[:, :1, :, :1])  # each block is one height


@pytest.mark.parametrize("index,max_amplitude", [(0, 0.1), (4, 0.1)])
def test_noise_layers_stay_within_their_amplitude(index, max_amplitude):
    for amplitude in (0.3, 1.0):
        field = heightfield(only(index + 1, 0.5, only(index, amplitude)), 11)
        assert np.abs(field).max() <= max_amplitude * amplitude + 1e-7
        assert np.abs(field).max() > 0.25 * max_amplitude * amplitude
        assert abs(float(field.mean())) < 0.5 * max_amplitude * amplitude


def test_hill_feature_size_sets_smoothness():
    smooth = heightfield(only(5, 1.0, only(4, 1.0)), 2).astype(np.float64)
    rough = heightfield(only(5, 0.0, only(4, 1.0)), 2).astype(np.float64)
    # Bigger features mean smaller slopes for the same amplitude.
    assert np.abs(np.diff(smooth, axis=1)).mean() < 0.8 * np.abs(np.diff(rough, axis=1)).mean()


def test_mountain_persistence_adds_fine_detail():
    coarse = heightfield(only(1, 0.0, only(0, 1.0)), 2).astype(np.float64)
    fine = heightfield(only(1, 1.0, only(0, 1.0)), 2).astype(np.float64)
    # Second differences measure the high-frequency content.
    assert np.abs(np.diff(fine, 2, axis=1)).mean() > 3 * np.abs(np.diff(coarse, 2, axis=1)).mean()


def test_same_inputs_same_terrain_in_another_process():
    encoding = [0.3, 0.5, 0.3, 0.3, 0.3, 0.5, 0.2, 0.5]
    here = heightfield(encoding, 42)
    assert np.array_equal(here, heightfield(encoding, 42))
    assert not np.array_equal(here, heightfield(encoding, 43))
    code = (
        "import sys, numpy as np; from terrains import heightfield; "
        f"sys.stdout.buffer.write(heightfield({encoding!r}, 42).tobytes())"
    )
    other = subprocess.run([sys.executable, "-c", code], capture_output=True, check=True).stdout
    assert other == here.tobytes()


@pytest.mark.parametrize(
    "bad,message",
    [
        ([0.0] * 7, "must have 8 values"),
        ([0.0] * 9, "must have 8 values"),
        ([0.0] * 7 + [float("nan")], "entry 7 (stairs_width) is nan"),
        ([float("inf")] + [0.0] * 7, "entry 0 (mountains_amplitude) is inf"),
        ([0.0, 0.0, 1.5] + [0.0] * 5, "entry 2 (steps_height) is 1.5, outside [0, 1]"),
        ([0.0, -0.1] + [0.0] * 6, "entry 1 (mountains_persistence) is -0.1"),
        (["a"] * 8, "must be 8 numbers"),
    ],
)
def test_bad_encodings_are_named(bad, message):
    with pytest.raises(ValueError) as error:
        heightfield(bad, 0)
    assert message in str(error.value)
    with pytest.raises(ValueError):
        validate_encoding(bad)


def test_cache_generates_once_and_evicts_oldest():
    cache = TerrainCache(capacity=2)
    a = cache.get(only(2, 0.5), 0)
    assert cache.get(only(2, 0.5), 0) is a
    assert (cache.hits, cache.misses) == (1, 1)
    cache.get(only(2, 0.6), 0)
    cache.get(only(2, 0.7), 0)
    assert (only(2, 0.5), 0) not in cache and len(cache) == 2
    assert not a.flags.writeable


def test_shipped_test_set():
    terrains = default_test_set()
    assert len(terrains) == 12
    kinds = [t["kind"] for t in terrains]
    assert kinds.count("single") == 8 and kinds.count("mixed") == 4
    singles = [t for t in terrains if t["kind"] == "single"]
    # Each single-type terrain uses exactly one of the four layers, and every layer has one.
    for t in singles:
        assert np.count_nonzero(np.array(t["encoding"][0::2])) == 1
    used = sorted(int(np.flatnonzero(np.array(t["encoding"][0::2]) > 0)[0]) for t in singles)
    assert sorted(set(used)) == [0, 1, 2, 3]
    # Version 2 keeps version 1's terrains first (steps moved off a grid cell).
    version_1 = load_encodings(ROOT / "runs" / "test_set_v1.json")
    assert [t["name"] for t in terrains[: len(version_1)]] == [t["name"] for t in version_1]
    # Held out: no test terrain is a cell of the shipped grid.
    grid = json.loads((ROOT / "runs" / "grid.json").read_text())["cells"]
    assert not {tuple(t["encoding"]) for t in terrains} & {tuple(map(float, c["encoding"])) for c in grid}


def test_encodings_file_errors(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"terrains": [{"encoding": [0.0] * 7}]}))
    with pytest.raises(ValueError, match="terrain 0: terrain encoding must have 8 values"):
        load_encodings(bad)
    bad.write_text("{not json")
    with pytest.raises(ValueError, match="not valid JSON"):
        load_encodings(bad)
    with pytest.raises(ValueError, match="does not exist"):
        load_encodings(tmp_path / "missing.json")
    bad.write_text(json.dumps({"terrains": [{"encoding": [0.0] * 8, "colour": 1}]}))
    with pytest.raises(ValueError, match="unknown keys"):
        load_encodings(bad)


def test_the_broad_test_set_is_its_seeded_draw_and_held_out():
    from terrains import broad_test_set, draw_broad_test_set, named_test_set

    shipped = broad_test_set()
    document = json.loads((ROOT / "runs" / "test_set_broad.json").read_text())
    # The shipped file is exactly what its recorded draw gives, so it can be remade and extended.
    assert shipped == draw_broad_test_set(len(shipped), seed=document["seed"])
    assert len(shipped) >= 50 and named_test_set("broad") == shipped
    assert draw_broad_test_set(5, seed=1) == draw_broad_test_set(5, seed=1) != draw_broad_test_set(5, seed=2)
    counts = {k: 0 for k in range(1, 5)}
    for terrain in shipped:
        pairs = np.array(terrain["encoding"]).reshape(4, 2)
        present = int((pairs.max(axis=1) > 0).sum())
        counts[present] += 1
        assert terrain["kind"] == ("single" if present == 1 else "mixed")
        assert len(terrain["name"].split("_", 2)[2].split("+")) == present
    assert all(count >= 8 for count in counts.values())  # every number of types, mixes of all four included
    grid = json.loads((ROOT / "runs" / "grid.json").read_text())["cells"]
    hand_made = named_test_set("handmade")
    encodings = {tuple(t["encoding"]) for t in shipped}
    assert not encodings & {tuple(map(float, c["encoding"])) for c in grid}
    assert not encodings & {tuple(t["encoding"]) for t in hand_made}
    with pytest.raises(ValueError, match="unknown test set 'hardest'"):
        named_test_set("hardest")


def test_poet_terrain_sample_writes_a_loadable_set_and_never_overwrites(tmp_path):
    from terrains import draw_broad_test_set, load_encodings
    from tests.helpers import run_poet

    out = tmp_path / "set.json"
    result = run_poet("terrain", "sample", "--count", "4", "--seed", "7", "--out", str(out))
    assert result.returncode == 0, result.stderr
    assert load_encodings(out) == draw_broad_test_set(4, seed=7)
    again = run_poet("terrain", "sample", "--count", "4", "--seed", "8", "--out", str(out))
    assert again.returncode == 2 and "exists" in again.stderr
    assert load_encodings(out) == draw_broad_test_set(4, seed=7)


def test_present_types_are_those_with_a_height_above_zero():
    from terrains import present_types

    assert present_types([0.0] * 8) == ()
    assert present_types([0.0, 0.9, 0.5, 0.0, 0.0, 0.0, 0.2, 0.0]) == ("steps", "stairs")  # sizes alone add nothing
    assert present_types([0.1] * 8) == ("mountains", "steps", "hills", "stairs")
    with pytest.raises(ValueError):
        present_types([0.1] * 7)


def test_a_type_alone_puts_its_height_and_shape_at_its_named_entries():
    from terrains import (
        ENCODING_NAMES,
        HEIGHT_INDEX,
        SHAPE_INDEX,
        TERRAIN_TYPES,
        EncodingError,
        present_types,
        type_encoding,
    )

    for kind in TERRAIN_TYPES:
        encoding = type_encoding(kind, 0.8, 0.3)
        assert ENCODING_NAMES[HEIGHT_INDEX[kind]].startswith(kind) and ENCODING_NAMES[SHAPE_INDEX[kind]].startswith(kind)
        assert encoding[HEIGHT_INDEX[kind]] == 0.8 and encoding[SHAPE_INDEX[kind]] == 0.3 and sum(encoding) == 1.1
        assert present_types(encoding) == (kind,)
    with pytest.raises(EncodingError, match="unknown terrain type"):
        type_encoding("lava", 0.5)
    with pytest.raises(EncodingError, match="outside"):
        type_encoding("hills", 1.5)
