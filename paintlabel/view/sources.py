"""``paintlabel view``'s inputs: which registered viewer (:mod:`paintlabel.stages`) a path is
for. ``view`` knows no stage's file layout: each stage's ``viewer.py`` says what its outputs
look like and how they become a Rerun recording in its layout."""

from __future__ import annotations

from pathlib import Path

from paintlabel.errors import PaintlabelError
from paintlabel.rerun.viewer import Viewer

# a Rerun recording already: shown as it is (``--save`` copies it)
RRD = Viewer("rrd", lambda path: path.is_file() and path.suffix.lower() == ".rrd")


def viewer_of(path: Path) -> Viewer:
    """The viewer for ``path``; PaintlabelError (one line) if no stage's viewer knows it."""
    from paintlabel.stages import viewers

    if not path.exists():
        raise PaintlabelError("no such file or folder", path)
    for viewer in (RRD, *viewers()):
        if viewer.recognises(path):
            return viewer
    if path.is_file():
        raise PaintlabelError("not something paintlabel view shows: give a .rrd, a .mkv "
                              "recording or a workspace folder", path)
    raise PaintlabelError("not a paintlabel output folder: view shows a frames folder "
                          "(paintlabel extract), a labels dataset (label), a training run "
                          "(train), a predict folder (predict) or an eval folder (eval-grasp)",
                          path)


def kind_of(path: Path) -> str:
    """The kind of workspace output ``path`` is (the word ``view`` prints)."""
    return viewer_of(path).kind
