"""``--config FILE`` on every command: the file's settings, refined by the options typed on
the command line (defaults never override the file), and bad keys as one clean line."""

from __future__ import annotations

import json

import pyarrow.parquet as pq
import pytest

from tests.helpers import assert_clean_error, run_cli

COMMANDS = ("simulate", "extract", "label", "grasp", "train", "predict", "export")


@pytest.mark.parametrize("command", COMMANDS)
def test_every_command_refuses_an_unknown_key_naming_file_and_key(command, tmp_path):
    settings = tmp_path / "settings.toml"
    settings.write_text("bogus_setting = 3\n")
    result = run_cli(command, "--config", settings)
    line = assert_clean_error(result, str(settings), "unknown key 'bogus_setting'")
    assert result.returncode == 2, line


@pytest.mark.parametrize(("command", "text", "key"), [
    ("simulate", "fps = 'fast'\n", "fps"),
    ("extract", "every = 0\n", "every"),
    ("label", "[split]\nseed = 1.5\n", "split.seed"),
    ("grasp", "task = 'folds'\n", "task"),
    ("train", "[network]\ndepth = 9\n", "network.depth"),
    ("predict", "device = 'tpu'\n", "device"),
])
def test_every_command_refuses_a_bad_value_naming_file_and_key(command, text, key, tmp_path):
    settings = tmp_path / "settings.toml"
    settings.write_text(text)
    result = run_cli(command, "--config", settings)
    assert_clean_error(result, str(settings), f"key {key!r}")
    assert result.returncode == 2


def test_extract_takes_its_recording_from_the_file_and_typed_options_win(make_recording,
                                                                         tmp_path):
    recording = make_recording("rec", captures=12)
    settings = tmp_path / "extract.json"
    settings.write_text(json.dumps({"recording": str(recording), "every": 2, "name": "fromfile",
                                    "out": str(tmp_path / "a")}))
    result = run_cli("extract", "--config", settings)
    assert result.returncode == 0, result.stderr
    assert pq.read_table(tmp_path / "a").num_rows == 6  # every 2 of 12
    assert set(pq.read_table(tmp_path / "a").column("recording").to_pylist()) == {"fromfile"}
    # a typed option beats the file; options left at their defaults do not
    result = run_cli("extract", "--config", settings, "--every", "3", "--out", tmp_path / "b")
    assert result.returncode == 0, result.stderr
    table = pq.read_table(tmp_path / "b")
    assert table.num_rows == 4 and set(table.column("recording").to_pylist()) == {"fromfile"}
    # the argument given on the command line beats the file's
    other = make_recording("other", captures=4)
    result = run_cli("extract", other, "--config", settings, "--out", tmp_path / "c")
    assert result.returncode == 0, result.stderr
    assert pq.read_table(tmp_path / "c").num_rows == 2  # every 2 of 4


def test_a_command_without_its_input_says_where_to_give_it(tmp_path):
    assert_clean_error(run_cli("extract"), "no recording given")
    assert_clean_error(run_cli("export"), "no run given")
    assert_clean_error(run_cli("predict"), "no source given", "INPUT argument")


def test_an_options_name_as_a_key_is_refused_with_the_key_it_meant(tmp_path):
    settings = tmp_path / "eval.toml"
    settings.write_text("cloth_size = 0.3\n")
    result = run_cli("eval-grasp", "--config", settings)
    assert_clean_error(result, "unknown key 'cloth_size': the key of --cloth-size is "
                               "'cloth_size_m'")


def test_docs_configuration_names_the_config_of_every_command_that_takes_one():
    import typer

    from paintlabel.cli import app
    from tests.conftest import REPO

    table = (REPO / "docs" / "configuration.md").read_text()
    group = typer.main.get_command(app)
    for name, command in group.commands.items():
        if any("--config" in param.opts for param in command.params):
            assert f"| `{name}` |" in table or f"`{name}`:" in table, name
