"""Running the real CLI in a subprocess, as a user would."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path


def run_cli(*args: str | Path, cwd: Path | None = None,
            env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    environment = None if env is None else {**os.environ, **env}
    return subprocess.run([sys.executable, "-m", "paintlabel", *map(str, args)],
                          capture_output=True, text=True, cwd=cwd, env=environment)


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
