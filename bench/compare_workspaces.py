"""Do two workspaces hold the same outputs? For a refactoring's "behaviour unchanged" check:
run the same pipeline before and after (same machine), then

    python bench/compare_workspaces.py BEFORE/datasets/sim AFTER/datasets/sim

Each file is compared byte for byte. Where the bytes differ, a Parquet file's rows are compared
without their wall-time columns, and a Rerun recording's rows entity by entity without Rerun's
row ids: a ``.rrd`` differs in bytes from run to run even on the same code, since its row ids
carry the time of logging.
"""

from __future__ import annotations

import argparse
import hashlib
from collections import defaultdict
from pathlib import Path


def _files(root: Path) -> set[Path]:
    return {path.relative_to(root) for path in root.rglob("*") if path.is_file()}


def _parquet_difference(a: Path, b: Path) -> str:
    import pyarrow.parquet as pq

    def table(path):
        read = pq.read_table(path)
        return {name: read.column(name).to_pylist() for name in read.column_names
                if "wall" not in name and "seconds" not in name}

    first, second = table(a), table(b)
    if set(first) != set(second):
        return f"columns differ: {sorted(set(first) ^ set(second))}"
    changed = sorted(name for name in first if first[name] != second[name])
    return f"values differ in {changed}" if changed else "same rows (wall times aside)"


def _rrd_rows(path: Path) -> dict[str, list[str]]:
    from rerun import chunk

    rows: dict[str, list[str]] = defaultdict(list)
    for piece in chunk.RrdReader(path).store().stream():
        for values in piece.to_record_batch().to_pylist():
            values.pop("rerun.controls.RowId", None)
            text = repr(sorted(values.items(), key=lambda item: item[0]))
            rows[piece.entity_path].append(hashlib.sha256(text.encode()).hexdigest())
    return {entity: sorted(digests) for entity, digests in rows.items()}


def _rrd_difference(a: Path, b: Path) -> str:
    first, second = _rrd_rows(a), _rrd_rows(b)
    changed = sorted(e for e in set(first) | set(second) if first.get(e) != second.get(e))
    return f"rows differ at {changed}" if changed else "same rows (row ids aside)"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("before", type=Path)
    parser.add_argument("after", type=Path)
    args = parser.parse_args()
    first, second = _files(args.before), _files(args.after)
    for path in sorted(first ^ second):
        print(f"only in {'before' if path in first else 'after'}: {path}")
    for path in sorted(first & second):
        a, b = args.before / path, args.after / path
        if a.read_bytes() == b.read_bytes():
            print(f"same bytes   {path}")
        elif path.suffix == ".parquet":
            print(f"differ       {path}: {_parquet_difference(a, b)}")
        elif path.suffix == ".rrd":
            print(f"differ       {path}: {_rrd_difference(a, b)}")
        else:
            print(f"differ       {path}")


if __name__ == "__main__":
    main()
