"""``kill -9`` during a real ``extract`` or ``label`` run: the hidden partial folder stays (a
killed process cleans nothing up), a run still in progress keeps its own, and the next run of
the stage removes the stale one and writes a complete output.

A run is caught midway by freezing it (SIGSTOP) the moment its partial folder appears: its
work is well under a second, too short to hit with a timer, and a frozen process is a run in
progress that another run must leave alone. Then SIGKILL, as the OOM killer would.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from paintlabel.extract import ExtractConfig, extract
from paintlabel.label import LabelConfig, label
from tests.helpers import run_cli

CAPTURES = 60  # about 0.15 s of extract and 1 s of label work: a window the poll cannot miss


def _partials(out: Path) -> list[Path]:
    return sorted(out.parent.glob(f".{out.name}.partial-*"))


def _frozen_midway(args: list, out: Path) -> tuple[subprocess.Popen, Path]:
    """A ``python -m paintlabel ARGS`` process frozen while it fills its partial folder (a
    new one beside those already there), not yet renamed into ``out``."""
    before = set(_partials(out))
    for _ in range(5):  # a run that finished before the poll saw it is tried again
        process = subprocess.Popen([sys.executable, "-m", "paintlabel", *map(str, args)],
                                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        while process.poll() is None:
            new = [p for p in _partials(out) if p not in before]
            if new:
                process.send_signal(signal.SIGSTOP)
                if new[0].is_dir() and not out.exists():
                    assert f"-{process.pid}-" in new[0].name  # the owner is in its name
                    return process, new[0]
                break
            time.sleep(0.001)
        process.kill()
        process.wait()
    raise AssertionError(f"never caught paintlabel {args[0]} midway")


def _files(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}


def _kill_rerun_and_check(args: list, out: Path, reference: Path) -> None:
    """Two runs frozen at once (the second must keep the first's folder: it is in
    progress), both killed (their folders stay), then one plain run: the stale folders are
    gone and the output is byte for byte the reference's."""
    first, first_partial = _frozen_midway(args, out)
    second = None
    try:
        second, second_partial = _frozen_midway(args, out)
        assert first_partial.is_dir()  # the second run left the running one's folder alone
        for process in (first, second):
            process.kill()  # SIGKILL: no clean-up of any kind runs
            process.wait()
        assert _partials(out) == sorted([first_partial, second_partial]) and not out.exists()
    finally:
        for process in filter(None, (first, second)):
            process.kill()
            process.wait()
    result = run_cli(*args)
    assert result.returncode == 0, result.stderr
    assert _partials(out) == []
    assert [p.name for p in out.parent.iterdir() if p.name.startswith(".")] == []
    assert _files(out) == _files(reference)


def test_extract_after_a_kill_removes_the_partial_folder(make_recording, tmp_path):
    recording = make_recording("rec", captures=CAPTURES)
    reference = tmp_path / "reference" / "rec"
    extract(ExtractConfig(recording=recording, out=reference, progress=False))
    out = tmp_path / "ws" / "frames" / "rec"
    _kill_rerun_and_check(["extract", recording, "--out", out], out, reference)


def test_label_after_a_kill_removes_the_partial_folder(make_recording, tmp_path):
    recording = make_recording("rec", captures=CAPTURES)
    frames = tmp_path / "ws" / "frames"
    extract(ExtractConfig(recording=recording, out=frames / "rec", progress=False))
    # made where the killed run writes, then moved aside: the dataset card names its folder
    # as label was given it (its loading snippet runs as printed)
    out = tmp_path / "ws" / "labels"
    label(LabelConfig(frames=[frames], out=out, progress=False))
    reference = tmp_path / "reference" / "labels"
    reference.parent.mkdir()
    out.rename(reference)
    _kill_rerun_and_check(["label", frames, "--out", out], out, reference)
    assert os.listdir(out / "data")  # a dataset, not an empty folder
