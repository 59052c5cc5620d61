"""``paintlabel view PATH`` on each kind of workspace output, written with ``--save`` (no
display here) and read back; and its clear errors."""

from __future__ import annotations

from pathlib import Path

import pytest

from paintlabel.extract import ExtractConfig, extract
from paintlabel.extract.rerun_frames import frames_layout
from paintlabel.label import LabelConfig, SplitRule, label
from paintlabel.label.rerun_labels import label_layout
from tests.helpers import assert_clean_error, assert_nothing_written, run_cli
from tests.rerun_helpers import Recording, assert_views_have_data


@pytest.fixture
def frames(make_recording, tmp_path):
    out = tmp_path / "ws" / "frames" / "rec"
    extract(ExtractConfig(recording=make_recording("rec", captures=8), out=out,
                          progress=False))
    return out


def view(*args):
    result = run_cli("view", *args)
    assert result.returncode == 0, result.stderr
    return result


def test_a_recording_is_shown_as_extract_shows_it(make_recording, tmp_path):
    saved = tmp_path / "rec.rrd"
    result = view(make_recording("rec", captures=6), "--save", saved, "--every", "2")
    assert result.stdout.startswith("recording: written")
    recording = Recording(saved)
    assert recording.values("world/depth/image", "capture") == [0, 2, 4]
    assert_views_have_data(frames_layout(), recording)
    assert not list(tmp_path.glob(".*partial*"))


def test_a_frames_folder_streams_the_chosen_captures(frames, tmp_path):
    saved = tmp_path / "frames.rrd"
    view(frames, "--save", saved, "--every", "3", "--max", "2")
    recording = Recording(saved)
    assert recording.values("world/color/image", "capture") == [0, 3]
    assert recording.image_size("world/depth/image", "DepthImage") == (320, 288)
    assert_views_have_data(frames_layout(), recording)


def test_a_labels_dataset_shows_its_splits_and_explains_the_gaps(frames, tmp_path):
    labels = tmp_path / "ws" / "labels"
    label(LabelConfig(frames=[frames], out=labels, progress=False,
                      split=SplitRule(block_seconds=0.1, guard_seconds=0.05)))
    saved = tmp_path / "labels.rrd"
    view(labels, "--save", saved)
    recording = Recording(saved)
    texts = {row["capture"]: row["TextDocument:text"][0]
             for row in recording.rows["/rec/split"] if "capture" in row}
    assert sorted(texts) == list(range(8))  # every capture: its split, or why none
    assert any("guard gap" in text for text in texts.values())
    assert recording.annotation_colors()[0][3] == 0
    assert_views_have_data(label_layout(["rec"]), recording)
    # one split only
    only = tmp_path / "train.rrd"
    view(labels, "--save", only, "--split", "train")
    assert all("**train** split" in row["TextDocument:text"][0]
               for row in Recording(only).rows["/rec/split"])


def test_a_rrd_is_shown_as_it_is_and_saved_as_a_copy(frames, tmp_path):
    first = tmp_path / "a.rrd"
    view(frames, "--save", first)
    copy = tmp_path / "b.rrd"
    view(first, "--save", copy)
    assert copy.read_bytes() == first.read_bytes()


def test_bad_input_is_one_line_and_writes_nothing(frames, tmp_path):
    saved = tmp_path / "x.rrd"
    assert_clean_error(run_cli("view", tmp_path / "missing", "--save", saved),
                       "no such file or folder")
    notes = tmp_path / "notes.txt"
    notes.write_text("hello")
    assert_clean_error(run_cli("view", notes, "--save", saved), "not something paintlabel "
                                                                  "view shows")
    empty = tmp_path / "empty"
    empty.mkdir()
    assert_clean_error(run_cli("view", empty, "--save", saved), "not a paintlabel output")
    assert_clean_error(run_cli("view", frames, "--save", tmp_path / "x.png"), "FILE.rrd")
    assert_clean_error(run_cli("view", frames, "--save", saved, "--serve"),
                       "--save and --serve exclude each other")
    assert_clean_error(run_cli("view", frames, "--every", "0"), "--every")
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "a.parquet").write_bytes(b"not parquet")
    assert_clean_error(run_cli("view", broken, "--save", saved), "broken")
    assert not saved.exists() and not list(tmp_path.glob(".*partial*"))


def test_without_a_display_the_recording_is_written_where_the_user_is(frames, tmp_path):
    result = run_cli("view", frames, env={"DISPLAY": "", "WAYLAND_DISPLAY": ""},
                     cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "no display" in result.stdout
    assert (tmp_path / "rec.frames.rrd").is_file()


def test_without_a_display_an_existing_recording_is_named_not_copied(frames, tmp_path):
    """Issue 23: ``view RUN`` said "no display, so written instead: RUN/train.rrd" and wrote
    nothing. A run's train.rrd (or a .rrd given) is already the file to open: view says so,
    and writes no copy."""
    run = tmp_path / "runs" / "r1"
    run.mkdir(parents=True)
    view(frames, "--save", run / "train.rrd")
    here = tmp_path / "here"
    here.mkdir()
    no_display = {"DISPLAY": "", "WAYLAND_DISPLAY": ""}
    for given, recording in ((run, run / "train.rrd"), (run / "train.rrd", run / "train.rrd")):
        result = run_cli("view", given, env=no_display, cwd=here)
        assert result.returncode == 0, result.stderr
        assert "written" not in result.stdout, result.stdout
        assert f"no display: the recording is {recording} (nothing copied" in result.stdout, \
            result.stdout
        assert not list(here.iterdir())


def test_split_is_refused_on_a_frames_folder(frames, tmp_path):
    saved = tmp_path / "x.rrd"
    assert_clean_error(run_cli("view", frames, "--split", "train", "--save", saved),
                       "--split chooses a labels dataset's split", "a frames has none")
    assert_nothing_written(saved)


@pytest.mark.slow  # a headless viewer's start and load: about 20 s
def test_a_screenshot_is_drawn_headless(frames, tmp_path):
    png = tmp_path / "shot.png"
    result = run_cli("view", frames, "--screenshot", png, "--wait", "6", "--at", "3")
    # without a Vulkan driver the viewer may still start on GL, then die drawing: only a
    # machine with no driver at all may skip, and only with the product's own hint
    drivers = [p for folder in ("/usr/share/vulkan/icd.d", "/etc/vulkan/icd.d")
               for p in Path(folder).glob("*.json")]
    if result.returncode == 2 and "Vulkan" in result.stderr and not drivers:
        pytest.skip("no Vulkan driver (Debian: mesa-vulkan-drivers libvulkan1)")
    assert result.returncode == 0, result.stderr
    from paintlabel.io.png import decode_png

    image = decode_png(png.read_bytes())
    assert image.shape[1] == 1600 and image.std() > 10  # a drawn window, not a blank one
