"""No Python traceback ever reaches a user: every command, with each of its options at its
smallest value (a number at its config's lower bound, or 0; a flag set; a word its first
choice), on a tiny workspace, either runs (exit 0) or says what is wrong in one line (exit 2).

The options are walked from the commands themselves, so a new option is covered the day it is
added. Slow (every command runs for real, about 120 runs): CI runs it with the slow tests."""

from __future__ import annotations

import dataclasses
import itertools
import types
import typing
from pathlib import Path

import pytest
import typer

from paintlabel.cli import app
from paintlabel.config import flag_of
from paintlabel.label.authors import ExportDatasetConfig, export_dataset
from tests.helpers import run_cli

pytestmark = pytest.mark.slow
NEVER = {("view", "--serve")}  # serves until Ctrl-C: nothing to return from
_names = itertools.count()


def _bounds(cls, found=None) -> dict[str, tuple[dataclasses.Field, type]]:
    """flag -> (field, type) for every field of a config and of its nested configs."""
    found = {} if found is None else found
    hints = typing.get_type_hints(cls)
    for field in dataclasses.fields(cls):
        hint = hints[field.name]
        if dataclasses.is_dataclass(hint):
            _bounds(hint, found)
        else:
            found[flag_of(field)] = (field, hint)
    return found


def _config_of(command: str):
    from paintlabel.stages import BY_NAME
    from paintlabel.view.stage import ViewConfig

    if command == "view":
        return ViewConfig
    return BY_NAME[command].config() if command in BY_NAME else None


def smallest(command: str, param, fields) -> list[str]:
    """The option's arguments at its smallest value."""
    flag = next(opt for opt in param.opts if opt.startswith("--"))
    if param.is_flag:
        return [flag]
    words = getattr(param.type_descriptor, "choices", None) if hasattr(
        param, "type_descriptor") else None
    if words:
        return [flag, str(sorted(words)[0])]
    field, hint = fields.get(flag, (None, None))
    default = param.default
    arms = typing.get_args(hint) if typing.get_origin(hint) in (typing.Union,
                                                                types.UnionType) else (hint,)
    numeric = (any(arm in (int, float) for arm in arms)
               or isinstance(default, (int, float)) and not isinstance(default, bool))
    if numeric:
        meta = field.metadata if field is not None else {}
        low = meta.get("ge", meta.get("gt"))
        return [flag, str(low if low is not None else 0)]
    return [flag, SPECIAL.get((command, flag), SPECIAL.get(("*", flag), "x"))]


SPECIAL = {("*", "--paint"): "sim", ("*", "--name"): "n", ("*", "--method"): "ours",
           ("*", "--methods"): "ours", ("*", "--segmenter"): "oracle",
           ("*", "--cloth-color"): "#ffffff", ("*", "--crop"): "none", ("*", "--at"): "1",
           ("*", "--split"): "test", ("run", "--until"): "simulate",
           ("run", "--force"): "simulate", ("run", "--set"): "simulate.seconds=0.4",
           ("view", "--split"): "test"}


@pytest.fixture(scope="module")
def workspace(tiny_dataset, tiny_run, tmp_path_factory):
    root = tiny_dataset.parent
    pipeline = tmp_path_factory.mktemp("pipe") / "tiny.toml"
    pipeline.write_text(f'workspace = "{pipeline.parent / "ws"}"\n[simulate]\nseconds = 0.4\n'
                        'fps = 5\n')
    authors = tmp_path_factory.mktemp("authors") / "tiny"
    export_dataset(ExportDatasetConfig(dataset=tiny_dataset, out=authors))
    return {"recording": root / "recordings" / "tiny.mkv", "frames": root / "frames" / "tiny",
            "labels": tiny_dataset, "run": tiny_run[0], "pipeline": pipeline,
            "authors": authors}


def base(command: str, ws: dict, tmp: Path) -> list:
    """A cheap, valid invocation of ``command`` on the tiny workspace, and the paths an
    option of that name replaces."""
    out = tmp / f"out-{next(_names)}"
    tiny_train = ["--epochs", "1", "--max-batches", "1", "--batch-size", "4", "--width", "4",
                  "--depth", "2", "--crop", "none", "--stride", "4", "--loader-workers", "0"]
    return {
        "simulate": ["--seconds", "0.4", "--out", out.with_suffix(".mkv")],
        "extract": [ws["recording"], "--out", out],
        "label": [ws["frames"], "--out", out, "--paint", "sim", "--block-seconds", "0.1",
                  "--guard-seconds", "0"],
        "train": [ws["labels"], "--out", out, *tiny_train],
        "predict": [ws["frames"], "--out", out],
        "grasp": [ws["labels"], "--out", out.with_suffix(".png")],
        "eval-grasp": ["--segmenter", "oracle", "--methods", "canny-depth", "--trials", "1",
                       "--attempts", "1", "--vertices", "5", "--out", out],
        "export": [ws["run"]],
        "import authors": [ws["authors"], "--out", out],
        "export-dataset": [ws["labels"], "--out", out],
        "run": [ws["pipeline"], "--dry-run"],
        "view": [ws["frames"], "--save", out.with_suffix(".rrd")],
    }[command]


def with_option(args: list, option: list[str]) -> list:
    """``args`` with ``option`` set (replacing the base's value of the same flag)."""
    args = [str(a) for a in args]
    flag = option[0]
    if flag in args:
        at = args.index(flag)
        takes_value = at + 1 < len(args) and not args[at + 1].startswith("--")
        del args[at:at + (2 if takes_value else 1)]
    return [*args, *option]


def commands():
    """Every command by the words that run it: a group's (``import``) as ``import authors``."""
    group = typer.main.get_command(app)
    for name, command in group.commands.items():
        if isinstance(command, typer.core.TyperGroup):
            for sub, subcommand in command.commands.items():
                yield f"{name} {sub}", subcommand
        else:
            yield name, command


def cases():
    for name, command in commands():
        config = _config_of(name)
        fields = _bounds(config) if config is not None else {}
        yield pytest.param(name, None, id=f"{name}")
        for param in command.params:
            if param.param_type_name != "option" or param.name == "help":
                continue
            if (name, param.opts[0]) in NEVER:
                continue
            if param.name == "config_file":
                yield pytest.param(name, "--config", id=f"{name}--config")
                continue
            option = smallest(name, param, fields)
            yield pytest.param(name, option, id=f"{name}{' '.join(option)}")
            for secondary in param.secondary_opts:
                yield pytest.param(name, [secondary], id=f"{name}{secondary}")


@pytest.mark.parametrize("command, option", list(cases()))
def test_no_option_at_its_smallest_value_gives_a_traceback(command, option, workspace,
                                                           tmp_path):
    args = base(command, workspace, tmp_path)
    if option == "--config":
        settings = tmp_path / "empty.toml"
        settings.write_text("")
        option = ["--config", str(settings)]
    if option is not None:
        args = with_option(args, option)
    result = run_cli(*command.split(), *args, cwd=tmp_path,
                     env={"DISPLAY": "", "WAYLAND_DISPLAY": ""})
    assert "Traceback" not in result.stderr, result.stderr[-3000:]
    assert result.returncode in (0, 2), (result.returncode, result.stderr[-2000:])
    if result.returncode == 2:
        last = result.stderr.strip().splitlines()[-1]
        assert last.startswith("paintlabel: error: "), result.stderr[-2000:]
