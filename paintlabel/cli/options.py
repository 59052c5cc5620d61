"""What every command shares: ``--config FILE`` and the layering of settings.

A command's settings are built as defaults (or a preset) < the ``--config`` file < the options
typed on the command line (paintlabel.config). Typer passes every option's value, typed or
not; the click context says which ones the user actually typed, and only those override the
file.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, TypeVar

import typer

from paintlabel.config import load_config, override

T = TypeVar("T")

CONFIG_OPTION = typer.Option(None, "--config", help="Settings file (TOML or JSON) with this "
                                                    "command's keys; options typed here win.")


def typed_options(ctx: typer.Context, nested: Mapping[str, str] | None = None,
                  convert: Mapping[str, Callable[[Any], Any]] | None = None) -> dict:
    """The options the user typed (not those left at their defaults), keyed by config field;
    ``nested`` maps an option to ``"table.field"`` for settings in a nested config."""
    typed: dict[str, Any] = {}
    for name, value in ctx.params.items():
        source = ctx.get_parameter_source(name)
        if name == "config_file" or source is None or source.name not in ("COMMANDLINE",
                                                                            "ENVIRONMENT"):
            continue
        if convert and name in convert:
            value = convert[name](value)
        target = (nested or {}).get(name, name)
        if "." in target:
            table, key = target.split(".", 1)
            typed.setdefault(table, {})[key] = value
        else:
            typed[target] = value
    return typed


def layered(cls: type[T], ctx: typer.Context, config_file: Path | None, base: T | None = None,
            nested: Mapping[str, str] | None = None,
            convert: Mapping[str, Callable[[Any], Any]] | None = None) -> T:
    """``base`` (default ``cls()``) < ``config_file`` < the typed options; ``convert`` turns an
    option's text into its setting (e.g. ``--crop 1,2,3,4`` -> a tuple) before it is set."""
    config = base if base is not None else cls()
    if config_file is not None:
        config = load_config(cls, config_file, config)
    return override(config, typed_options(ctx, nested, convert))
