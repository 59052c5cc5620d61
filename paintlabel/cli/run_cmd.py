"""``paintlabel run PIPELINE.toml``."""

from __future__ import annotations

import tomllib
from pathlib import Path

import typer

from paintlabel.errors import PaintlabelError


def parse_sets(items: list[str]) -> dict[str, dict]:
    """``["label.split.seed=7", "extract.recording=a.mkv"]`` -> per stage, its keys (values
    read as TOML — numbers, booleans, quoted strings, lists — or else as plain text; an
    empty value removes the key from the file's table)."""
    from paintlabel.pipeline.spec import UNSET

    overrides: dict[str, dict] = {}
    for item in items:
        key, sep, text = item.partition("=")
        stage, dot, name = key.strip().partition(".")
        if not sep or not dot or not name:
            raise PaintlabelError(f"--set {item!r} is not STAGE.KEY=VALUE")
        try:
            value = tomllib.loads(f"v = {text}")["v"] if text.strip() else UNSET
        except tomllib.TOMLDecodeError:
            value = text
        table = overrides.setdefault(stage, {})
        *parents, last = name.split(".")
        for parent in parents:  # label.split.seed=7 -> {"split": {"seed": 7}}
            table = table.setdefault(parent, {})
        table[last] = value
    return overrides


def run_command(
    pipeline: Path = typer.Argument(..., help="A pipeline file (pipelines/NAME.toml)."),
    until: str | None = typer.Option(None, help="Stop after this stage."),
    force: list[str] = typer.Option([], help="Run this stage even if it is up to date "
                                             "(repeatable)."),
    dry_run: bool = typer.Option(False, "--dry-run", help="Print the plan; run nothing."),
    set_: list[str] = typer.Option([], "--set", help="STAGE.KEY=VALUE over the file's table "
                                                     "(repeatable)."),
) -> None:
    """Run a staged pipeline: each stage only when its inputs, settings or paintlabel changed;
    safe to kill and run again."""
    from paintlabel.pipeline.runner import check_pipeline_file, run_pipeline
    from paintlabel.pipeline.spec import load_pipeline

    check_pipeline_file(pipeline)
    loaded = load_pipeline(pipeline, parse_sets(set_))
    summary = run_pipeline(loaded, until=until, force=tuple(force), dry_run=dry_run,
                           echo=typer.echo)
    for table in summary.tables:
        typer.echo("")
        typer.echo(table.rstrip())
    if not dry_run:
        typer.echo(summary.line())
