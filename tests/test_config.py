"""The one config loader (paintlabel.config): every stage's dataclass from a TOML/JSON table,
with unknown keys, wrong types and out-of-range values refused naming the file and the key."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from paintlabel.config import from_table, load_config, override, read_config_file, to_table
from paintlabel.errors import PaintlabelError
from paintlabel.extract.config import ExtractConfig
from paintlabel.grasp.config import GraspConfig
from paintlabel.label.config import LabelConfig
from paintlabel.predict.config import PredictConfig
from paintlabel.simulate.config import SimulateConfig
from paintlabel.train.config import ExportConfig, TrainConfig, preset_config

EVERY_STAGE = (SimulateConfig, ExtractConfig, LabelConfig, GraspConfig, TrainConfig,
               PredictConfig, ExportConfig)


def write(tmp_path: Path, text: str, name: str = "settings.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize("cls", EVERY_STAGE, ids=lambda c: c.__name__)
def test_every_stage_config_round_trips_through_a_table(cls, tmp_path):
    config = cls()
    table = to_table(config)
    json.dumps(table)  # JSON-ready
    assert from_table(cls, table) == config
    path = write(tmp_path, json.dumps(table), "settings.json")
    assert load_config(cls, path) == config


def test_a_toml_file_sets_nested_and_typed_values(tmp_path):
    path = write(tmp_path, """
frames = ["datasets/a/frames", "datasets/b/frames"]
engine = "ray"
workers = 2
[split]
block_seconds = 4
seed = 7
""")
    config = load_config(LabelConfig, path)
    assert config.frames == [Path("datasets/a/frames"), Path("datasets/b/frames")]
    assert config.engine == "ray" and config.workers == 2
    assert config.split.block_seconds == 4.0 and isinstance(config.split.block_seconds, float)
    assert config.split.seed == 7 and config.split.guard_seconds == 0.5  # the rest kept


def test_a_file_refines_a_base_without_losing_its_other_values(tmp_path):
    path = write(tmp_path, "epochs = 3\n[network]\nbase_channels = 8\n")
    config = load_config(TrainConfig, path, preset_config("paper"))
    assert config.epochs == 3 and config.network.base_channels == 8
    assert config.network.padding == "valid" and config.learning_rate == 1e-5  # the preset's
    assert config.preprocess.crop == (45, 65, 486, 510)


@pytest.mark.parametrize(("cls", "text", "fragments"), [
    (TrainConfig, "epoch = 3\n", ["key 'epoch'", "unknown", "epochs"]),
    (TrainConfig, "[network]\nwidth = 3\n", ["key 'network.width'", "unknown"]),
    (TrainConfig, "epochs = '3'\n", ["key 'epochs'", "must be an integer", "'3'"]),
    (TrainConfig, "epochs = 2.5\n", ["key 'epochs'", "must be an integer"]),
    (TrainConfig, "augment = 1\n", ["key 'augment'", "true or false"]),
    (TrainConfig, "epochs = 0\n", ["key 'epochs'", "at least 1", "got 0"]),
    (TrainConfig, "learning_rate = -1\n", ["key 'learning_rate'", "greater than 0"]),
    (TrainConfig, "flip_probability = 1.5\n", ["key 'flip_probability'", "at most 1"]),
    (TrainConfig, "device = 'tpu'\n", ["key 'device'", "'cpu', 'cuda'", "'tpu'"]),
    (TrainConfig, "[network]\npadding = 'reflect'\n", ["key 'network.padding'", "'same'"]),
    (TrainConfig, "[preprocess]\ncrop = [1, 2, 3]\n", ["key 'preprocess.crop'", "4 values"]),
    (TrainConfig, "[preprocess]\ncrop = [1, 2, 3, 'x']\n", ["key 'preprocess.crop[3]'"]),
    (TrainConfig, "network = 3\n", ["key 'network'", "table"]),
    (LabelConfig, "engine = 'spark'\n", ["key 'engine'", "'local', 'ray'"]),
    (LabelConfig, "frames = 'a'\n", ["key 'frames'", "a list"]),
    (LabelConfig, "[split]\nguard_seconds = -1\n", ["key 'split.guard_seconds'", "at least 0"]),
    (LabelConfig, "workers = 0\n", ["key 'workers'", "at least 1"]),
    (SimulateConfig, "paint = 'red'\n", ["key 'paint'", "'paper', 'none'"]),
    (SimulateConfig, "seconds = 0\n", ["key 'seconds'", "greater than 0"]),
    (ExtractConfig, "every = 0\n", ["key 'every'", "at least 1"]),
    (ExtractConfig, "start_s = -2\n", ["key 'start_s'", "at least 0"]),
    (GraspConfig, "task = 'folds'\n", ["key 'task'", "'edges', 'corners'"]),
    (GraspConfig, "split = 'val'\n", ["key 'split'", "'validation'"]),
    (PredictConfig, "device = 3\n", ["key 'device'"]),
])
def test_a_bad_key_is_one_line_naming_file_and_key(cls, text, fragments, tmp_path):
    path = write(tmp_path, text)
    with pytest.raises(PaintlabelError) as error:
        load_config(cls, path)
    message = str(error.value)
    assert "\n" not in message and message.startswith(f"{path}: "), message
    for fragment in fragments:
        assert fragment in message, message


@pytest.mark.parametrize(("name", "text", "fragment"), [
    ("bad.toml", "epochs = = 3\n", "not valid TOML"),
    ("bad.json", "{epochs: 3}", "not valid JSON"),
    ("bad.json", "[1, 2]", "one table"),
    ("bad.yaml", "epochs: 3", ".toml or .json"),
])
def test_an_unreadable_file_is_one_line(name, text, fragment, tmp_path):
    path = write(tmp_path, text, name)
    with pytest.raises(PaintlabelError, match=fragment) as error:
        read_config_file(path)
    assert str(error.value).startswith(str(path))
    with pytest.raises(PaintlabelError, match="cannot read the config file"):
        read_config_file(tmp_path / "missing.toml")


def test_json_null_clears_an_optional_setting(tmp_path):
    path = write(tmp_path, json.dumps({"preprocess": {"crop": None}, "max_batches": None}),
                 "settings.json")
    config = load_config(TrainConfig, path)
    assert config.preprocess.crop is None and config.max_batches is None


def test_override_sets_typed_values_into_nested_configs():
    config = override(LabelConfig(), {"workers": 3, "split": {"seed": 9}})
    assert config.workers == 3 and config.split.seed == 9 and config.split.block_seconds == 5.0


def test_the_command_line_bounds_name_the_option():
    with pytest.raises(PaintlabelError, match=r"^--every must be at least 1 \(got 0\)$"):
        ExtractConfig(recording=Path("x.mkv"), every=0).validate()
    with pytest.raises(PaintlabelError, match=r"^--lr must be greater than 0"):
        TrainConfig(learning_rate=0).validate()
    with pytest.raises(PaintlabelError, match=r"^--width must be at least 1"):
        preset_config("authors", network=TrainConfig().network.__class__(0)).validate()


def _literal_fields(cls, prefix=""):
    """(dotted field, its words) of every Literal field of a config and its nested ones."""
    import dataclasses
    import typing

    hints = typing.get_type_hints(cls)
    for field in dataclasses.fields(cls):
        hint = hints[field.name]
        if dataclasses.is_dataclass(hint):
            yield from _literal_fields(hint, f"{prefix}{field.name}.")
        elif typing.get_origin(hint) is typing.Literal:
            yield f"{prefix}{field.name}", typing.get_args(hint)


def test_every_literal_word_is_checked_by_the_one_check_whoever_set_it():
    """A Literal field set in code (a Ray task, a user's loop) to a word it does not take is
    refused by ``validate`` through the loader's own check, naming the option."""
    import dataclasses

    from paintlabel.config import check_bounds
    from paintlabel.stages import STAGES

    checked = 0
    for stage in STAGES:
        for dotted, words in _literal_fields(stage.config()):
            config = stage.base_config({})
            *parents, last = dotted.split(".")
            if parents:
                inner = getattr(config, parents[0])
                config = dataclasses.replace(config, **{parents[0]: dataclasses.replace(
                    inner, **{last: "nonsense"})})
            else:
                config = dataclasses.replace(config, **{last: "nonsense"})
            with pytest.raises(PaintlabelError, match=rf"must be one of {', '.join(words)}"):
                check_bounds(config)
            checked += 1
    assert checked >= 10
