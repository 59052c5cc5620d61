"""Running the command line in tests, and what every stage's bad-input tests check of it.

``run_cli`` is the real thing: ``python -m paintlabel`` in a subprocess, as a user would run
it. ``run_cli_here`` runs the same ``paintlabel.cli.main`` (typer's parsing, the one-line
errors, exit codes) inside the test process, without starting an interpreter: for checks of
many refused options of a command that imports PyTorch, whose import costs seconds per
subprocess.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest


def run_cli(*args: str | Path, cwd: Path | None = None,
            env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    environment = None if env is None else {**os.environ, **env}
    return subprocess.run([sys.executable, "-m", "paintlabel", *map(str, args)],
                          capture_output=True, text=True, cwd=cwd, env=environment)


def run_cli_here(capsys: pytest.CaptureFixture, *args: str | Path
                 ) -> subprocess.CompletedProcess:
    from paintlabel.cli import main

    argv = ["paintlabel", *map(str, args)]
    capsys.readouterr()  # only this command's output
    saved, sys.argv = sys.argv, argv
    try:
        main()
        code = 0
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    finally:
        sys.argv = saved
    out, err = capsys.readouterr()
    return subprocess.CompletedProcess(argv, code, out, err)


def assert_clean_error(result: subprocess.CompletedProcess, *fragments: str) -> str:
    """Exit code 2 (as the README promises), exactly one line on stderr, no traceback, naming
    what is wrong."""
    assert result.returncode == 2, (result.returncode, result.stdout, result.stderr)
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, result.stderr
    assert "Traceback" not in result.stderr
    assert lines[0].startswith("paintlabel: error:"), lines[0]
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
    return lines[0]


def assert_nothing_written(out: Path) -> None:
    """A refused run leaves nothing behind: no ``out``, and none of the hidden siblings a
    write in progress uses (``.OUT.KIND-HOST-PID-…`` staging folders, ``.OUT.partial``, …:
    every name starting ``.OUT``)."""
    assert not out.exists()
    left = [p.name for p in out.parent.iterdir() if p.name.startswith(f".{out.name}")]
    assert not left, left


def blocked_import_env(folder: Path, package: str) -> dict[str, str]:
    """Environment for a subprocess in which ``import PACKAGE`` raises ImportError, as where
    it is not installed: a package of that name that refuses, first on PYTHONPATH (checked
    to take effect)."""
    (folder / package).mkdir(parents=True)
    (folder / package / "__init__.py").write_text(
        f'raise ImportError("{package} is blocked in this test")\n')
    path = os.pathsep.join(filter(None, [str(folder), os.environ.get("PYTHONPATH")]))
    check = subprocess.run([sys.executable, "-c", f"import {package}"],
                           env={**os.environ, "PYTHONPATH": path}, capture_output=True,
                           text=True)
    assert check.returncode != 0 and f"{package} is blocked" in check.stderr, check.stderr
    return {"PYTHONPATH": path}


class RecordingBar:
    """Stands in for tqdm where a test checks what a stage's progress bar was told, in order
    (``monkeypatch.setattr(stage_module, "tqdm", RecordingBar)``; ``bars`` reset per test)."""

    bars: list = []

    def __init__(self, *args, total=None, **options):
        self.total, self.n, self.events = total, 0, []
        RecordingBar.bars.append(self)

    def update(self, n=1):
        self.n += n
        self.events.append(("update", n))

    def reset(self, total=None):
        self.n = 0
        self.events.append(("reset", total))

    def set_description(self, text, refresh=True):
        self.events.append(("description", text))

    def close(self):
        self.events.append(("close", None))


def tiny_simulated_workspace(root: Path) -> dict[str, Path]:
    """A tiny simulated recording in ``root`` (3 captures, 0.6 s; its depth camera's pose and
    ground truth beside it), extracted and labelled: ``{"recording", "frames", "labels",
    "truth"}`` — the inputs the predict and claim tests share."""
    from paintlabel.extract import ExtractConfig, extract
    from paintlabel.label import LabelConfig, SplitRule, label
    from paintlabel.simulate import SimulateConfig, simulate

    recording = root / "recordings" / "sim.mkv"
    simulate(SimulateConfig(out=recording, seconds=0.6, seed=4, progress=False))
    frames = root / "frames" / "sim"
    extract(ExtractConfig(recording=recording, out=frames, progress=False))
    labels = root / "labels"
    label(LabelConfig(frames=[frames], out=labels, paint="sim", progress=False,
                      split=SplitRule(block_seconds=0.2, guard_seconds=0.0)))
    return {"recording": recording, "frames": frames, "labels": labels,
            "truth": recording.with_suffix(".truth.parquet")}
