"""``paintlabel train`` options as a user types them: ``--preset paper`` with ``--config``
(the resolved config, read back from the run's config.json), and the options that must be
refused in one line before anything is written: a bad ``--crop``, ``--epochs 0``, and
``--resume`` with another network or preprocessing."""

from __future__ import annotations

import json
import shutil

from tests.helpers import assert_clean_error, run_cli, run_cli_here

# the tiny run's network and preprocessing (tests/tiny_training.py tiny_config) as options
TINY = ("--width", "4", "--depth", "2", "--crop", "none", "--stride", "4")


def test_typed_preset_paper_gives_the_defaults_that_the_file_refines(tiny_dataset, tmp_path):
    settings = tmp_path / "train.toml"
    # the file names another preset: the typed --preset wins, the file's keys still refine it
    settings.write_text("""
preset = "authors"
learning_rate = 2e-5
max_batches = 1
loader_workers = 0
batch_size = 4
rrd_captures = 1
progress = false
[network]
base_channels = 4
depth = 2
""")
    out = tmp_path / "paper"
    result = run_cli("train", tiny_dataset, "--preset", "paper", "--config", settings,
                     "--epochs", "1", "--crop", "none", "--stride", "4", "--upsampling",
                     "nearest", "--out", out)
    assert result.returncode == 0, result.stderr
    config = json.loads((out / "config.json").read_text())["config"]
    assert config["preset"] == "paper"
    # from the paper preset: unpadded convolutions (kept although the file sets the
    # network's other keys; the up-steps typed), min-max input, StepLR, the BCE alone, no
    # forced bf16
    assert config["network"] == {"base_channels": 4, "depth": 2, "padding": "valid",
                                 "upsampling": "nearest"}
    assert config["preprocess"] == {"crop": None, "stride": 4, "normalize": "minmax"}
    assert (config["lr_schedule"], config["lr_step_epochs"], config["lr_gamma"]) == (
        "step", 30, 0.5)
    assert config["dice_weight"] == 0.0 and config["precision"] == "auto"
    # from the file, then from what was typed
    assert config["learning_rate"] == 2e-5 and config["max_batches"] == 1
    assert config["epochs"] == 1
    history = json.loads((out / "metrics.json").read_text())["history"]
    assert [h["epoch"] for h in history] == [1]


def test_refused_options_are_one_line_and_write_nothing(tiny_dataset, tmp_path, capsys):
    """Each is refused before the run folder exists. ``--epochs 0`` is an error, not a run
    without training: such a run would have no weights to choose, evaluate or export."""
    out = tmp_path / "never"
    # one through a real subprocess; the rest in this process (each subprocess imports torch)
    assert_clean_error(run_cli("train", tiny_dataset, "--epochs", "0", "--out", out),
                       "--epochs must be at least 1 (got 0)")
    cases = [
        (["--crop", "1,2,3"], "--crop must be TOP,LEFT,HEIGHT,WIDTH or none (got '1,2,3')"),
        (["--crop", "a,b,c,d"], "--crop must be TOP,LEFT,HEIGHT,WIDTH or none"),
        (["--crop", "0,0,8,8"], "a size of at least 16 pixels (got (0, 0, 8, 8))"),
        (["--crop=-1,0,100,100"], "a size of at least 16 pixels"),
        (["--epochs", "0"], "--epochs must be at least 1 (got 0)"),
        (["--preset", "huge"], "'huge' is not one of 'cpu', 'authors', 'paper'"),
    ]
    for options, message in cases:
        result = run_cli_here(capsys, "train", tiny_dataset, *options, "--out", out)
        assert_clean_error(result, message)
        assert not out.exists(), options


def test_a_crop_larger_than_the_images_is_one_line_and_writes_nothing(tiny_dataset, tmp_path):
    out = tmp_path / "never"
    # the tiny dataset's depth is NFOV_2X2BINNED, 320 x 288
    result = run_cli("train", tiny_dataset, *TINY[:4], "--crop", "0,0,300,320", "--out", out,
                     "--epochs", "1", "--max-batches", "1", "--loader-workers", "1")
    assert_clean_error(result, "smaller than the network's crop")
    assert not out.exists()


def test_resume_with_another_network_or_preprocessing_is_refused(tiny_run, tiny_dataset, tmp_path):
    copy = tmp_path / "run"
    shutil.copytree(tiny_run[0], copy)  # the package's run is shared: try to resume a copy
    before = {p.name: p.read_bytes() for p in copy.iterdir()}
    wider = ["--width", "8", *TINY[2:]]
    result = run_cli("train", tiny_dataset, *wider, "--resume", "--out", copy, "--epochs", "3",
                     "--loader-workers", "0")
    assert_clean_error(result, "--resume with another network or preprocessing",
                       "network.base_channels 4 -> 8", str(copy))
    # the run folder is left as it was: nothing trained, nothing rewritten
    assert before == {p.name: p.read_bytes() for p in copy.iterdir()}
