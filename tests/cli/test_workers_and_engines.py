"""``--workers`` on every command that has it refuses 0 (and a negative count) in one line
before anything is written, typed or in a ``--config`` file; ``eval-grasp --engine ray``
where Ray is not installed is one line too (tests/label/test_label_without_ray.py: label's)."""

from __future__ import annotations

import pytest

from paintlabel.extract import ExtractConfig, extract
from tests.helpers import assert_clean_error, blocked_import_env, run_cli, run_cli_here


@pytest.fixture
def inputs(make_recording, tmp_path):
    """Each command's real input: a recording, and its frames for label."""
    recording = make_recording("rec", captures=3)
    frames = tmp_path / "ws" / "frames"
    extract(ExtractConfig(recording=recording, out=frames / "rec", progress=False))
    return recording, frames


def _commands(inputs, out):
    recording, frames = inputs
    return {
        "simulate": ["simulate", "--seconds", "0.4", "--out", out / "sim.mkv"],
        "extract": ["extract", recording, "--out", out / "frames"],
        "label": ["label", frames, "--out", out / "labels"],
        "eval-grasp": ["eval-grasp", "--segmenter", "oracle", "--trials", "1", "--attempts",
                       "1", "--methods", "canny-depth", "--out", out / "eval"],
    }


def test_every_workers_option_refuses_zero_and_writes_nothing(inputs, tmp_path, capsys):
    out = tmp_path / "out"
    commands = _commands(inputs, out)
    # every command with --workers is here: a new one must be added
    from paintlabel.cli import app

    with_workers = {(c.name or c.callback.__name__.removesuffix("_command").replace("_", "-"))
                    for c in app.registered_commands
                    if "workers" in c.callback.__code__.co_varnames}
    assert with_workers == set(commands)
    for name, args in commands.items():
        for count in ("0", "-2"):
            result = run_cli_here(capsys, *args, "--workers", count)
            assert_clean_error(result, f"--workers must be at least 1 (got {count})")
        settings = tmp_path / f"{name}.toml"
        settings.write_text("workers = 0\n")
        result = run_cli_here(capsys, *args, "--config", settings)
        assert_clean_error(result, "key 'workers': must be at least 1 (got 0)", str(settings))
        assert not out.exists(), name
    # and through a real subprocess, as a user types it
    assert_clean_error(run_cli(*commands["label"], "--workers", "0"),
                       "--workers must be at least 1 (got 0)")
    assert not out.exists()


def test_eval_grasp_engine_ray_without_ray_is_one_line_and_writes_nothing(tmp_path):
    env = blocked_import_env(tmp_path / "no-ray", "ray")
    out = tmp_path / "eval"
    result = run_cli("eval-grasp", "--engine", "ray", "--segmenter", "oracle", "--trials", "1",
                     "--attempts", "1", "--methods", "canny-depth", "--out", out, env=env)
    assert_clean_error(result, "--engine ray needs Ray: pip install 'paintlabel[ray]'")
    assert not out.exists()
