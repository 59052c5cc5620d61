"""One loader for every stage's settings: a TOML/JSON table -> the stage's config dataclass.

Each stage has one typed dataclass (``SimulateConfig``, ``ExtractConfig``, ``LabelConfig``,
``GraspConfig``, ``TrainConfig``, ``PredictConfig``, ``ExportConfig``). Its field types say
what a value may be (``int``, ``float``, ``bool``, ``str``, ``Path``, a ``Literal`` of a few
words, ``X | None``, fixed-length tuples, lists, nested dataclasses as sub-tables) and
:func:`setting` adds bounds; this module checks a table against them, so a file's mistake is
one line naming the file and the key::

    paint.toml: key 'split.seed': must be an integer (got '7')

The command line and the pipeline runner layer settings the same way (docs/configuration.md):
the defaults (or a preset) < ``--config FILE`` < options typed on the command line. Options
left at their defaults never override the file.
"""

from __future__ import annotations

import dataclasses
import json
import math
import tomllib
import types
import typing
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Literal, TypeVar, get_args, get_origin, get_type_hints

from paintlabel.errors import PaintlabelError

T = TypeVar("T")
_MISSING = dataclasses.MISSING


def setting(default: Any = _MISSING, *, default_factory: Any = _MISSING,
            ge: float | None = None, gt: float | None = None, le: float | None = None,
            flag: str | None = None) -> Any:
    """A dataclass field with bounds (``ge`` >=, ``gt`` >, ``le`` <=) checked by the loader and
    by :func:`check_bounds`; ``flag`` is the command-line option that sets it, for messages
    (default ``--field-name``)."""
    metadata = {"ge": ge, "gt": gt, "le": le, "flag": flag}
    if default_factory is not _MISSING:
        return dataclasses.field(default_factory=default_factory, metadata=metadata)
    return dataclasses.field(default=default, metadata=metadata)


def flag_of(field: dataclasses.Field) -> str:
    return field.metadata.get("flag") or "--" + field.name.replace("_", "-")


def read_config_file(path: str | Path) -> dict:
    """The top-level table of a ``.toml`` or ``.json`` file; PaintlabelError naming the file."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".toml", ".json"):
        raise PaintlabelError("a config file must be .toml or .json", path)
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else "not UTF-8 text"
        raise PaintlabelError(f"cannot read the config file ({reason})", path) from None
    try:
        table = tomllib.loads(text) if suffix == ".toml" else json.loads(text)
    except ValueError as exc:
        raise PaintlabelError(f"not valid {suffix[1:].upper()} ({exc})", path) from None
    if not isinstance(table, dict):
        raise PaintlabelError("a config file must hold one table of settings", path)
    return table


def from_table(cls: type[T], table: Mapping, source: str | Path | None = None,
               base: T | None = None, prefix: str = "") -> T:
    """``base`` (default: the dataclass's defaults) with the table's keys set, each checked
    against its field's type and bounds. Unknown keys are refused."""
    if not isinstance(table, Mapping):
        raise PaintlabelError(f"key {prefix.rstrip('.') or '(top)'!r}: must be a table", source)
    fields = {field.name: field for field in dataclasses.fields(cls) if field.init}
    hints = get_type_hints(cls)
    values: dict[str, Any] = {}
    for key, raw in table.items():
        where = f"{prefix}{key}"
        if key not in fields:
            raise PaintlabelError(_unknown_key(key, where, fields), source)
        field = fields[key]
        current = getattr(base, key) if base is not None else None
        values[key] = _convert(raw, hints[key], where, source, current)
        _check_field(field, values[key], f"key {where!r}:", source)
    try:
        if base is None:
            return cls(**values)
        return dataclasses.replace(base, **values)
    except TypeError as exc:  # a required field the table does not give
        raise PaintlabelError(f"incomplete settings ({exc})", source) from None


def _unknown_key(key: str, where: str, fields: dict[str, dataclasses.Field]) -> str:
    """The unknown-key message; where the key is an option's name written with ``_`` (e.g.
    ``cloth_size`` for ``--cloth-size``, whose key is ``cloth_size_m``), it names the key."""
    flag = "--" + str(key).replace("_", "-")
    meant = [name for name, field in fields.items() if flag_of(field) == flag]
    if meant:
        return f"unknown key {where!r}: the key of {flag} is {meant[0]!r}"
    return f"unknown key {where!r} (known: {', '.join(sorted(fields))})"


def load_config(cls: type[T], path: str | Path, base: T | None = None) -> T:
    """``from_table`` of a whole file."""
    return from_table(cls, read_config_file(path), path, base)


def override(config: T, values: Mapping[str, Any]) -> T:
    """``config`` with already-typed values set (the command line's explicit options);
    nested dataclasses take a mapping of their own fields."""
    changes: dict[str, Any] = {}
    for key, value in values.items():
        current = getattr(config, key)
        if dataclasses.is_dataclass(current) and isinstance(value, Mapping):
            changes[key] = override(current, value)
        else:
            changes[key] = value
    return dataclasses.replace(config, **changes) if changes else config


def check_bounds(config: Any) -> None:
    """Every field of ``config`` (and of its nested configs) within its bounds, and every
    ``Literal`` field one of its words; the error names the command-line option
    (``--epochs must be at least 1 (got 0)``, ``--task must be one of edges, corners``).
    The one check of a config's settings: no stage writes its own ``if x not in (...)``."""
    hints = get_type_hints(type(config))
    for field in dataclasses.fields(config):
        value = getattr(config, field.name)
        if dataclasses.is_dataclass(value) and not isinstance(value, type):
            check_bounds(value)
            continue
        _check_words(hints.get(field.name), value, flag_of(field))
        _check_field(field, value, flag_of(field), None)


def _check_words(hint: Any, value: Any, name: str) -> None:
    """A ``Literal`` (or ``Literal | None``) field set in code, not through the loader."""
    arms = get_args(hint) if get_origin(hint) in (typing.Union, types.UnionType) else (hint,)
    if value is None and type(None) in arms:
        return
    words = [word for arm in arms if get_origin(arm) is Literal for word in get_args(arm)]
    if words and (value not in words or isinstance(value, bool)):
        raise PaintlabelError(f"{name} must be one of {', '.join(map(str, words))} "
                              f"(got {value!r})")


# settings that decide how a stage runs, not what it writes (a stage's outputs are
# byte-identical for any worker count or engine, tested per stage): the pipeline's
# fingerprint and eval-grasp's resume check leave them out
RUN_ONLY = ("workers", "engine", "progress", "overwrite", "resume", "rrd", "loader_workers")


def result_settings(config: Any, also: tuple[str, ...] = ()) -> dict:
    """The settings that decide a stage's results, as plain JSON-ready data: the config
    less :data:`RUN_ONLY` (and ``also``)."""
    table = to_table(config)
    for key in (*RUN_ONLY, *also):
        table.pop(key, None)
    return json.loads(json.dumps(table, sort_keys=True, default=str))


def to_table(config: Any) -> dict:
    """A config as a JSON/TOML-ready table (paths as strings, tuples as lists): what
    :func:`from_table` reads back to an equal config."""
    def plain(value):
        if dataclasses.is_dataclass(value) and not isinstance(value, type):
            return {f.name: plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
        if isinstance(value, Path):
            return str(value)
        if isinstance(value, (list, tuple)):
            return [plain(v) for v in value]
        if isinstance(value, dict):
            return {k: plain(v) for k, v in value.items()}
        return value

    return plain(config)


def _check_field(field: dataclasses.Field, value: Any, name: str, source) -> None:
    if not isinstance(value, (int, float)) or isinstance(value, bool):
        return
    ge, gt, le = (field.metadata.get(k) for k in ("ge", "gt", "le"))
    if ge is not None and value < ge:
        raise PaintlabelError(f"{name} must be at least {ge} (got {value})", source)
    if gt is not None and not value > gt:
        raise PaintlabelError(f"{name} must be greater than {gt} (got {value})", source)
    if le is not None and value > le:
        raise PaintlabelError(f"{name} must be at most {le} (got {value})", source)


_NAMES = {int: "an integer", float: "a number", bool: "true or false", str: "a string",
          Path: "a path (string)"}


def _convert(raw: Any, hint: Any, where: str, source, current: Any = None) -> Any:
    origin = get_origin(hint)
    if origin in (typing.Union, types.UnionType):
        arms = [arm for arm in get_args(hint) if arm is not type(None)]
        if raw is None and len(arms) < len(get_args(hint)):
            return None
        problems = []
        for arm in arms:
            try:
                return _convert(raw, arm, where, source, current)
            except PaintlabelError as exc:
                problems.append(exc)
        if len(problems) == 1:
            raise problems[0]
        expected = " or ".join(_describe(arm) for arm in arms)
        raise PaintlabelError(f"key {where!r}: must be {expected} (got {raw!r})", source)
    if origin is Literal:
        choices = get_args(hint)
        if raw not in choices or isinstance(raw, bool):
            listed = ", ".join(repr(c) for c in choices)
            raise PaintlabelError(f"key {where!r}: must be one of {listed} (got {raw!r})", source)
        return raw
    if dataclasses.is_dataclass(hint):
        return from_table(hint, raw, source, current, prefix=f"{where}.")
    if origin is tuple:
        args = get_args(hint)
        if not isinstance(raw, (list, tuple)):
            raise PaintlabelError(f"key {where!r}: must be a list (got {raw!r})", source)
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_convert(v, args[0], f"{where}[{i}]", source) for i, v in enumerate(raw))
        if len(raw) != len(args):
            raise PaintlabelError(f"key {where!r}: must be a list of {len(args)} values "
                                  f"(got {len(raw)})", source)
        return tuple(_convert(v, a, f"{where}[{i}]", source)
                     for i, (v, a) in enumerate(zip(raw, args, strict=True)))
    if origin is list:
        (arg,) = get_args(hint)
        if not isinstance(raw, (list, tuple)):
            raise PaintlabelError(f"key {where!r}: must be a list (got {raw!r})", source)
        return [_convert(v, arg, f"{where}[{i}]", source) for i, v in enumerate(raw)]
    if origin is dict or hint is dict:
        if not isinstance(raw, Mapping):
            raise PaintlabelError(f"key {where!r}: must be a table (got {raw!r})", source)
        return dict(raw)
    if hint is bool:
        if isinstance(raw, bool):
            return raw
    elif hint is int:
        if isinstance(raw, int) and not isinstance(raw, bool):
            return raw
    elif hint is float:
        if isinstance(raw, (int, float)) and not isinstance(raw, bool) and math.isfinite(raw):
            return float(raw)
    elif hint is str:
        if isinstance(raw, str):
            return raw
    elif hint is Path:
        if isinstance(raw, str) and raw:
            return Path(raw)
    elif hint is Any or hint is object:
        return raw
    else:  # a type the loader does not know is a bug in a config class, not user input
        raise TypeError(f"paintlabel.config cannot load a field of type {hint!r} ({where})")
    raise PaintlabelError(f"key {where!r}: must be {_describe(hint)} (got {raw!r})", source)


def _describe(hint: Any) -> str:
    origin = get_origin(hint)
    if origin is Literal:
        return "one of " + ", ".join(repr(c) for c in get_args(hint))
    if origin in (tuple, list):
        return "a list"
    if dataclasses.is_dataclass(hint):
        return "a table"
    return _NAMES.get(hint, getattr(hint, "__name__", str(hint)))


def require_ray(*parts: str):
    """Ray (the optional ``ray`` extra) and the parts of it an engine uses (``"ray.data"``),
    imported; else one line saying how to install it. Configs call it in ``validate`` so a
    missing Ray is found before any progress bar or output folder starts."""
    import importlib

    try:
        for name in ("ray", *parts):
            importlib.import_module(name)
    except ImportError:
        raise PaintlabelError("--engine ray needs Ray: pip install 'paintlabel[ray]'") from None
    return importlib.import_module("ray")
