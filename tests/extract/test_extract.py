"""``paintlabel extract`` end to end on small real recordings."""

import json

import cv2
import numpy as np
import pyarrow.parquet as pq
import pytest

from paintlabel.extract import ExtractConfig, extract
from paintlabel.k4a import color_formats
from paintlabel.k4a.recording import open_recording
from schemas import FRAMES_V2
from tests.helpers import run_cli


def run(path, out, **options):
    return extract(ExtractConfig(recording=path, out=out, progress=False, **options))


def rows_of(summary):
    return pq.read_table(summary.shards).to_pylist()


def decode16(data):
    return cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED)


def test_frames_match_the_recording(make_recording, tmp_path):
    path = make_recording(captures=5, drop_color=(2,))
    summary = run(path, tmp_path / "frames")
    assert summary.captures_written == 5 and summary.missing == {"color": 1, "depth": 0}
    schema = pq.read_schema(summary.shards[0])
    metadata = FRAMES_V2.validate(schema)
    assert metadata["depth_mode"] == "NFOV_2X2BINNED" and metadata["fps"] == 30
    rows = rows_of(summary)
    with open_recording(path) as recording:
        assert metadata["calibration"] == recording.info.calibration_raw
        for row, capture in zip(rows, recording.captures(), strict=True):
            assert row["capture_index"] == capture.index
            depth = capture.images["depth"]
            assert row["depth_timestamp_us"] == depth.device_timestamp_us
            expected = color_formats.decode_depth(recording.read(depth), "b16g", 320, 288)
            np.testing.assert_array_equal(decode16(row["depth"]["bytes"]), expected)
            if "color" in capture.images:
                # MJPG is kept exactly as stored
                assert row["color"]["bytes"] == recording.read(capture.images["color"])
                assert row["color"]["path"].endswith("_color.jpg")
            else:
                assert row["color"] is None and row["color_timestamp_us"] is None
            assert row["ir"] is None  # IR only with --ir
    document = json.loads((tmp_path / "frames" / ".meta" / "recording.json").read_text())
    assert document["captures"] == 5 and document["schema"] == "frames/2"
    assert len(document["source_sha256"]) == 64
    # a real recording knows neither its paint file nor its camera's pose
    assert document["paint"] is None and document["camera_pose"] is None
    assert metadata["paint"] is None and metadata["camera_pose"] is None


def test_same_bytes_for_any_worker_count(make_recording, tmp_path):
    path = make_recording(captures=6)
    one = run(path, tmp_path / "one", row_group_rows=2)
    two = run(path, tmp_path / "two", row_group_rows=2, workers=3)
    again = run(path, tmp_path / "again", row_group_rows=2)
    for a, b, c in zip(one.shards, two.shards, again.shards, strict=True):
        assert a.read_bytes() == b.read_bytes() == c.read_bytes()


def test_every_start_end_name_and_ir(make_recording, tmp_path):
    path = make_recording(captures=9)  # 30 fps: capture i at i/30 s
    summary = run(path, tmp_path / "f", every=2, start_s=1.5 / 30, end_s=7.5 / 30,
                  ir=True, name="cloth")
    rows = rows_of(summary)
    assert [row["capture_index"] for row in rows] == [2, 4, 6]
    assert {row["recording"] for row in rows} == {"cloth"}
    assert all(row["ir"] is not None for row in rows)
    assert rows[0]["ir"]["path"] == "cloth/000002_ir.png"


@pytest.mark.parametrize("fourcc", ["NV12", "YUY2", "BGRA"])
def test_uncompressed_color_becomes_lossless_png(make_recording, tmp_path, fourcc):
    path = make_recording(captures=2, color_format=fourcc)
    rows = rows_of(run(path, tmp_path / "f"))
    with open_recording(path) as recording:
        capture = next(recording.captures())
        expected = color_formats.decode_color(recording.read(capture.images["color"]), fourcc,
                                              1280, 720)
    png = rows[0]["color"]["bytes"]
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    np.testing.assert_array_equal(cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR),
                                  expected)


def test_shards_roll_over_and_are_numbered(make_recording, tmp_path):
    path = make_recording(captures=6)
    summary = run(path, tmp_path / "f", max_shard_bytes=1, row_group_rows=2)
    names = [shard.name for shard in summary.shards]
    assert names == [f"frames-{i:05d}-of-00003.parquet" for i in range(3)]
    assert sum(pq.read_metadata(s).num_rows for s in summary.shards) == 6


def test_default_output_follows_the_workspace_layout(make_recording, tmp_path):
    workspace = tmp_path / "datasets" / "cloth"
    path = make_recording(captures=2)
    (workspace / "recordings").mkdir(parents=True)
    target = workspace / "recordings" / "take1.mkv"
    path.rename(target)
    result = run_cli("extract", target, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert (workspace / "frames" / "take1" / ".meta" / "recording.json").is_file()
    assert "extracted 2 captures" in result.stdout


def test_hugging_face_datasets_loads_the_frames(make_recording, tmp_path):
    datasets = pytest.importorskip("datasets")
    summary = run(make_recording(captures=3), tmp_path / "f")
    loaded = datasets.load_dataset("parquet", data_files=[str(s) for s in summary.shards],
                                   split="train")
    assert type(loaded.features["depth"]).__name__ == "Image"
    depth = np.asarray(loaded[0]["depth"])
    assert depth.shape == (288, 320) and depth.max() > 600
    assert np.asarray(loaded[0]["color"]).shape == (720, 1280, 3)


def test_rerun_recording_has_each_image_under_its_own_camera(make_recording, tmp_path):
    from paintlabel.extract.rerun_frames import frames_layout
    from tests.rerun_helpers import Recording, assert_views_have_data

    rrd = tmp_path / "x.rrd"
    run(make_recording(captures=3), tmp_path / "f", rrd=rrd)
    recording = Recording(rrd)
    # two cameras, two pixel spaces: the depth is no longer drawn over the color's corner
    assert recording.image_size("world/depth/image", "DepthImage") == (320, 288)
    (depth_camera,) = recording.values("world/depth", "Pinhole:resolution")
    (color_camera,) = recording.values("world/color", "Pinhole:resolution")
    assert depth_camera == [[320.0, 288.0]] and color_camera == [[1280.0, 720.0]]
    # the color camera sits where the calibration puts it: a few cm beside the depth one
    (translation,) = recording.values("world/color", "Transform3D:translation")
    assert 0.02 < float(np.linalg.norm(translation[0])) < 0.06
    assert recording.values("world/depth/image", "capture") == [0, 1, 2]
    assert all("device_time" in row for row in recording.rows["/world/depth/image"])
    assert_views_have_data(frames_layout(), recording)


def test_passive_ir_needs_the_ir_flag(make_recording, tmp_path):
    path = make_recording(captures=2, color_format=None, depth_mode="PASSIVE_IR")
    result = run_cli("extract", path, "--out", tmp_path / "f")
    assert result.returncode == 2 and "pass --ir" in result.stderr
    summary = run(path, tmp_path / "g", ir=True)
    assert summary.captures_written == 2 and rows_of(summary)[0]["depth"] is None


def test_the_frames_folder_opens_with_the_users_own_tools(make_recording, tmp_path):
    """frames/2: only shards at the top, the summary in a dot folder that pyarrow's and
    datasets' discovery skip, so the folder itself is a Parquet dataset."""
    import pyarrow.dataset as pds

    datasets = pytest.importorskip("datasets")
    folder = tmp_path / "f"
    summary = run(make_recording(captures=4), folder, max_shard_bytes=1, row_group_rows=2)
    assert len(summary.shards) == 2
    assert sorted(p.name for p in folder.iterdir()) == [".meta", *[s.name for s in
                                                                   summary.shards]]
    assert [p.name for p in (folder / ".meta").iterdir()] == ["recording.json"]
    expected = [row["capture_index"] for row in rows_of(summary)]
    table = pq.read_table(folder)
    assert sorted(table["capture_index"].to_pylist()) == expected
    assert FRAMES_V2.validate(table.schema)["recording"] == "rec"
    assert sorted(pds.dataset(folder).to_table()["capture_index"].to_pylist()) == expected
    loaded = datasets.load_dataset("parquet", data_dir=str(folder), split="train",
                                   cache_dir=str(tmp_path / "hf-cache"))
    assert sorted(loaded["capture_index"]) == expected
    assert type(loaded.features["depth"]).__name__ == "Image"


def test_paint_and_camera_pose_tags_reach_the_metadata(make_recording, tmp_path):
    pose = [[1, 0, 0, 0.1], [0, -1, 0, 0.2], [0, 0, -1, 0.7], [0, 0, 0, 1]]
    paint = "# my paint\n[cleanup]\nkernel = 3\n"
    path = make_recording(captures=2, extra_tags={"PAINTLABEL_PAINT_TOML": paint,
                                                  "PAINTLABEL_DEPTH_CAMERA_POSE":
                                                      json.dumps(pose)})
    summary = run(path, tmp_path / "f")
    metadata = FRAMES_V2.validate(pq.read_schema(summary.shards[0]))
    assert metadata["paint"] == paint and metadata["camera_pose"] == pose
    assert not summary.warnings
    document = json.loads((tmp_path / "f" / ".meta" / "recording.json").read_text())
    assert document["paint"] == paint and document["camera_pose"] == pose


@pytest.mark.parametrize("bad", ["not json", "[[1, 0], [0, 1]]",
                                 json.dumps([[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0],
                                             [0, 0, 0, 1]])])
def test_an_unusable_camera_pose_tag_is_left_out_with_a_warning(make_recording, tmp_path, bad):
    path = make_recording(captures=2, extra_tags={"PAINTLABEL_DEPTH_CAMERA_POSE": bad})
    summary = run(path, tmp_path / "f")
    assert FRAMES_V2.validate(pq.read_schema(summary.shards[0]))["camera_pose"] is None
    assert any("PAINTLABEL_DEPTH_CAMERA_POSE is unusable" in w for w in summary.warnings)
    assert summary.captures_written == 2


class RecordingBar:
    """Stands in for tqdm: its total and count, and what the count was when it closed."""

    bars: list = []

    def __init__(self, *args, total=None, **options):
        self.total, self.n, self.closed_at, self.disable = total, 0, None, False
        RecordingBar.bars.append(self)

    def update(self, n=1):
        self.n += n

    def refresh(self):
        pass

    def close(self):
        self.closed_at = (self.n, self.total)


@pytest.mark.parametrize("options", [{}, {"start_s": 0.1}, {"end_s": 0.1},
                                     {"start_s": 0.05, "end_s": 0.15, "every": 2}])
def test_the_bar_counts_every_capture_and_ends_full(make_recording, tmp_path, monkeypatch,
                                                     options):
    """The bar's total is estimated from the recording's timecodes before a capture is
    read; a --start or --end cut made it one too many (issue 23's check of extract's bar:
    it ended at 15/16). It ends at the count extracted."""
    import paintlabel.extract.stage as stage

    monkeypatch.setattr(stage, "tqdm", RecordingBar)
    RecordingBar.bars = []
    summary = run(make_recording(captures=8), tmp_path / "frames", **options)
    [bar] = RecordingBar.bars
    assert bar.n == summary.captures_written > 0
    assert bar.closed_at == (summary.captures_written, summary.captures_written)
    assert abs(bar.total - summary.captures_written) <= 1  # the estimate, within one
