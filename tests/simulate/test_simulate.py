"""``paintlabel simulate`` end to end: a short recording, extracted back, deterministic."""

import json

import cv2
import numpy as np
import pyarrow.parquet as pq
import pytest

from paintlabel.extract import ExtractConfig, extract
from paintlabel.k4a.recording import open_recording
from paintlabel.label.paint_file import builtin_paint_text
from paintlabel.simulate import SimulateConfig, simulate
from schemas import TRUTH_V1
from tests.helpers import RecordingBar, assert_clean_error, run_cli

CAPTURES = 8  # 1.6 s at 5 fps


def run(out, **options):
    options.setdefault("seconds", CAPTURES / 5)
    options.setdefault("segment_seconds", CAPTURES / 5 / 2)  # two segments: parallel work
    return simulate(SimulateConfig(out=out, progress=False, **options))


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    out = tmp_path_factory.mktemp("sim") / "rec.mkv"
    summary = run(out, seed=1, ir=True)
    return out, summary


def test_recording_round_trips_through_extract(recording, tmp_path):
    out, summary = recording
    assert summary.captures == CAPTURES and out.is_file() and summary.truth.is_file()
    assert summary.episodes >= 2  # each segment has its own
    frames = extract(ExtractConfig(recording=out, out=tmp_path / "frames", ir=True,
                                   progress=False))
    assert frames.captures_written == CAPTURES and frames.missing == {"color": 0, "depth": 0,
                                                                       "ir": 0}
    rows = pq.read_table(frames.shards).to_pylist()
    metadata = json.loads(pq.read_schema(frames.shards[0]).metadata[b"paintlabel"])
    assert metadata["depth_mode"] == "NFOV_UNBINNED" and metadata["color_mode"] == "MJPG_720P"
    assert metadata["fps"] == 5 and metadata["tags"]["PAINTLABEL_SIMULATED"].startswith(
        "paintlabel")
    # what the simulator knows and a real recording does not: the paint file that labels it
    # and where the depth camera is (0.7 m above the table top, looking straight down)
    assert metadata["schema"] == "frames/2"
    assert metadata["paint"] == builtin_paint_text("sim")
    assert metadata["camera_pose"] == [[1.0, 0.0, 0.0, 0.0], [0.0, -1.0, 0.0, 0.0],
                                       [0.0, 0.0, -1.0, 0.7], [0.0, 0.0, 0.0, 1.0]]
    truth = pq.read_table(summary.truth).to_pylist()
    assert [r["capture_index"] for r in rows] == [t["capture_index"] for t in truth]
    for row, true in zip(rows, truth, strict=True):
        assert row["depth_timestamp_us"] == true["timestamp_us"]
        depth = cv2.imdecode(np.frombuffer(row["depth"]["bytes"], np.uint8),
                             cv2.IMREAD_UNCHANGED)
        assert depth.shape == (576, 640) and depth.dtype == np.uint16
        table = np.median(depth[depth > 0])
        assert 695 <= table <= 705  # the table top 0.7 m below the camera
        mask = cv2.imdecode(np.frombuffer(true["mask"]["bytes"], np.uint8),
                            cv2.IMREAD_UNCHANGED)
        visible = cv2.imdecode(np.frombuffer(true["visible"]["bytes"], np.uint8),
                               cv2.IMREAD_UNCHANGED)
        assert mask.shape == (576, 640, 3) and visible.shape == (576, 640)
        assert visible.any() and len(true["vertex_xyz"]) == 3 * len(true["vertex_uv"]) // 2


def test_truth_follows_the_contract(recording):
    _, summary = recording
    metadata = TRUTH_V1.validate(pq.read_schema(summary.truth))
    assert metadata["vertices_per_side"] == 13 and metadata["cloth_side_m"] == 0.305
    table = pq.read_table(summary.truth)
    uv = np.array(table["vertex_uv"][0].as_py()).reshape(-1, 2)
    assert uv.min() == 0 and np.isclose(uv.max(), 0.305)


def test_same_seed_same_bytes_whatever_the_worker_count(recording, tmp_path, monkeypatch):
    out, _ = recording
    again = tmp_path / out.name  # same name: the recording id is the file stem
    record_writes(monkeypatch)
    run(again, seed=1, ir=True, workers=2)
    # the workers count each capture as they render it, before its segment is written
    [bar] = RecordingBar.bars
    assert bar.n == bar.total == CAPTURES
    assert all(n == 1 for kind, n in bar.events if kind == "update")
    assert [n for kind, n in bar.events if kind == "write"][0] >= 1
    assert again.read_bytes() == out.read_bytes()
    assert again.with_suffix(".truth.parquet").read_bytes() == \
        out.with_suffix(".truth.parquet").read_bytes()
    other = tmp_path / "other.mkv"
    run(other, seed=2, seconds=0.4)
    first_other = pq.read_table(other.with_suffix(".truth.parquet"))["vertex_xyz"][0].as_py()
    first_out = pq.read_table(out.with_suffix(".truth.parquet"))["vertex_xyz"][0].as_py()
    assert first_other != first_out


def test_keep_on_table_records_only_the_cloth_let_go_on_the_table(recording, tmp_path):
    from sim_robot.episodes import ON_TABLE_HIGHEST_M, ON_TABLE_LOWEST_M

    out = tmp_path / "table.mkv"
    summary = run(out, seed=1, keep="on_table")
    assert summary.captures == CAPTURES and summary.frames_simulated > CAPTURES
    assert "kept 8 of" in summary.line()
    truth = pq.read_table(summary.truth).to_pylist()
    assert [row["capture_index"] for row in truth] == list(range(CAPTURES))
    for row in truth:
        z = np.asarray(row["vertex_xyz"], np.float64).reshape(-1, 3)[:, 2]
        assert not row["held"] and z.min() < ON_TABLE_LOWEST_M and z.max() < ON_TABLE_HIGHEST_M
    # the unfiltered recording of the same seed has the cloth in the air or held somewhere
    everything = pq.read_table(recording[1].truth).to_pylist()
    assert any(row["held"] for row in everything)
    # the recording's timeline is regular: the skipped frames leave no gaps
    times = [row["timestamp_us"] for row in truth]
    assert len(set(np.diff(times))) == 1


def test_unpainted_cloth_has_no_paint_file_but_the_papers_regions_in_its_truth(tmp_path):
    summary = run(tmp_path / "plain.mkv", paint="none", seconds=0.4)
    with open_recording(summary.out) as recording:
        tags = recording.info.file_tags
    assert "PAINTLABEL_PAINT_TOML" not in tags  # nothing to label: no paint file
    assert json.loads(tags["PAINTLABEL_DEPTH_CAMERA_POSE"])[2] == [0.0, 0.0, -1.0, 0.7]
    # the ground truth is the regions a painted cloth would have (the grasp evaluation's
    # oracle segments the plain cloth by them): corner, outer and inner edge all present
    masks = [cv2.imdecode(np.frombuffer(row["mask"]["bytes"], np.uint8), cv2.IMREAD_UNCHANGED)
             for row in pq.read_table(summary.truth).to_pylist()]
    assert all(mask[:, :, c].any() for mask in masks[:1] for c in range(3))


@pytest.mark.parametrize("args, fragment", [
    (["--seconds", "-1"], "--seconds"),
    (["--fps", "0"], "--fps"),
    (["--fps", "7"], "Azure Kinect rate"),
    (["--cloth-size", "0.9"], "larger than the workspace"),
    (["--paint", "rainbow"], "--paint"),
    (["--cloth-color", "blue"], "--cloth-color"),
    (["--out", "/proc/nope/rec.mkv"], "cannot create"),
    (["--out", "rec.avi"], ".mkv"),
])
def test_nonsense_settings_fail_before_simulating(tmp_path, args, fragment):
    if "--out" not in args:
        args = [*args, "--out", str(tmp_path / "r.mkv")]
    result = run_cli("simulate", *args, cwd=tmp_path)
    assert_clean_error(result, fragment)
    assert not (tmp_path / "r.mkv").exists()


def test_existing_recording_is_not_overwritten(recording):
    out, _ = recording
    assert_clean_error(run_cli("simulate", "--out", out, "--seconds", "0.2"), "--overwrite")


def test_rerun_recording_holds_the_3d_scene_and_both_images(tmp_path):
    from paintlabel.simulate.config import SimulateConfig
    from paintlabel.simulate.rerun_scene import simulation_layout
    from tests.rerun_helpers import Recording, assert_views_have_data

    rrd = tmp_path / "sim.rrd"
    run(tmp_path / "r.mkv", seconds=0.4, rrd=rrd)
    recording = Recording(rrd)
    for entity in ("/world/table", "/world/cloth", "/world/depth", "/world/color"):
        assert entity in recording.entities, entity
    # each image in its own camera's pixel space, at the camera's size
    assert recording.image_size("world/depth/image", "DepthImage") == (640, 576)
    assert recording.values("world/color/image", "EncodedImage:media_type")[0] == [
        "image/jpeg"]
    (resolution,) = recording.values("world/color", "Pinhole:resolution")
    assert resolution == [[1280.0, 720.0]]
    # the depth is drawn over a slab at the table (0.7 m below the camera), not 0..max
    (near, far), = recording.values("world/depth/image", "DepthImage:depth_range")[0]
    assert near < 700 < far and far - near < 100
    assert len(recording.values("world/cloth", "Mesh3D:vertex_positions")) == 2
    assert recording.values("world/depth/image", "capture") == [0, 1]
    assert recording.blueprints >= 1
    layout = simulation_layout(SimulateConfig().scene_config())
    assert {v.kind for v in layout.views()} == {"2d", "3d"} and layout.timeline == "capture"
    assert_views_have_data(layout, recording)


def test_no_headless_renderer_is_one_clear_line(tmp_path):
    result = run_cli("simulate", "--out", tmp_path / "r.mkv", "--seconds", "0.2",
                     env={"MUJOCO_GL": "no-such-backend"})
    assert_clean_error(result, "MUJOCO_GL=no-such-backend")
    assert not list(tmp_path.iterdir())


def record_writes(monkeypatch):
    import paintlabel.simulate.stage as stage

    write = stage._TruthWriter.write

    def recorded(self, *args):
        RecordingBar.bars[-1].events.append(("write", RecordingBar.bars[-1].n))
        return write(self, *args)

    monkeypatch.setattr(stage, "tqdm", RecordingBar)
    monkeypatch.setattr(stage._TruthWriter, "write", recorded)
    RecordingBar.bars = []


def test_the_bar_counts_captures_as_they_are_simulated(tmp_path, monkeypatch):
    """Issue 23: the bar counted captures as they were written, each segment's all at once
    when it was done, so it sat at "1/50 [00:13<11:24]" and finished at 15 s. It counts each
    capture as it is rendered, its clock starting at the first."""
    import paintlabel.simulate.capture as capture

    record_writes(monkeypatch)
    render = capture.render_capture

    def recorded(*args, **options):
        RecordingBar.bars[-1].events.append(("render", RecordingBar.bars[-1].n))
        return render(*args, **options)

    monkeypatch.setattr(capture, "render_capture", recorded)
    run(tmp_path / "r.mkv", seconds=0.8, segment_seconds=0.4)  # 4 captures, 2 segments
    [bar] = RecordingBar.bars
    assert bar.total == 4 and bar.n == 4
    renders = [n for kind, n in bar.events if kind == "render"]
    assert renders == [0, 1, 2, 3]  # each capture counted before the next is simulated
    writes = [n for kind, n in bar.events if kind == "write"]
    assert writes[0] == 2  # the first segment counted before any of it is written
    first_update = next(i for i, (kind, _) in enumerate(bar.events) if kind == "update")
    assert ("reset", 4) in bar.events[:first_update]
