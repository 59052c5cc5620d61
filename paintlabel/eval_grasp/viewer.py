"""``paintlabel view`` of an evaluation folder: its attempts' summary, and each attempt's own
recording when it was run with ``--rrd``."""

from __future__ import annotations

from pathlib import Path

from paintlabel.errors import PaintlabelError
from paintlabel.rerun.viewer import Selection, Viewer


def is_eval(path: Path) -> bool:
    return path.is_dir() and ((path / "eval.json").is_file()
                              or (path / "attempts.parquet").is_file())


def write_eval(path: Path, selection: Selection, out: Path, progress: bool) -> list[Path]:
    from paintlabel.eval_grasp.rerun_summary import log_attempts

    if not (path / "attempts.parquet").is_file():
        raise PaintlabelError("the evaluation has no attempts.parquet yet (still running, or "
                              "stopped before its first cloth: resume it with --resume)", path)
    log_attempts(path / "attempts.parquet", out, selection)
    return [out, *sorted((path / "rrd").glob("*.rrd"))]


VIEWERS = (Viewer("eval", is_eval, write_eval),)
