"""The settings in a pipeline stage's fingerprint (``kinds.settings_of``, compared by the runner
to decide whether a stage re-runs): changing any setting that decides a stage's outputs changes
it — every field of every stage kind's config, nested configs' fields too — and changing one of
those docs/pipelines.md says only decide how a stage runs does not.

The volatile names are read from the docs, not from ``config.RUN_ONLY`` (which ``settings_of``
leaves out): a setting wrongly added there (``label.paint``, say) would otherwise be skipped
here as well, and a changed paint would re-run nothing without a test noticing."""

from __future__ import annotations

import dataclasses
import re
import types
import typing
from pathlib import Path
from typing import Literal, get_args, get_origin

import pytest

from paintlabel.pipeline.kinds import KINDS, settings_of
from tests.conftest import REPO


def documented_volatile() -> set[str]:
    text = (REPO / "docs" / "pipelines.md").read_text()
    match = re.search(r"Settings that only\s+say how a stage runs\s+\(([^;]*);", text)
    assert match, "docs/pipelines.md no longer lists the settings that do not count"
    names = set(re.findall(r"`(\w+)`", match.group(1)))
    assert names, match.group(0)
    return names


def example(hint):
    """Some value of type ``hint`` (for an optional field that is None)."""
    origin, args = get_origin(hint), get_args(hint)
    if origin is Literal:
        return args[0]
    if origin is tuple:
        return tuple(example(arg) for arg in args if arg is not Ellipsis)
    if origin is list:
        return [example(args[0])]
    if origin in (typing.Union, types.UnionType):
        return example(next(arg for arg in args if arg is not type(None)))
    values = {bool: True, int: 1, float: 1.0, str: "x", Path: Path("x")}
    if hint in values:
        return values[hint]
    raise AssertionError(f"no example value of {hint!r}: teach this test the type")


def changed(value, hint):
    """Another value of the field's type than ``value``."""
    origin, args = get_origin(hint), get_args(hint)
    if origin in (typing.Union, types.UnionType):
        arms = [arm for arm in args if arm is not type(None)]
        if len(arms) < len(args):  # optional: None <-> a value
            return example(arms[0]) if value is None else None
        (arm,) = [arm for arm in arms if isinstance(value, get_origin(arm) or arm)]
        return changed(value, arm)
    if origin is Literal:
        others = [word for word in args if word != value]
        assert others, f"{hint!r} allows only {value!r}"
        return others[0]
    if origin is tuple:
        return (changed(value[0], args[0]), *value[1:]) if value else (example(args[0]),)
    if origin is list:
        return [*value, example(args[0])]
    if hint is bool:
        return not value
    if hint is int:
        return value + 1
    if hint is float:
        return value * 1.5 + 1
    if hint is str:
        return value + "x"
    if hint is Path:
        return Path(value) / "x"
    raise AssertionError(f"no changed value for {hint!r}: teach this test the type")


def variants(config, path=()):
    """(field path, ``config`` with that one field changed) for every field, nested
    dataclasses' fields one by one."""
    hints = typing.get_type_hints(type(config))
    for field in dataclasses.fields(config):
        value = getattr(config, field.name)
        where = (*path, field.name)
        if dataclasses.is_dataclass(value):
            for inner_path, inner in variants(value, where):
                yield inner_path, dataclasses.replace(config, **{field.name: inner})
        else:
            new = changed(value, hints[field.name])
            assert new != value, where
            yield where, dataclasses.replace(config, **{field.name: new})


@pytest.mark.parametrize("name", sorted(KINDS))
def test_each_output_setting_changes_the_digest_and_no_volatile_one_does(name):
    volatile = documented_volatile()
    config = KINDS[name].base_config({})  # a table with no keys (train: its preset)
    before = settings_of(config)
    seen = []
    for path, other in variants(config):
        after = settings_of(other)
        where = f"{name}: {'.'.join(path)}"
        if len(path) == 1 and path[0] in volatile:  # settings_of drops top-level names only
            assert after == before, f"{where} only says how the stage runs, but re-runs it"
        else:
            assert after != before, f"{where} decides the outputs, but changing it re-runs " \
                                    "nothing"
        seen.append(path)
    assert len(seen) >= 5, seen  # the walk found the config's fields


def test_every_documented_volatile_setting_is_a_setting():
    """The docs' list is no stale one: each name is a field of some stage kind's config."""
    fields = {field.name for kind in KINDS.values()
              for field in dataclasses.fields(kind.config())}
    assert documented_volatile() <= fields, documented_volatile() - fields
