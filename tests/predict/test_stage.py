"""``paintlabel predict INPUT --model MODEL``: a model folder in a process that cannot import
torch, the shipped-model slot, and the old two-argument form."""

from __future__ import annotations

import json
import shutil

import numpy as np

from paintlabel.io.png import decode_png
from paintlabel.models import MODELS_ENV
from schemas.labels import MASK_CLASSES
from tests.helpers import assert_clean_error, run_cli

OUTPUTS = ("corner.png", "outer_edge.png", "inner_edge.png", "grasp.json", "overlay.png")


def outputs(target, name):
    for suffix in OUTPUTS:
        assert (target / f"{name}.{suffix}").is_file(), suffix
    return np.stack([decode_png((target / f"{name}.{c}.png").read_bytes())
                     for c in MASK_CLASSES]).astype(int)


def test_predict_on_a_model_folder_needs_no_torch(tiny_run, model_folder, depth_png,
                                                  tmp_path, no_torch):
    run, _ = tiny_run
    blocked = run_cli("predict", depth_png, "--model", model_folder, "--out", tmp_path / "ort",
                      env=no_torch)
    assert blocked.returncode == 0, blocked.stderr
    assert "(onnxruntime)" in blocked.stdout
    used = json.loads((tmp_path / "ort" / "predict.json").read_text())
    assert used["backend"] == "onnxruntime" and used["model"] == str(model_folder)
    assert used["thresholds_from"] == "onnx.json" and used["captures"] == 1
    with_torch = run_cli("predict", depth_png, "--model", run, "--out", tmp_path / "pt")
    assert with_torch.returncode == 0, with_torch.stderr
    assert json.loads((tmp_path / "pt" / "predict.json").read_text())["backend"] == "torch"
    name = depth_png.stem
    assert np.abs(outputs(tmp_path / "ort", name) - outputs(tmp_path / "pt", name)).max() <= 1
    # the control: the same environment refuses what does need torch, in one line
    bare = tmp_path / "bare"
    shutil.copytree(run, bare, ignore=shutil.ignore_patterns("model.onnx", "onnx.json"))
    assert_clean_error(run_cli("predict", depth_png, "--model", bare, "--out", tmp_path / "x",
                               env=no_torch), "needs PyTorch")


def test_without_model_predict_runs_the_shipped_default(model_folder, depth_png, tmp_path,
                                                        no_torch):
    shipped = tmp_path / "models"
    shutil.copytree(model_folder, shipped / "tiny")
    result = run_cli("predict", depth_png, "--out", tmp_path / "p",
                     env={**no_torch, MODELS_ENV: str(shipped)})
    assert result.returncode == 0, result.stderr
    used = json.loads((tmp_path / "p" / "predict.json").read_text())
    assert used["model"] == str(shipped / "tiny") and used["backend"] == "onnxruntime"
    outputs(tmp_path / "p", depth_png.stem)


def test_no_shipped_model_is_one_line_saying_how_to_pass_one(tmp_path):
    empty = tmp_path / "models"
    empty.mkdir()
    png = tmp_path / "one.png"
    png.write_bytes(b"")
    line = assert_clean_error(run_cli("predict", png, "--out", tmp_path / "p",
                                      env={MODELS_ENV: str(empty)}),
                              "no model is shipped with paintlabel", "--model")
    assert not (tmp_path / "p").exists(), line


def test_the_old_form_is_the_model_option(tiny_run, model_folder, depth_png, tmp_path):
    run, _ = tiny_run
    old = run_cli("predict", model_folder, depth_png, "--out", tmp_path / "old")
    assert old.returncode == 0, old.stderr
    new = run_cli("predict", depth_png, "-m", model_folder, "--out", tmp_path / "new")
    assert new.returncode == 0, new.stderr
    for target in ("old", "new"):
        assert json.loads((tmp_path / target / "predict.json").read_text())["model"] == str(
            model_folder)
    name = depth_png.stem
    assert np.array_equal(outputs(tmp_path / "old", name), outputs(tmp_path / "new", name))
    assert_clean_error(run_cli("predict", run, depth_png, "--model", run, "--out",
                               tmp_path / "both"), "two models given")


def test_the_model_can_come_from_the_config_file(model_folder, depth_png, tmp_path):
    # a shipped default that is another folder, so that a run ignoring the file's model
    # (and running the default) is told apart by predict.json's "model"
    shipped = tmp_path / "models"
    shutil.copytree(model_folder, shipped / "shipped-default")
    env = {MODELS_ENV: str(shipped)}
    settings = tmp_path / "predict.toml"
    settings.write_text(f"model = {str(model_folder)!r}\nsource = {str(depth_png)!r}\n"
                        f"out = {str(tmp_path / 'p')!r}\n")
    result = run_cli("predict", "--config", settings, env=env)
    assert result.returncode == 0, result.stderr
    used = json.loads((tmp_path / "p" / "predict.json").read_text())
    assert used["model"] == str(model_folder), used["model"]
    assert (tmp_path / "p" / f"{depth_png.stem}.grasp.json").is_file()
    # a typed INPUT beats the file's source; the file's model still holds
    other = tmp_path / "other.png"
    shutil.copy(depth_png, other)
    result = run_cli("predict", other, "--config", settings, "--out", tmp_path / "q", env=env)
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "q" / "other.grasp.json").is_file()
    used = json.loads((tmp_path / "q" / "predict.json").read_text())
    assert used["model"] == str(model_folder), used["model"]
    # and without the file's model line the shipped default runs: what the checks above
    # tell apart
    settings.write_text(f"source = {str(depth_png)!r}\nout = {str(tmp_path / 'd')!r}\n")
    result = run_cli("predict", "--config", settings, env=env)
    assert result.returncode == 0, result.stderr
    used = json.loads((tmp_path / "d" / "predict.json").read_text())
    assert used["model"] == str(shipped / "shipped-default"), used["model"]
