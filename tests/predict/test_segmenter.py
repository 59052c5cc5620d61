"""``load_segmenter`` on a run folder (PyTorch) and on a model folder (ONNX Runtime): the
same maps and thresholds either way, and the ONNX path without torch."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys

import numpy as np
import pytest

from paintlabel.errors import PaintlabelError
from paintlabel.predict import load_segmenter, probability_maps, segment
from paintlabel.predict.model_folder import read_model_json
from paintlabel.predict.segmenter import probabilities
from paintlabel.predict.stage import depth_images
from schemas.labels import MASK_CLASSES
from tests.helpers import assert_clean_error, run_cli


def test_torch_and_onnx_runtime_give_the_same_maps_and_thresholds(tiny_run, model_folder,
                                                                  frames):
    run, _ = tiny_run
    by_torch = load_segmenter(run)  # auto: model.pt and torch importable
    on_run = load_segmenter(run, backend="onnxruntime")
    on_folder = load_segmenter(model_folder)  # auto: no model.pt
    assert (by_torch.backend, on_run.backend, on_folder.backend) == (
        "torch", "onnxruntime", "onnxruntime")
    chosen = json.loads((run / "thresholds.json").read_text())
    for segmenter in (by_torch, on_run, on_folder):
        assert segmenter.thresholds == {name: chosen[name] for name in MASK_CLASSES}
        assert segmenter.thresholds_chosen
        assert segmenter.preprocess == by_torch.config.preprocess
        assert tuple(segmenter.input_shape) == tuple(by_torch.input_shape)
    assert on_folder.config is None
    depths = list(depth_images(frames))[::6]
    for name, depth in depths:
        expected = probability_maps(by_torch, depth, name)
        p = probabilities(by_torch, depth, name)
        for segmenter in (on_run, on_folder):
            maps = probability_maps(segmenter, depth, name)
            assert maps.shape == expected.shape == (3, *depth.shape)
            assert np.abs(maps.astype(int) - expected).max() <= 1, name  # 1/255
            assert np.abs(probabilities(segmenter, depth, name) - p).max() < 1e-4
            ours, theirs = segment(segmenter, depth), segment(by_torch, depth)
            for a, b in ((ours.corner, theirs.corner), (ours.outer, theirs.outer),
                         (ours.inner, theirs.inner)):
                assert np.abs(a.astype(int) - b).max() <= 1, name
    assert len(depths) >= 5 and expected.max() > 0


def test_the_onnx_path_imports_no_torch(model_folder, tiny_run, frames, tmp_path):
    run, _ = tiny_run
    name, depth = next(depth_images(frames))
    np.save(tmp_path / "depth.npy", depth)
    script = f"""
import sys
sys.modules["torch"] = None  # import torch raises ImportError from here on
import numpy as np
from paintlabel.predict import load_segmenter, probability_maps
depth = np.load({str(tmp_path / "depth.npy")!r})
for i, folder in enumerate([{str(model_folder)!r}, {str(run)!r}]):
    segmenter = load_segmenter(folder)
    print(segmenter.backend)
    np.save({str(tmp_path)!r} + f"/maps{{i}}.npy", probability_maps(segmenter, depth))
assert sys.modules["torch"] is None
"""
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    # the run folder has model.pt, but without torch it runs its model.onnx
    assert result.stdout.split() == ["onnxruntime", "onnxruntime"]
    expected = probability_maps(load_segmenter(run, backend="torch"), depth)
    for i in range(2):
        maps = np.load(tmp_path / f"maps{i}.npy")
        assert np.abs(maps.astype(int) - expected).max() <= 1


def test_a_run_folder_with_only_model_pt_needs_torch(tiny_run, depth_png, tmp_path, no_torch):
    run, _ = tiny_run
    bare = tmp_path / "bare"
    shutil.copytree(run, bare)
    for name in ("model.onnx", "onnx.json"):
        (bare / name).unlink()
    # the library raises PaintlabelError (caught here: an uncaught one would exit 1 with a
    # traceback, which says nothing about which error it was) ...
    script = ("from paintlabel.errors import PaintlabelError\n"
              "from paintlabel.predict import load_segmenter\n"
              f"try:\n    load_segmenter({str(bare)!r})\n"
              "except PaintlabelError as exc:\n    print('PaintlabelError:', exc)\n")
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                            env={**__import__("os").environ, **no_torch})
    assert result.returncode == 0 and result.stdout.startswith("PaintlabelError:"), result
    assert "needs PyTorch" in result.stdout and "paintlabel export" in result.stdout
    # ... which the command turns into the README's clean error: one line, exit 2
    out = tmp_path / "out"
    assert_clean_error(run_cli("predict", depth_png, "--model", bare, "--out", out,
                               env=no_torch), "needs PyTorch", "paintlabel export")
    assert not out.exists()
    assert load_segmenter(bare).backend == "torch"  # with torch, as before


def copy_with(model_folder, tmp_path, **changes):
    folder = tmp_path / "model"
    shutil.copytree(model_folder, folder)
    document = json.loads((folder / "onnx.json").read_text())
    for key, value in changes.items():
        if value is None:
            document.pop(key, None)
        else:
            document[key] = value
    (folder / "onnx.json").write_text(json.dumps(document))
    return folder


def test_onnx_json_says_where_the_thresholds_come_from(model_folder, tmp_path):
    spec = read_model_json(model_folder)
    document = json.loads((model_folder / "onnx.json").read_text())
    assert document["format"] == 1 and document["thresholds_from"] == "thresholds.json"
    assert spec.thresholds == document["thresholds"] and spec.thresholds_chosen
    # an export of a run without thresholds.json: 0.5 each, not chosen
    halves = dict.fromkeys(MASK_CLASSES, 0.5)
    plain = load_segmenter(copy_with(model_folder, tmp_path / "a", thresholds=halves,
                                     thresholds_from="default"))
    assert plain.thresholds == halves and not plain.thresholds_chosen
    # onnx.json written before the format and thresholds_from keys, or before thresholds
    older = read_model_json(copy_with(model_folder, tmp_path / "b", format=None,
                                      thresholds_from=None))
    assert older.thresholds == spec.thresholds and older.thresholds_chosen
    oldest = read_model_json(copy_with(model_folder, tmp_path / "c", format=None,
                                       thresholds_from=None, thresholds=None))
    assert oldest.thresholds == halves and not oldest.thresholds_chosen


@pytest.mark.parametrize(("changes", "fragment"), [
    ({"shape": [1, 1, 72]}, "key 'shape': must be [1, 1, H, W]"),
    ({"shape": [1, 1, 64, 80]}, "onnx.json's shape says input (64, 80)"),
    ({"input": "image"}, "onnx.json names input 'image'"),
    ({"output": 3}, "key 'output'"),
    ({"preprocess": {"crop": None, "stride": 0}}, "preprocess.stride"),
    ({"preprocess": None}, "key 'preprocess'"),
    ({"thresholds": {"corner": 0.5, "outer_edge": 1.5, "inner_edge": 0.5}},
     "'outer_edge': must be a probability in (0, 1)"),
    ({"format": 2}, "another paintlabel version"),
])
def test_a_bad_onnx_json_is_one_line_naming_the_key(model_folder, tmp_path, changes,
                                                    fragment):
    if changes.get("preprocess", 0) is None:
        folder = copy_with(model_folder, tmp_path)
        document = json.loads((folder / "onnx.json").read_text())
        del document["preprocess"]
        (folder / "onnx.json").write_text(json.dumps(document))
    else:
        folder = copy_with(model_folder, tmp_path, **changes)
    with pytest.raises(PaintlabelError) as error:
        load_segmenter(folder)
    message = str(error.value)
    assert "\n" not in message and fragment in message, message


def test_what_is_not_a_model_is_refused(model_folder, tmp_path):
    with pytest.raises(PaintlabelError, match="not a run folder .* or a model folder"):
        load_segmenter(tmp_path / "missing")
    with pytest.raises(PaintlabelError, match="no model.onnx with onnx.json"):
        load_segmenter(tmp_path)
    broken = copy_with(model_folder, tmp_path)
    (broken / "model.onnx").write_bytes(b"not onnx")
    with pytest.raises(PaintlabelError, match="unreadable model.onnx"):
        load_segmenter(broken)
    (broken / "onnx.json").write_text("{")
    with pytest.raises(PaintlabelError, match="unreadable onnx.json"):
        load_segmenter(broken)
    with pytest.raises(PaintlabelError, match="backend must be"):
        load_segmenter(model_folder, backend="tensorrt")
