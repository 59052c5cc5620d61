"""Content digests of files and folders, cached by (size, mtime) between runs.

A pipeline stage is up to date when the digests of its inputs and outputs are what the lock
file recorded. Hashing is sha256 over the bytes (a folder: over its files' relative paths and
digests, in sorted order); a file whose size and modification time are those the cache saw
keeps its recorded digest without being read again, so an up-to-date check costs a ``stat``
per file.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

CHUNK = 1 << 20


def _file_sha(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        while chunk := handle.read(CHUNK):
            digest.update(chunk)
    return digest.hexdigest()


class DigestCache:
    """``{path: [size, mtime_ns, sha256]}`` of the files seen, read from and saved to the
    lock file."""

    def __init__(self, entries: dict | None = None):
        self.entries: dict[str, list] = dict(entries or {})

    def file(self, path: Path) -> str:
        stat = path.stat()
        key = str(path)
        known = self.entries.get(key)
        if known and known[0] == stat.st_size and known[1] == stat.st_mtime_ns:
            return known[2]
        sha = _file_sha(path)
        self.entries[key] = [stat.st_size, stat.st_mtime_ns, sha]
        return sha

    def path(self, path: Path) -> str | None:
        """The digest of a file or a folder (None: it does not exist). Hidden files (``.*``:
        temporary names of writes in progress) do not count."""
        path = Path(path)
        if path.is_file():
            return self.file(path)
        if not path.is_dir():
            return None
        digest = hashlib.sha256()
        for root, dirs, files in os.walk(path):
            dirs[:] = sorted(d for d in dirs if not d.startswith("."))
            for name in sorted(f for f in files if not f.startswith(".")):
                full = Path(root) / name
                digest.update(str(full.relative_to(path)).encode() + b"\0")
                digest.update(self.file(full).encode())
        return digest.hexdigest()
