"""Output folders that appear whole or not at all.

A stage writes into a hidden sibling folder and renames it into place only when everything
succeeded, so an error, a Ctrl-C or a crash never leaves a half-written dataset behind.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path

from paintlabel.errors import PaintlabelError


def current_umask() -> int:
    """The process's umask (reading it means setting it: put it straight back)."""
    umask = os.umask(0)
    os.umask(umask)
    return umask


def check_output_dir(out: Path, overwrite: bool) -> None:
    """Refuse an existing non-empty folder (unless overwrite) or a path that is a file."""
    if out.exists():
        if not out.is_dir():
            raise PaintlabelError("output path exists and is not a folder", out)
        if any(out.iterdir()) and not overwrite:
            raise PaintlabelError("output folder exists and is not empty (use --overwrite)", out)


@contextlib.contextmanager
def atomic_output_dir(out: str | Path, overwrite: bool = False) -> Iterator[Path]:
    """Yield a temporary folder that replaces ``out`` when the block completes normally."""
    out = Path(out)
    check_output_dir(out, overwrite)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=out.parent))
    except OSError as exc:
        raise PaintlabelError(f"cannot write the output folder ({exc.strerror})", out) from None
    try:
        yield staging
        # mkdtemp makes the folder private (0700); give it the permissions a plain mkdir would
        os.chmod(staging, 0o777 & ~current_umask())
        if out.exists():
            # replace the old result only now that the new one is complete
            trash = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-", dir=out.parent))
            os.replace(out, trash / out.name)
            os.replace(staging, out)
            shutil.rmtree(trash, ignore_errors=True)
        else:
            os.replace(staging, out)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """A temporary name beside ``path`` for a writer to fill; renamed to ``path`` when the
    block completes, removed if it fails."""
    path = Path(path)
    if path.is_dir():
        raise PaintlabelError("output path is a folder", path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
        os.close(handle)
    except OSError as exc:
        raise PaintlabelError(f"cannot write the file ({exc.strerror})", path) from None
    try:
        yield Path(temporary)
        # mkstemp makes the file private (0600); give it what a plain open() would (0644
        # under the usual umask), like every other output
        os.chmod(temporary, 0o666 & ~current_umask())
        os.replace(temporary, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(temporary)
        raise


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    """Write a file under a temporary name in its folder and rename it into place."""
    with atomic_path(path) as temporary:
        try:
            temporary.write_bytes(data)
        except OSError as exc:
            raise PaintlabelError(f"cannot write the file ({exc.strerror})", path) from None
