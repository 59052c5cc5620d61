"""Every default path of a workspace, in one place (docs/workspace.md).

A workspace is one folder under ``datasets/``; each stage reads the previous stage's output
from it and writes its own beside it::

    datasets/<name>/recordings/<rec>.mkv     simulate (+ <rec>.truth.parquet), or your own
    datasets/<name>/frames/<rec>/            extract
    datasets/<name>/labels/                  label (label --preview: labels-preview/)
    datasets/<name>/runs/<run>/              train
    datasets/<name>/eval/<run>/              eval-grasp

Every ``--out`` overrides these. The built-in default workspace is ``datasets/sim``, the
simulated painted cloth.
"""

from __future__ import annotations

from pathlib import Path

from paintlabel.errors import PaintlabelError

DATASETS_ROOT = Path("datasets")
DEFAULT_WORKSPACE = DATASETS_ROOT / "sim"

RECORDINGS, FRAMES, LABELS, PREVIEW, RUNS, EVAL = ("recordings", "frames", "labels",
                                                   "labels-preview", "runs", "eval")

DEFAULT_RECORDING = DEFAULT_WORKSPACE / RECORDINGS / "sim.mkv"
DEFAULT_FRAMES = DEFAULT_WORKSPACE / FRAMES
DEFAULT_LABELS = DEFAULT_WORKSPACE / LABELS


def workspace_of_recording(recording: Path) -> Path:
    """A recording inside a folder named ``recordings`` belongs to that folder's parent (any
    such folder, not only under ``datasets/``); any other recording gets
    ``datasets/<file stem>``."""
    recording = Path(recording)
    if recording.parent.name == RECORDINGS:
        return recording.parent.parent
    return DATASETS_ROOT / recording.stem


def frames_dir(recording: Path, name: str) -> Path:
    """Where ``extract`` writes a recording's frames: ``<workspace>/frames/<name>`` (``name``
    is the recording id: the file stem, or ``--name``)."""
    return workspace_of_recording(recording) / FRAMES / name


def workspace_of_frames(frames: list[Path]) -> Path:
    """The one workspace whose ``frames`` folder holds every given frames folder;
    PaintlabelError (``--out`` is then required) otherwise."""
    workspaces = set()
    for path in frames:
        # as given where possible (relative paths print as the user typed them)
        candidates = (Path(path), *Path(path).parents, *Path(path).resolve().parents)
        workspace = next((p.parent for p in candidates if p.name == FRAMES), None)
        if workspace is None:
            raise PaintlabelError("--out is required: the frames are not in a "
                                  "<workspace>/frames folder", path)
        workspaces.add(workspace)
    if len(workspaces) != 1:
        raise PaintlabelError("--out is required: the frames come from several workspaces")
    return workspaces.pop()


def labels_dir(frames: list[Path]) -> Path:
    """``<workspace>/labels`` when every input lies in ``<workspace>/frames``."""
    return workspace_of_frames(frames) / LABELS


def preview_dir(frames: list[Path]) -> Path:
    """``<workspace>/labels-preview``, where ``label --preview`` writes its overlays."""
    return workspace_of_frames(frames) / PREVIEW


def run_dir(dataset: Path, run: str) -> Path:
    """``<workspace>/runs/<run>`` beside a dataset in ``<workspace>/labels``."""
    return Path(dataset).parent / RUNS / run


def eval_dir(run: Path) -> Path:
    """``<workspace>/eval/<run name>`` for a run folder in ``<workspace>/runs/``."""
    run = Path(run)
    return run.parent.parent / EVAL / run.name
