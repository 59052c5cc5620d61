"""The ``paintlabel`` command line: one sub-command per stage.

Each command is a thin wrapper: it builds the stage's config dataclass, runs the stage and
prints its one-line summary. A :class:`~paintlabel.errors.PaintlabelError` becomes one line
on stderr and exit code 2, never a traceback.
"""

from __future__ import annotations

import sys

import typer

from paintlabel import __version__
from paintlabel.errors import PaintlabelError

app = typer.Typer(
    name="paintlabel",
    help="Painted-cloth RGB-D recordings -> labeled cloth-region datasets -> grasps.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"paintlabel {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                 help="Show the version and exit."),
) -> None:
    """paintlabel: turn RGB-D video of a painted cloth into a labeled dataset."""


def _register() -> None:
    from paintlabel.cli import extract_cmd, grasp_cmd, label_cmd, simulate_cmd, train_cmd

    simulate_cmd.register(app)
    extract_cmd.register(app)
    label_cmd.register(app)
    grasp_cmd.register(app)
    train_cmd.register(app)


_register()


def main() -> None:
    # standalone mode: typer prints usage errors itself (exit 2); our own errors are caught
    # here so that bad input is one line, not a traceback
    try:
        app()
    except PaintlabelError as exc:
        print(f"paintlabel: error: {exc}", file=sys.stderr)
        sys.exit(2)
