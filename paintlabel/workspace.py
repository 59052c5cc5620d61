"""Every default path of a workspace, in one place (docs/workspace.md).

A workspace is one folder under ``datasets/``; each stage reads the previous stage's output
from it and writes its own beside it::

    datasets/<name>/recordings/<rec>.mkv     simulate (+ <rec>.truth.parquet), or your own
    datasets/<name>/frames/<rec>/            extract
    datasets/<name>/labels/                  label (label --preview: labels-preview/)
    datasets/<name>/runs/<run>/              train
    datasets/<name>/predict/                 predict
    datasets/<name>/eval/<segmenter>-<task>/ eval-grasp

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
    return frames_in(workspace_of_recording(recording), name)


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
    return labels_in(workspace_of_frames(frames))


def preview_dir(frames: list[Path]) -> Path:
    """``<workspace>/labels-preview``, where ``label --preview`` writes its overlays."""
    return labels_in(workspace_of_frames(frames), preview=True)


def run_dir(dataset: Path, run: str) -> Path:
    """``<workspace>/runs/<run>`` beside a dataset in ``<workspace>/labels``."""
    return run_in(Path(dataset).parent, run)


# -- each stage's output in a given workspace (the pipeline's layout, and each stage's own
# default once its workspace is known); ``name`` is the output's own name --------------------
def recording_in(workspace: Path, name: str = "sim") -> Path:
    return Path(workspace) / RECORDINGS / f"{name}.mkv"


def frames_in(workspace: Path, recording: str) -> Path:
    return Path(workspace) / FRAMES / recording


def labels_in(workspace: Path, preview: bool = False) -> Path:
    return Path(workspace) / (PREVIEW if preview else LABELS)


def run_in(workspace: Path, run: str) -> Path:
    return Path(workspace) / RUNS / run


def predict_in(workspace: Path, name: str = "predict") -> Path:
    return Path(workspace) / name


def eval_in(workspace: Path, name: str) -> Path:
    return Path(workspace) / EVAL / name


DEFAULT_RECORDING = recording_in(DEFAULT_WORKSPACE)
DEFAULT_FRAMES = DEFAULT_WORKSPACE / FRAMES
DEFAULT_LABELS = labels_in(DEFAULT_WORKSPACE)
