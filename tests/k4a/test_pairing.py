"""The SDK's capture-pairing rule on hand-made block sequences."""

import pytest

from paintlabel.k4a.pairing import pair_captures, sync_delays_ns

PERIOD = 33_333_333  # 30 fps in ns
KEYS = ("color", "depth", "ir")


def frames(*tracks_per_capture, start=0, jitter=None):
    """Blocks in file order: capture i holds the listed tracks at i * PERIOD."""
    blocks = []
    for index, tracks in enumerate(tracks_per_capture):
        for key in tracks:
            offset = (jitter or {}).get(key, 0)
            blocks.append((key, start + index * PERIOD + offset, f"{key}{index}"))
    return blocks


def test_complete_captures_pair_up():
    captures = list(pair_captures(frames(KEYS, KEYS, KEYS), KEYS, PERIOD))
    assert captures == [{k: f"{k}{i}" for k in KEYS} for i in range(3)]


def test_a_dropped_color_frame_gives_a_capture_without_color():
    captures = list(pair_captures(frames(KEYS, ("depth", "ir"), KEYS), KEYS, PERIOD))
    assert [sorted(c) for c in captures] == [sorted(KEYS), ["depth", "ir"], sorted(KEYS)]
    assert captures[2]["color"] == "color2"


def test_a_dropped_first_depth_frame_does_not_shift_later_pairs():
    captures = list(pair_captures(frames(("color",), KEYS, KEYS), KEYS, PERIOD))
    assert captures[0] == {"color": "color0"}
    assert captures[1] == {"color": "color1", "depth": "depth1", "ir": "ir1"}


def test_blocks_within_half_a_period_join_the_earliest():
    half = PERIOD // 2
    inside = frames(KEYS, jitter={"depth": half - 1})
    assert list(pair_captures(inside, KEYS, PERIOD)) == [{"color": "color0", "depth": "depth0",
                                                          "ir": "ir0"}]
    # exactly half a period later is outside the window (strict <, as the SDK)
    outside = frames(KEYS, jitter={"depth": half})
    captures = list(pair_captures(outside, KEYS, PERIOD))
    assert captures == [{"color": "color0", "ir": "ir0"}, {"depth": "depth0"}]


def test_file_order_is_kept_per_track_even_when_tracks_interleave_late():
    # all color blocks first, then all depth blocks: the SDK reads each track separately
    blocks = [("color", i * PERIOD, f"c{i}") for i in range(3)]
    blocks += [("depth", i * PERIOD, f"d{i}") for i in range(3)]
    captures = list(pair_captures(blocks, ("color", "depth"), PERIOD))
    assert captures == [{"color": f"c{i}", "depth": f"d{i}"} for i in range(3)]


@pytest.mark.parametrize("delay", [20_000_000, -20_000_000])
def test_depth_delay_shifts_the_sync_timestamps(delay):
    # device timestamps: depth is `delay` after color; without the shift they would not pair
    delays = sync_delays_ns(delay, ("color", "depth"))
    blocks = []
    for i in range(3):
        color_ts, depth_ts = i * PERIOD, i * PERIOD + delay
        blocks.append(("color", color_ts + delays["color"], f"c{i}"))
        blocks.append(("depth", depth_ts + delays["depth"], f"d{i}"))
    blocks.sort(key=lambda block: block[1])
    captures = list(pair_captures(blocks, ("color", "depth"), PERIOD))
    assert captures == [{"color": f"c{i}", "depth": f"d{i}"} for i in range(3)]


def test_sync_delays_follow_the_sign_rule():
    assert sync_delays_ns(5, KEYS) == {"color": 5, "depth": 0, "ir": 0}
    assert sync_delays_ns(-5, KEYS) == {"color": 0, "depth": 5, "ir": 5}
    assert sync_delays_ns(0, KEYS) == {"color": 0, "depth": 0, "ir": 0}


def test_a_track_that_ends_early_leaves_the_others_alone():
    blocks = frames(KEYS, KEYS, ("color",), ("color",))
    captures = list(pair_captures(blocks, KEYS, PERIOD))
    assert [sorted(c) for c in captures][2:] == [["color"], ["color"]]


def test_unknown_tracks_are_ignored_and_empty_input_gives_nothing():
    assert list(pair_captures([("imu", 0, "x")], KEYS, PERIOD)) == []
    with pytest.raises(ValueError):
        list(pair_captures([], KEYS, 1))
