"""The default folder layout under ``datasets/`` (shared/DESIGN.md §2.0).

``datasets/<name>/recordings/*.mkv`` -> ``datasets/<name>/frames/<recording>/`` (extract) ->
``datasets/<name>/labels/`` (label) -> ``datasets/<name>/runs/<run>/`` (train).
"""

from __future__ import annotations

from pathlib import Path

DATASETS_ROOT = Path("datasets")


def workspace_of_recording(recording: Path) -> Path:
    """A recording inside ``<ws>/recordings/`` belongs to ``<ws>``; any other lives in
    ``datasets/<stem>``."""
    recording = Path(recording)
    if recording.parent.name == "recordings":
        return recording.parent.parent
    return DATASETS_ROOT / recording.stem


def frames_dir(recording: Path, name: str) -> Path:
    return workspace_of_recording(recording) / "frames" / name
