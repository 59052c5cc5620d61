"""``paintlabel.models``: the slot for models shipped in the package, and how the default
one is found (no model files of any use are needed: the layout is what is tested)."""

from __future__ import annotations

import tomllib

import pytest

from paintlabel.errors import PaintlabelError
from paintlabel.models import MODELS_ENV, default_model, models_dir, shipped_models
from tests.conftest import REPO


def fake_model(directory, name, files=("model.onnx", "onnx.json", "MODEL_CARD.md")):
    folder = directory / name
    folder.mkdir(parents=True)
    for file in files:
        (folder / file).write_text("")
    return folder


def test_the_package_holds_the_slot_and_ships_it_as_package_data():
    package = REPO / "paintlabel" / "models"
    assert (package / "README.md").is_file()
    readme = (package / "README.md").read_text()
    for name in ("<name>/", "model.onnx", "onnx.json", "MODEL_CARD.md", "DEFAULT"):
        assert name in readme, name
    data = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]
    patterns = data["package-data"]["paintlabel.models"]
    for pattern in ("README.md", "DEFAULT", "*/model.onnx", "*/onnx.json", "*/MODEL_CARD.md"):
        assert pattern in patterns, pattern
    # whatever this version ships, the default is a model folder or one clear line
    try:
        folder = default_model(package)
    except PaintlabelError as error:
        assert "\n" not in str(error) and "--model" in str(error)
    else:
        assert (folder / "model.onnx").is_file() and (folder / "onnx.json").is_file()


def test_the_environment_variable_points_at_another_folder(tmp_path, monkeypatch):
    monkeypatch.setenv(MODELS_ENV, str(tmp_path))
    assert models_dir() == tmp_path
    with pytest.raises(PaintlabelError, match=r"no model is shipped .*pass --model"):
        default_model()
    only = fake_model(tmp_path, "only")
    assert default_model() == only and shipped_models() == ["only"]
    monkeypatch.delenv(MODELS_ENV)
    assert models_dir() == REPO / "paintlabel" / "models"


def test_the_default_is_the_only_model_or_the_one_named_in_default(tmp_path):
    fake_model(tmp_path, "incomplete", files=("model.onnx",))  # no onnx.json: not a model
    with pytest.raises(PaintlabelError, match="no model is shipped"):
        default_model(tmp_path)
    a, b = fake_model(tmp_path, "a"), fake_model(tmp_path, "b")
    assert shipped_models(tmp_path) == ["a", "b"]
    with pytest.raises(PaintlabelError, match=r"several models are shipped \(a, b\)"):
        default_model(tmp_path)
    (tmp_path / "DEFAULT").write_text("b\n")
    assert default_model(tmp_path) == b != a
    (tmp_path / "DEFAULT").write_text("incomplete\n")
    with pytest.raises(PaintlabelError, match="DEFAULT names model 'incomplete'"):
        default_model(tmp_path)
