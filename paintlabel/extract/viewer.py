"""``paintlabel view`` of extract's inputs and outputs: an ``.mkv`` recording (extracted on the
fly, nothing kept) and a frames folder, both in the extract layout."""

from __future__ import annotations

from pathlib import Path

from paintlabel.rerun.viewer import Selection, Viewer, progress_bar


def is_recording(path: Path) -> bool:
    return path.is_file() and path.suffix.lower() == ".mkv"


def is_frames(path: Path) -> bool:
    return path.is_dir() and any(not p.name.startswith(".") for p in path.glob("*.parquet"))


def write_recording(path: Path, selection: Selection, out: Path, progress: bool) -> list[Path]:
    """An .mkv: extracted (the real decoders, no Parquet kept) into the extract layout."""
    import tempfile

    from paintlabel.extract import ExtractConfig, extract
    from paintlabel.k4a.recording import open_recording

    end_s = None
    if selection.max is not None:
        with open_recording(path) as recording:
            fps = recording.info.fps
        end_s = (selection.max * selection.every - 0.5) / fps
    with tempfile.TemporaryDirectory(prefix="paintlabel-view-") as scratch:
        extract(ExtractConfig(recording=path, out=Path(scratch) / "frames", rrd=out,
                              every=selection.every, end_s=end_s, progress=progress))
    return [out]


def write_frames(path: Path, selection: Selection, out: Path, progress: bool) -> list[Path]:
    from paintlabel.calibration import parse_calibration
    from paintlabel.extract.rerun_frames import FramesRerun
    from paintlabel.io.png import decode_png
    from schemas.frames import frames_shards
    from schemas.parquet import iter_rows

    shards, metadata = frames_shards(path)
    calibration = None
    if metadata.get("calibration"):
        calibration = parse_calibration(metadata["calibration"],
                                        metadata.get("depth_mode") or "NFOV_UNBINNED",
                                        metadata.get("color_mode"), path)
    rerun = FramesRerun(out, metadata.get("recording") or path.name, calibration,
                        metadata.get("camera_pose"))
    try:
        with progress_bar(progress) as bar:
            for row in selection.pick(iter_rows(shards)):
                color = (row.get("color") or {}).get("bytes")
                depth = (row.get("depth") or {}).get("bytes")
                media = "image/jpeg" if color and color[:2] == b"\xff\xd8" else "image/png"
                rerun.capture(row["capture_index"], row.get("depth_timestamp_us")
                              or row.get("color_timestamp_us"), color, media,
                              None if depth is None else decode_png(depth))
                bar.update()
    finally:
        rerun.close()
    return [out]



VIEWERS = (Viewer("recording", is_recording, write_recording),
           Viewer("frames", is_frames, write_frames))
