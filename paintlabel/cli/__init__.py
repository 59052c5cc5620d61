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
    """One command per stage of the registry (paintlabel/stages.py), then the commands that
    act on stages' outputs rather than being one (export, run, view), and those that move
    datasets between layouts (import, export-dataset)."""
    from paintlabel.cli.export_dataset_cmd import export_dataset_command
    from paintlabel.cli.import_cmd import import_app
    from paintlabel.cli.run_cmd import run_command
    from paintlabel.cli.train_cmd import export_command
    from paintlabel.cli.view_cmd import view_command
    from paintlabel.stages import STAGES

    for stage in STAGES:
        app.command(stage.name)(stage.command())
    app.command("export")(export_command)
    app.command("run")(run_command)
    app.command("view")(view_command)
    app.add_typer(import_app, name="import")
    app.command("export-dataset")(export_dataset_command)


_register()


def main() -> None:
    # typer runs without its own error printing, so that every error a user can cause — a
    # usage error (unknown option, a value of the wrong type, a word not in a Literal's
    # choices) or bad input found by a stage — is the same one line and exit code 2
    try:
        code = app(standalone_mode=False)
    except PaintlabelError as exc:
        _fail(str(exc))
    except typer.Abort:
        print("paintlabel: aborted", file=sys.stderr)
        sys.exit(130)
    except typer.TyperException as exc:  # click's usage errors
        message = exc.format_message() if hasattr(exc, "format_message") else str(exc)
        _fail(message.replace("Value error, ", "") + _usage_hint(exc))
    sys.exit(code if isinstance(code, int) else 0)


def _usage_hint(exc: Exception) -> str:
    context = getattr(exc, "ctx", None)
    path = getattr(context, "command_path", None) if context is not None else None
    return f" (see '{path} --help')" if path else ""


def _fail(message: str) -> None:
    print(f"paintlabel: error: {message}", file=sys.stderr)
    sys.exit(2)
