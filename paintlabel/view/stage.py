"""``paintlabel view PATH``: any workspace output in the Rerun viewer, with its stage's
layout (docs/viewing.md)."""

from __future__ import annotations

import re
import tempfile
from dataclasses import dataclass
from pathlib import Path

from paintlabel.config import check_bounds, setting
from paintlabel.errors import PaintlabelError
from paintlabel.rerun.viewer import Selection, Viewer
from paintlabel.view.sources import viewer_of


@dataclass
class ViewConfig:
    path: Path | None = None
    save: Path | None = None  # write the recording here instead of opening a viewer
    serve: bool = False  # the web viewer, until Ctrl-C
    screenshot: Path | None = None  # a PNG of the headless viewer
    split: str | None = None  # labels: one split only
    every: int = setting(1, ge=1)
    max: int | None = setting(None, ge=1)
    port: int = setting(9090, ge=1, le=65535)  # --serve's web viewer
    wait: float = setting(10.0, gt=0)  # --screenshot: seconds the viewer gets to load
    at: str | None = None  # --screenshot: the time cursor, "N" (a step) or "Ns" (seconds)
    progress: bool = True

    def validate(self) -> None:
        check_bounds(self)
        if self.path is None:
            raise PaintlabelError("give the file or folder to view (paintlabel view PATH)")
        chosen = [flag for flag, on in (("--save", self.save is not None),
                                        ("--serve", self.serve),
                                        ("--screenshot", self.screenshot is not None)) if on]
        if len(chosen) > 1:
            raise PaintlabelError(f"{' and '.join(chosen)} exclude each other: choose one")
        if self.save is not None and self.save.suffix.lower() != ".rrd":
            raise PaintlabelError("--save writes a Rerun recording: name it FILE.rrd",
                                  self.save)
        if self.screenshot is not None and self.screenshot.suffix.lower() != ".png":
            raise PaintlabelError("--screenshot writes a PNG: name it FILE.png",
                                  self.screenshot)
        if self.at is not None and not re.fullmatch(r"\d+|\d+(\.\d*)?s", self.at):
            raise PaintlabelError(f"--at takes a step (120) or seconds (3.5s), got {self.at!r}")


@dataclass
class ViewSummary:
    kind: str
    files: list[Path]
    action: str
    note: str = ""  # after the files, in parentheses
    joiner: str = ": "  # between the action and the files

    def line(self) -> str:
        shown = ", ".join(str(path) for path in self.files)
        note = f" ({self.note})" if self.note else ""
        return f"{self.kind}: {self.action}{self.joiner}{shown}{note}"


def view(config: ViewConfig) -> ViewSummary:
    from paintlabel.view import show

    config.validate()
    path = Path(config.path)
    viewer = viewer_of(path)
    kind = viewer.kind
    if config.split is not None and not viewer.splits:
        raise PaintlabelError(f"--split chooses a labels dataset's split; a {kind} has none",
                              path)
    if config.split is not None and config.split not in viewer.splits:
        raise PaintlabelError(f"--split must be one of {', '.join(viewer.splits)} "
                              f"(got {config.split!r})")
    if viewer.recording_of is not None:  # e.g. a training run logs its own recording
        path = viewer.recording_of(path)
    existing = path.suffix.lower() == ".rrd" and config.save is None
    if existing:
        files = [path]  # already a recording: shown as it is
    else:
        files = _write(viewer, path, Selection(config.split, config.every, config.max),
                       _target(config, path, kind), config.progress)
    if config.screenshot is not None:
        show.screenshot(files, Path(config.screenshot), config.wait, config.at)
        return ViewSummary(kind, [Path(config.screenshot)], "screenshot written")
    if config.serve:
        show.serve(files, config.port)
        return ViewSummary(kind, files, "served")
    if config.save is None and show.has_display():
        show.spawn(files)
        return ViewSummary(kind, files, "opened in the Rerun viewer")
    if config.save is not None:
        return ViewSummary(kind, files, "written")
    if existing:  # a .rrd, or a training run's train.rrd: no copy, the file itself to open
        return ViewSummary(kind, files, "no display: the recording is", "nothing copied; open "
                           "it on a machine with one: rerun FILE, or here: paintlabel view "
                           "FILE --serve", joiner=" ")
    return ViewSummary(kind, files, "no display, so written instead (open it on a machine "
                       "with one: rerun FILE, or here: paintlabel view FILE --serve)")


def _target(config: ViewConfig, path: Path, kind: str) -> Path:
    from paintlabel.view import show

    if config.save is not None:
        return Path(config.save)
    if not (config.serve or config.screenshot) and not show.has_display():
        # nowhere to show it: a file where the user is, named after what it shows
        return Path.cwd() / f"{path.stem or path.name}.{kind}.rrd"
    return Path(tempfile.mkdtemp(prefix="paintlabel-view-")) / f"{kind}.rrd"


def _write(viewer: Viewer, path: Path, selection: Selection, target: Path, progress: bool
           ) -> list[Path]:
    """The recordings to show, ``target`` first, written under a temporary name and renamed:
    an interrupted view leaves no half recording under the asked-for name."""
    import shutil

    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise PaintlabelError(f"cannot write the recording ({exc.strerror})", target) from None
    partial = target.with_name(f".{target.name}.partial.rrd")
    try:
        if path.suffix.lower() == ".rrd":
            shutil.copyfile(path, partial)
            files = [partial]
        else:
            files = viewer.write(path, selection, partial, progress)
    except BaseException:
        partial.unlink(missing_ok=True)
        raise
    partial.replace(target)
    return [target, *files[1:]]
