"""SHA-256 of files, computed in a thread alongside a stage's work (hashlib releases the GIL
while it hashes, so this costs the stage almost nothing)."""

from __future__ import annotations

import hashlib
import threading
from pathlib import Path

CHUNK = 8 << 20


class BackgroundSha256:
    def __init__(self, paths: list[Path]):
        self._paths = [Path(p) for p in paths]
        self._results: dict[Path, str | OSError] = {}
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        for path in self._paths:
            digest = hashlib.sha256()
            try:
                with open(path, "rb") as source:
                    while chunk := source.read(CHUNK):
                        digest.update(chunk)
            except OSError as exc:
                self._results[path] = exc
                continue
            self._results[path] = digest.hexdigest()

    def result(self) -> dict[Path, str | OSError]:
        """Per path its hex digest, or the OSError that stopped reading it (waits)."""
        self._thread.join()
        return self._results
