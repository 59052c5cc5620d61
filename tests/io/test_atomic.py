"""Outputs appear whole or not at all, and with the permissions any other file would get."""

from __future__ import annotations

import os
import stat

import pytest

from paintlabel.errors import PaintlabelError
from paintlabel.io.atomic import atomic_output_dir, atomic_path, atomic_write_bytes


@pytest.fixture
def umask_022():
    previous = os.umask(0o022)
    yield
    os.umask(previous)


def mode(path) -> int:
    return stat.S_IMODE(os.stat(path).st_mode)


def test_files_and_folders_honour_the_umask(tmp_path, umask_022):
    atomic_write_bytes(tmp_path / "a.bin", b"x")
    assert mode(tmp_path / "a.bin") == 0o644  # not mkstemp's 0600
    with atomic_path(tmp_path / "b.bin") as temporary:
        temporary.write_bytes(b"y")
    assert mode(tmp_path / "b.bin") == 0o644
    with atomic_output_dir(tmp_path / "out") as staging:
        (staging / "c.txt").write_text("z")
    assert mode(tmp_path / "out") == 0o755 and mode(tmp_path / "out" / "c.txt") == 0o644
    os.umask(0o077)
    atomic_write_bytes(tmp_path / "private.bin", b"x")
    assert mode(tmp_path / "private.bin") == 0o600


def test_a_failed_write_leaves_nothing_behind(tmp_path):
    with pytest.raises(RuntimeError), atomic_path(tmp_path / "a.bin") as temporary:
        temporary.write_bytes(b"half")
        raise RuntimeError("crash")
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(RuntimeError), atomic_output_dir(tmp_path / "out") as staging:
        (staging / "half.txt").write_text("x")
        raise RuntimeError("crash")
    assert list(tmp_path.iterdir()) == []


def test_an_existing_folder_is_kept_until_the_new_one_is_complete(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "old.txt").write_text("old")
    with pytest.raises(PaintlabelError, match="not empty"), atomic_output_dir(out):
        pass
    with pytest.raises(RuntimeError), atomic_output_dir(out, overwrite=True) as staging:
        (staging / "new.txt").write_text("new")
        raise RuntimeError("crash")
    assert [p.name for p in out.iterdir()] == ["old.txt"]
    with atomic_output_dir(out, overwrite=True) as staging:
        (staging / "new.txt").write_text("new")
    assert [p.name for p in tmp_path.iterdir()] == ["out"]
    assert [p.name for p in out.iterdir()] == ["new.txt"]
