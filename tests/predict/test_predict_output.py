"""``paintlabel predict``'s output folder: a non-empty one is refused without ``--overwrite``
and replaced whole with it, and the same model on the same input writes the same bytes."""

from __future__ import annotations

from pathlib import Path

from paintlabel.extract import ExtractConfig, extract
from paintlabel.predict.config import PredictConfig
from paintlabel.predict.stage import predict
from tests.helpers import assert_clean_error, run_cli

PER_CAPTURE = ("corner.png", "outer_edge.png", "inner_edge.png", "grasp.json", "overlay.png")


def _files(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}


def test_a_non_empty_out_needs_overwrite_which_replaces_it(model_folder, depth_png, tmp_path):
    out = tmp_path / "pred"
    out.mkdir()
    (out / "mine.txt").write_text("the user's")
    result = run_cli("predict", depth_png, "--model", model_folder, "--out", out)
    assert_clean_error(result, "output folder exists and is not empty (use --overwrite)",
                       str(out))
    assert _files(out) == {"mine.txt": b"the user's"}  # untouched
    result = run_cli("predict", depth_png, "--model", model_folder, "--out", out,
                     "--overwrite")
    assert result.returncode == 0, result.stderr
    # replaced, not merged: the old file is gone, the new output is whole
    name = depth_png.stem
    assert set(_files(out)) == {"predictions.jsonl", "predict.json",
                                *(f"{name}.{suffix}" for suffix in PER_CAPTURE)}
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".")) == []
    # a file where the folder should be is refused even with --overwrite
    taken = tmp_path / "taken"
    taken.write_text("a file")
    result = run_cli("predict", depth_png, "--model", model_folder, "--out", taken,
                     "--overwrite")
    assert_clean_error(result, "output path exists and is not a folder")
    assert taken.read_text() == "a file"


def test_two_runs_write_the_same_bytes(model_folder, tiny_run, tiny_dataset, tmp_path):
    """Through ONNX Runtime on the command line and through PyTorch in this process: every
    map, grasp, overlay and summary is the same file twice."""
    run, _ = tiny_run
    workspace = tiny_dataset.parent
    # 3 of the recording's 36 captures: predicting costs ~1 s a capture on a loaded CPU
    frames = tmp_path / "frames" / "tiny"
    extract(ExtractConfig(recording=workspace / "recordings" / "tiny.mkv", out=frames,
                          every=12, progress=False))
    first, second = tmp_path / "first", tmp_path / "second"
    for out in (first, second):
        result = run_cli("predict", frames, "--model", model_folder, "--out", out)
        assert result.returncode == 0, result.stderr
    assert len(_files(first)) == 3 * len(PER_CAPTURE) + 2
    assert _files(first) == _files(second)
    torch_outputs = []
    for out in (tmp_path / "torch-1", tmp_path / "torch-2"):
        summary = predict(PredictConfig(model=run, source=frames, out=out, progress=False))
        assert summary.backend == "torch" and summary.captures == 3
        torch_outputs.append(_files(out))
    assert torch_outputs[0] == torch_outputs[1]
