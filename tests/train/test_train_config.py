"""``paintlabel train --config``: preset < file < options typed on the command line, as a new
user would try it (defaults of untyped options never override the file; the file never
overrides what the user typed)."""

from __future__ import annotations

import json

from tests.helpers import run_cli


def test_the_file_refines_the_preset_and_typed_options_win(tiny_dataset, tmp_path):
    settings = tmp_path / "train.toml"
    settings.write_text("""
epochs = 1
seed = 7
max_batches = 1
loader_workers = 0
batch_size = 4
rrd_captures = 1
progress = false
[network]
base_channels = 4
depth = 2
[preprocess]
stride = 4
""")
    out = tmp_path / "run"
    result = run_cli("train", tiny_dataset, "--config", settings, "--epochs", "2",
                     "--crop", "none", "--out", out)
    assert result.returncode == 0, result.stderr
    config = json.loads((out / "config.json").read_text())["config"]
    # from the file, although the command line has defaults for them (0, none, 2)
    assert config["seed"] == 7 and config["max_batches"] == 1 and config["loader_workers"] == 0
    assert config["network"] == {"base_channels": 4, "depth": 2, "padding": "same",
                                 "upsampling": "transposed"}
    # typed on the command line: wins over the file
    assert config["epochs"] == 2 and config["preprocess"] == {"crop": None, "stride": 4,
                                                              "normalize": "height"}
    # from the default preset (cpu), which neither changed
    assert config["learning_rate"] == 3e-3 and config["lr_schedule"] == "onecycle"
    history = json.loads((out / "metrics.json").read_text())["history"]
    assert [h["epoch"] for h in history] == [1, 2]


def test_a_preset_named_in_the_file_gives_the_defaults(tiny_dataset, tmp_path):
    settings = tmp_path / "train.json"
    settings.write_text(json.dumps({"preset": "paper", "epochs": 0}))
    result = run_cli("train", tiny_dataset, "--config", settings)
    assert result.returncode == 2 and "key 'epochs': must be at least 1" in result.stderr
