"""ADR's boundary rule on scripted queues, and its box draws."""

import numpy as np

from poet.curricula.teachers.adr import draw_terrain, move_boundary, open_boundaries

RULE = {"queue_length": 4, "step": 0.05, "widen_above": 0.75, "narrow_below": 0.25}


def test_a_boundary_widens_on_success_narrows_on_failure_and_waits_for_a_full_queue():
    low, high = [0.0] * 8, [0.0] * 8
    queue = []
    for success in (1.0, 1.0, 0.0):  # not full yet: nothing moves
        queue, moved = move_boundary(low, high, "2:high", queue + [success], **RULE)
        assert moved == "" and high[2] == 0.0
    queue, moved = move_boundary(low, high, "2:high", queue + [1.0], **RULE)  # mean 0.75: widen
    assert moved == "widened" and high[2] == 0.05 and queue == []
    queue, moved = move_boundary(low, high, "2:high", [0.0, 0.0, 1.0, 0.0], **RULE)  # mean 0.25: narrow
    assert moved == "narrowed" and high[2] == 0.0 and queue == []
    queue, moved = move_boundary(low, high, "2:high", [0.0, 1.0, 1.0, 0.0], **RULE)  # mean 0.5: kept, emptied
    assert moved == "kept" and high[2] == 0.0 and queue == []
    # A low side moves the other way, and never past the high side or out of [0, 1].
    low, high = [0.3] + [0.0] * 7, [0.32] + [0.0] * 7
    move_boundary(low, high, "0:low", [0.0] * 4, **RULE)
    assert low[0] == 0.32
    move_boundary(low, high, "0:low", [1.0] * 4, **RULE)
    assert abs(low[0] - 0.27) < 1e-12
    high[0] = 0.98
    move_boundary(low, high, "0:high", [1.0] * 4, **RULE)
    assert high[0] == 1.0


def test_draws_lie_in_the_box_and_pin_only_boundaries_that_can_move_out():
    low, high = [0.0] * 8, [0.0] * 8
    assert open_boundaries(low, high) == [f"{i}:high" for i in range(8)]  # flat ground: every high side
    high = [0.4, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    low = [0.1] + [0.0] * 7
    assert "1:high" not in open_boundaries(low, high) and "0:low" in open_boundaries(low, high)
    rng = np.random.default_rng(0)
    pinned = []
    for _ in range(300):
        encoding, boundary = draw_terrain(low, high, rng, boundary_probability=0.5)
        assert all(lo <= v <= hi for v, lo, hi in zip(encoding, low, high))
        if boundary:
            entry, side = boundary.split(":")
            assert encoding[int(entry)] == (low if side == "low" else high)[int(entry)]
        pinned.append(boundary)
    assert 100 < sum(bool(b) for b in pinned) < 200
    never = [draw_terrain(low, high, np.random.default_rng(s), boundary_probability=0.0)[1] for s in range(20)]
    assert never == [""] * 20
