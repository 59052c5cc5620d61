"""Reading pipeline files: tables become the stages' own configs, inputs are wired by the
workspace layout or by ``stage:NAME``, and the order follows the dependencies."""

from pathlib import Path

import pytest

from paintlabel.cli.run_cmd import parse_sets
from paintlabel.errors import PaintlabelError
from paintlabel.pipeline.digest import DigestCache
from paintlabel.pipeline.kinds import settings_of
from paintlabel.pipeline.spec import UNSET, load_pipeline


def write(tmp_path, text: str) -> Path:
    path = tmp_path / "p.toml"
    path.write_text(text)
    return path


def test_inputs_follow_the_workspace_layout_and_stages_run_in_dependency_order(tmp_path):
    # written out of order on purpose: the runner orders by what each stage reads
    pipeline = load_pipeline(write(tmp_path, '''
workspace = "ws"
[eval-grasp]
task = "corners"
[train]
epochs = 2
[label]
split.seed = 9
[a]
kind = "simulate"
seconds = 2
[b]
kind = "simulate"
seconds = 3
seed = 1
[extract-a]
kind = "extract"
recording = "stage:a"
[extract-b]
kind = "extract"
recording = "stage:b"
'''))
    names = [stage.name for stage in pipeline.stages]
    assert names.index("a") < names.index("extract-a") < names.index("label")
    assert names.index("label") < names.index("train") < names.index("eval-grasp")
    stages = {stage.name: stage for stage in pipeline.stages}
    assert stages["a"].config.out == Path("ws/recordings/a.mkv")
    assert stages["extract-b"].config.recording == Path("ws/recordings/b.mkv")
    assert stages["extract-b"].output == Path("ws/frames/b")
    # several recordings feed one label stage
    assert stages["label"].config.frames == [Path("ws/frames/a"), Path("ws/frames/b")]
    assert stages["label"].config.split.seed == 9 and stages["label"].output == Path("ws/labels")
    assert stages["train"].config.dataset == Path("ws/labels")
    assert stages["train"].config.epochs == 2 and stages["train"].output == Path("ws/runs/cpu")
    assert stages["eval-grasp"].config.segmenter == "ws/runs/cpu"
    assert stages["eval-grasp"].output == Path("ws/eval/cpu-corners")  # as eval-grasp alone
    assert set(stages["eval-grasp"].upstream) == {"train"}


def test_a_preset_is_the_base_of_a_train_table(tmp_path):
    pipeline = load_pipeline(write(tmp_path, '[train]\npreset = "authors"\nepochs = 3\n'
                                             'dataset = "."\n'))
    config = pipeline.stage("train").config
    assert config.preset == "authors" and config.epochs == 3
    assert config.lr_schedule == "step" and config.preprocess.normalize == "minmax"


def test_ambiguous_inputs_must_be_named(tmp_path):
    text = ('[l1]\nkind = "label"\nframes = ["."]\n[l2]\nkind = "label"\nframes = ["."]\n'
            'out = "x"\n[train]\n')
    with pytest.raises(PaintlabelError, match="one of l1, l2"):
        load_pipeline(write(tmp_path, text))


def test_set_overrides_and_unsets(tmp_path):
    overrides = parse_sets(["simulate.seconds=2.5", "simulate.rrd=", "label.split.seed=4",
                            "extract.name=plain text"])
    assert overrides == {"simulate": {"seconds": 2.5, "rrd": UNSET},
                         "label": {"split": {"seed": 4}}, "extract": {"name": "plain text"}}
    path = write(tmp_path, '[simulate]\nseconds = 9\nrrd = "s.rrd"\n')
    stage = load_pipeline(path, {"simulate": {"seconds": 2.5, "rrd": UNSET}}).stage("simulate")
    assert stage.config.seconds == 2.5 and stage.config.rrd is None
    with pytest.raises(PaintlabelError, match="STAGE.KEY=VALUE"):
        parse_sets(["seconds=3"])
    with pytest.raises(PaintlabelError, match="no stage 'label' to set"):
        load_pipeline(path, {"label": {"workers": 2}})


def test_settings_that_only_say_how_a_stage_runs_do_not_count(tmp_path):
    path = write(tmp_path, '[simulate]\nseconds = 2\n')
    one = load_pipeline(path).stage("simulate").config
    two = load_pipeline(path, {"simulate": {"workers": 2, "rrd": "x.rrd"}}).stage(
        "simulate").config
    assert settings_of(one) == settings_of(two)
    three = load_pipeline(path, {"simulate": {"seed": 5}}).stage("simulate").config
    assert settings_of(one) != settings_of(three)


def test_digests_of_files_and_folders_and_their_cache(tmp_path):
    folder = tmp_path / "d"
    (folder / "sub").mkdir(parents=True)
    (folder / "a.bin").write_bytes(b"a")
    (folder / "sub" / "b.bin").write_bytes(b"b")
    cache = DigestCache()
    first = cache.path(folder)
    (folder / ".a.bin.tmp123").write_bytes(b"half-written")  # hidden: a write in progress
    assert cache.path(folder) == first
    (folder / "sub" / "b.bin").write_bytes(b"c")
    assert cache.path(folder) != first
    assert cache.path(tmp_path / "missing") is None
    # a cached entry is reused while size and mtime stay, and is redone when they change
    again = DigestCache(cache.entries)
    assert again.path(folder / "a.bin") == cache.path(folder / "a.bin")
