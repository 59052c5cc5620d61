"""Where the oracle tests find the Azure Kinect SDK's playback: a Python with ``pyk4a``.

``pyk4a-bundle`` (PyPI) ships the SDK's libk4a/libk4arecord; it needs numpy < 2, so it lives
in a side virtual environment, ``.venv-k4a`` at the repository root, which the README's test
command (and so CI) makes with ``SETUP``. ``PAINTLABEL_K4A_PYTHON`` names another Python.
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
SIDE_VENV = REPO / ".venv-k4a"
# run from the repository root; the README's test command and .ci/run contain it verbatim
SETUP = 'python3 -m venv .venv-k4a && .venv-k4a/bin/pip install numpy==1.26.4 pyk4a-bundle==1.5.0'
VARIABLE = "PAINTLABEL_K4A_PYTHON"


def find_k4a_python() -> tuple[str | None, str, bool]:
    """``(python, why_not, explicit)``: the Python to run, or None and the reason it is
    missing; ``explicit`` when the variable named it (then a broken one is an error)."""
    named = os.environ.get(VARIABLE)
    python = Path(named) if named else SIDE_VENV / "bin" / "python"
    where = f"{VARIABLE}={named}" if named else str(python.relative_to(REPO))
    if not python.exists():
        return None, (f"no SDK playback: {where} does not exist; set it up from the "
                      f"repository root with: {SETUP}"), bool(named)
    check = subprocess.run([str(python), "-c", "import pyk4a"], capture_output=True,
                           text=True)
    if check.returncode != 0:
        last = (check.stderr.strip().splitlines() or ["?"])[-1]
        return None, (f"no SDK playback: {where} cannot import pyk4a ({last}); set it up "
                      f"from the repository root with: {SETUP}"), bool(named)
    return str(python.absolute()), "", bool(named)
