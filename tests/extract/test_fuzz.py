"""Mutated recordings: whatever the damage, extract gives a result or one clear error.

Mutations are seeded (the test is reproducible) and aimed where parsers break: the header
and metadata region, element sizes, random bytes anywhere, and truncation.
"""

import os
import random
import shutil

import pyarrow.parquet as pq
import pytest

from paintlabel.errors import PaintlabelError
from paintlabel.extract import ExtractConfig, extract

ITERATIONS = int(os.environ.get("PAINTLABEL_FUZZ_ITERATIONS", "300"))


def mutate(data: bytes, rng: random.Random) -> bytes:
    data = bytearray(data)
    kind = rng.choice(["header_byte", "header_byte", "any_byte", "truncate", "zero_run",
                       "insert", "size_field", "duplicate"])
    header_end = min(len(data), 6000)
    if kind == "header_byte":
        for _ in range(rng.randint(1, 4)):
            data[rng.randrange(header_end)] = rng.randrange(256)
    elif kind == "any_byte":
        for _ in range(rng.randint(1, 8)):
            data[rng.randrange(len(data))] = rng.randrange(256)
    elif kind == "truncate":
        data = data[: rng.randrange(len(data))]
    elif kind == "zero_run":
        start = rng.randrange(len(data))
        data[start : start + rng.randint(1, 300)] = bytes(min(300, len(data) - start))
    elif kind == "insert":
        at = rng.randrange(len(data))
        data[at:at] = bytes(rng.randrange(256) for _ in range(rng.randint(1, 16)))
    elif kind == "size_field":
        # set a byte to a value that makes a vint long or all-ones (huge / unknown sizes)
        data[rng.randrange(header_end)] = rng.choice([0x01, 0xFF, 0x00, 0x80, 0x7F])
    else:
        start = rng.randrange(len(data))
        chunk = data[start : start + rng.randint(1, 2000)]
        at = rng.randrange(len(data))
        data[at:at] = chunk
    return bytes(data)


def test_mutated_recordings_never_escape_as_anything_but_a_clear_error(make_recording,
                                                                       tmp_path):
    source = make_recording(captures=3, ir=True).read_bytes()
    rng = random.Random(20261214)
    outcomes = {"ok": 0, "error": 0}
    for iteration in range(ITERATIONS):
        path = tmp_path / f"m{iteration}.mkv"
        path.write_bytes(mutate(source, rng))
        out = tmp_path / f"out{iteration}"
        try:
            summary = extract(ExtractConfig(recording=path, out=out, ir=True, progress=False))
        except PaintlabelError as exc:
            message = str(exc)
            assert "\n" not in message and message, repr(message)
            assert not out.exists(), "an error must leave nothing behind"
            outcomes["error"] += 1
        else:
            table = pq.read_table(summary.shards)
            assert table.num_rows == summary.captures_written
            outcomes["ok"] += 1
        path.unlink()
        shutil.rmtree(out, ignore_errors=True)
    # both outcomes must actually occur, or the mutations are not testing anything
    assert outcomes["ok"] > 20 and outcomes["error"] > 20, outcomes


@pytest.mark.parametrize("keep", [0, 4, 40, 200, 1000])
def test_every_short_prefix_fails_cleanly(make_recording, tmp_path, keep):
    data = make_recording(captures=1).read_bytes()
    path = tmp_path / "prefix.mkv"
    path.write_bytes(data[:keep])
    with pytest.raises(PaintlabelError):
        extract(ExtractConfig(recording=path, out=tmp_path / "o", progress=False))
