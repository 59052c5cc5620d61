"""Contiguous time blocks dealt 4:1:1, deterministic for a seed, with guard gaps."""

import json
import re
from collections import Counter

import numpy as np
import pytest

from paintlabel.errors import PaintlabelError
from paintlabel.label.config import LabelConfig
from paintlabel.label.splits import SplitRule
from tests.conftest import REPO
from tests.helpers import run_cli_here


def blocks(rule, recording, count):
    return [rule.split_of_block(recording, b) for b in range(count)]


def test_every_run_of_six_blocks_is_dealt_four_one_one():
    rule = SplitRule(block_seconds=2.0, guard_seconds=0.0, seed=3)
    deal = blocks(rule, "rec", 600)
    for run in range(100):
        assert sorted(deal[6 * run:6 * run + 6]) == [0, 0, 0, 0, 1, 2]
    assert deal != blocks(SplitRule(2.0, 0.0, seed=4), "rec", 600)  # the seed matters
    assert deal != blocks(rule, "other", 600)  # each recording is dealt on its own
    assert deal == blocks(SplitRule(2.0, 0.0, seed=3), "rec", 600)  # and reproducibly


def run_deal(rule, recording, run):
    return tuple(rule.split_of_block(recording, 6 * run + p) for p in range(6))


def assert_dealt_independently(deals):
    """``deals``: one run's order each, drawn for different (seed, recording, run) keys. The
    hash must spread them over the 30 orders of 4:1:1, not repeat one: the same order for every
    run would put validation at one fixed offset in every 30 s of every recording."""
    assert len(deals) == 120
    assert len(set(deals)) >= 20, Counter(deals)  # 30 possible; ~29 expected from 120 draws
    for split in (1, 2):  # validation, test
        positions = Counter(d.index(split) for d in deals)
        # all six offsets, none starved: 20 each expected
        assert sorted(positions) == list(range(6)) and min(positions.values()) >= 10, positions


def test_runs_recordings_and_seeds_each_change_the_deal():
    rule = SplitRule(block_seconds=2.0, guard_seconds=0.0, seed=3)
    assert_dealt_independently([run_deal(rule, "rec", run) for run in range(120)])
    assert_dealt_independently([run_deal(rule, f"rec{i}", 0) for i in range(120)])
    assert_dealt_independently([run_deal(SplitRule(2.0, 0.0, seed=s), "rec", 0)
                                for s in range(120)])
    # and run by run, not just somewhere: another recording or seed redraws nearly every run
    # (each matches by chance 1 time in 30)
    other_recording = SplitRule(2.0, 0.0, seed=3)
    other_seed = SplitRule(2.0, 0.0, seed=4)
    for other, recording in ((other_recording, "other"), (other_seed, "rec")):
        same = sum(run_deal(rule, "rec", r) == run_deal(other, recording, r) for r in range(120))
        assert same <= 12, same


def test_a_capture_takes_its_blocks_split():
    rule = SplitRule(block_seconds=2.0, guard_seconds=0.0, seed=0)
    names = ("train", "validation", "test")
    for seconds in (0.0, 1.99, 2.0, 7.3, 59.9):
        assert rule.assign("r", seconds) == names[rule.split_of_block("r", int(seconds // 2))]
    counts = Counter(rule.assign("r", t / 10) for t in range(1200))  # 120 s at 10 fps
    assert counts == {"train": 800, "validation": 200, "test": 200}


def test_the_guard_drops_frames_at_borders_between_different_splits_only():
    rule = SplitRule(block_seconds=2.0, guard_seconds=0.5, seed=0)
    deal = blocks(rule, "r", 60)
    for block in range(1, 59):
        border = 2.0 * block
        different = deal[block - 1] != deal[block]
        assert (rule.assign("r", border + 0.1) is None) == different
        assert (rule.assign("r", border - 0.1) is None) == different
        assert rule.assign("r", border + 0.3) is not None  # beyond half the guard
    assert rule.assign("r", 0.05) is not None  # the recording's start is no border


@pytest.mark.parametrize("rule", [SplitRule(0.0), SplitRule(2.0, 2.0), SplitRule(2.0, -1.0)])
def test_impossible_rules_are_refused(rule):
    with pytest.raises(PaintlabelError):
        rule.validate()


def documented_guard_seconds() -> float:
    """The default ``--guard-seconds`` as docs/contracts.md (the labels contract) and the
    README's option table state it; the two must agree."""
    contract = (REPO / "docs" / "contracts.md").read_text()
    stated = re.findall(r"`--guard-seconds`,\s+default\s+([0-9.]+)", contract)
    readme = (REPO / "README.md").read_text()
    table = re.findall(r"`--guard-seconds G`, `--seed N` \| splits \(below\); defaults "
                       r"([0-9.]+), ([0-9.]+), ([0-9.]+)", readme)
    assert len(stated) == 1 and len(table) == 1, (stated, table)
    assert float(stated[0]) == float(table[0][1]), (stated, table)
    return float(stated[0])


def test_the_default_guard_is_the_documented_one(make_frames, tmp_path, capsys):
    guard = documented_guard_seconds()
    assert guard > 0  # the docs promise a gap: near-identical neighbours in no two splits
    assert SplitRule().guard_seconds == guard
    assert LabelConfig().split.guard_seconds == guard
    # and what `paintlabel label` records when no split option is typed
    frames = make_frames("rec", captures=3)
    out = tmp_path / "labels"
    result = run_cli_here(capsys, "label", frames.parent, "--out", out)
    assert result.returncode == 0, result.stderr
    rule = json.loads((out / "meta" / "info.json").read_text())["split_rule"]
    assert rule["guard_seconds"] == guard and rule["block_seconds"] == 5.0


def test_the_default_guard_leaves_a_gap_between_blocks_of_different_splits():
    """Two minutes at 30 fps under the default rule: at each border between blocks of two
    different splits the nearest captures of the two are at least the guard apart (about
    guard x fps captures left out); where neighbouring blocks share a split, none is."""
    rule, fps = SplitRule(), 30
    guard = documented_guard_seconds()
    times = np.arange(120 * fps) / fps
    splits = [rule.assign("rec", t) for t in times]
    deal = blocks(rule, "rec", int(times[-1] // rule.block_seconds) + 1)
    borders = {"different": 0, "same": 0}
    for block in range(1, len(deal)):
        border = block * rule.block_seconds
        before = [t for t, s in zip(times, splits, strict=True)
                  if border - rule.block_seconds <= t < border and s is not None]
        after = [t for t, s in zip(times, splits, strict=True)
                 if border <= t < border + rule.block_seconds and s is not None]
        gap = min(after) - max(before)
        if deal[block - 1] != deal[block]:
            borders["different"] += 1
            assert gap >= guard - 1e-9, (border, gap)
            left_out = sum(1 for t, s in zip(times, splits, strict=True)
                           if abs(t - border) <= guard and s is None)
            assert abs(left_out - guard * fps) <= 1, (border, left_out)
        else:
            borders["same"] += 1
            assert gap == pytest.approx(1 / fps), (border, gap)
    assert borders["different"] > 5 and borders["same"] > 0, borders  # both kinds were seen
