"""Where ``paintlabel view`` sends a recording: the desktop viewer (when there is a display),
a file (``--save``), the web viewer (``--serve``), or a PNG taken by a headless viewer
(``--screenshot``: how the README's pictures are made, and a way to look at a layout on a
machine with no screen).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

from paintlabel.errors import PaintlabelError

SCREENSHOT_SIZE = "1600x1000"
VULKAN_HINT = "on Debian, apt install mesa-vulkan-drivers libvulkan1"


def has_display() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")) \
        or sys.platform in ("darwin", "win32")


def viewer_executable() -> str:
    """The ``rerun`` viewer that ships with the installed rerun-sdk (next to this Python
    first: a venv's viewer need not be on PATH)."""
    beside = Path(sys.executable).with_name("rerun")
    if beside.is_file():
        return str(beside)
    found = shutil.which("rerun")
    if found is None:
        raise PaintlabelError("no Rerun viewer found: pip install rerun-sdk (it ships the "
                              "'rerun' viewer), or use --save FILE")
    return found


def spawn(files: list[Path]) -> None:
    """The desktop viewer on ``files``, left running after this command returns."""
    subprocess.Popen([viewer_executable(), *map(str, files)], start_new_session=True,
                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def serve(files: list[Path], port: int) -> None:
    """The web viewer on ``files`` until Ctrl-C."""
    command = [viewer_executable(), "--serve-web", "--web-viewer-port", str(port),
               *map(str, files)]
    with contextlib.suppress(KeyboardInterrupt):  # Ctrl-C is how a served view ends
        subprocess.run(command, check=False)


def screenshot(files: list[Path], png: Path, wait_s: float = 10.0, at: str | None = None,
               port: int = 9890) -> None:
    """A PNG of the viewer showing ``files``, rendered without a window or GPU; ``at``: the
    time cursor (``"120"``: a step of a sequence timeline, ``"3.5s"``: seconds), else the end.

    Rerun's headless viewer draws through Vulkan: on a machine without a GPU it needs Mesa's
    software driver (Debian: ``mesa-vulkan-drivers`` and ``libvulkan1``).
    """
    import rerun as rr

    os.environ["PATH"] = str(Path(viewer_executable()).parent) + os.pathsep + \
        os.environ.get("PATH", "")
    png = png.resolve()
    png.parent.mkdir(parents=True, exist_ok=True)
    try:
        viewer = rr.Viewer.spawn(headless=True, port=port,
                                 extra_args=["--window-size", SCREENSHOT_SIZE])
    except Exception as exc:  # rerun raises plain RuntimeErrors for a missing viewer
        raise PaintlabelError(f"cannot start the headless viewer ({exc}); it needs Vulkan: "
                              f"{VULKAN_HINT}") from None
    try:
        for path in files:
            viewer.open(str(path.resolve()))
        time.sleep(wait_s)  # the viewer loads and lays out in its own time; no "ready" signal
        if at is not None:
            cursor = ({"duration": float(at[:-1])} if at.endswith("s")
                      else {"sequence": int(at)})
            viewer.set_time(**cursor, play_state="paused")
            time.sleep(2.0)  # the views redraw at the new time
        partial = png.with_name(f".{png.name}.partial.png")
        viewer.save_screenshot(str(partial))
        os.replace(partial, png)
    except Exception as exc:  # the viewer process died: most often it found nothing to draw with
        raise PaintlabelError(f"the headless viewer failed ({exc}); it draws through Vulkan "
                              f"or a GL it can render with: {VULKAN_HINT}", png) from None
    finally:
        with contextlib.suppress(Exception):  # already gone: nothing to stop
            viewer.quit()
