"""The shipped pipelines, run for real with tiny settings (``--set``): a second run is up to
date, a changed label setting re-runs label only, a run killed with SIGKILL mid-stage and run
again gives the uninterrupted run's outputs, a failing stage keeps what came before it."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.conftest import REPO
from tests.helpers import assert_clean_error, run_cli

PIPELINES = REPO / "pipelines"
TINY_EVAL = ["trials=1", "attempts=1", "vertices=5"]
TINY_DEMO = ["simulate.seconds=1", "simulate.rrd=", "extract.rrd=", "label.rrd=",
             *(f"{stage}.{item}" for stage in ("eval-shipped", "eval-oracle")
               for item in TINY_EVAL)]


def sets(items) -> list[str]:
    return [arg for item in items for arg in ("--set", item)]


def run(pipeline: str, cwd: Path, *extra: str):
    return run_cli("run", PIPELINES / pipeline, *extra, cwd=cwd)


def lock(cwd: Path, workspace: str) -> dict:
    return json.loads((cwd / workspace / "pipeline.lock.json").read_text())["stages"]


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    cwd = tmp_path_factory.mktemp("demo")
    result = run("demo.toml", cwd, *sets(TINY_DEMO))
    assert result.returncode == 0, result.stderr
    return cwd, result.stdout, lock(cwd, "datasets/sim")  # the lock of this first run


def test_the_demo_runs_every_stage_and_ends_with_the_eval_tables(demo):
    cwd, out, _ = demo
    for number, stage in enumerate(("simulate", "extract", "label", "eval-shipped",
                                    "eval-oracle"), 1):
        assert f"[{number}/5] {stage}: running (never ran)" in out
        assert f"[{number}/5] {stage}: ran in" in out
    assert "# Grasp evaluation: edges" in out and "| Ours |" in out and "| Canny-Depth |" in out
    assert "pipeline: 5 stage(s) ran, 0 up to date" in out
    assert (cwd / "datasets/sim/labels/dataset_info.json").is_file() or any(
        (cwd / "datasets/sim/labels").iterdir())
    assert (cwd / "datasets/sim/eval/eval-oracle/attempts.parquet").is_file()


def test_a_second_run_is_up_to_date_in_seconds(demo):
    cwd, _, _ = demo
    started = time.monotonic()
    result = run("demo.toml", cwd, *sets(TINY_DEMO))
    assert result.returncode == 0, result.stderr
    assert result.stdout.count(": up to date") == 5
    assert "pipeline: 0 stage(s) ran, 5 up to date" in result.stdout
    assert time.monotonic() - started < 20


def test_a_label_setting_reruns_label_and_not_what_came_before(demo):
    cwd, _, _ = demo
    before = lock(cwd, "datasets/sim")
    dry = run("demo.toml", cwd, *sets([*TINY_DEMO, "label.split.seed=11"]), "--dry-run")
    assert "[3/5] label: would run (settings changed: split)" in dry.stdout
    assert "[1/5] simulate: up to date" in dry.stdout
    result = run("demo.toml", cwd, *sets([*TINY_DEMO, "label.split.seed=11"]))
    assert result.returncode == 0, result.stderr
    assert "[1/5] simulate: up to date" in result.stdout
    assert "[2/5] extract: up to date" in result.stdout
    assert "[3/5] label: running (settings changed: split)" in result.stdout
    after = lock(cwd, "datasets/sim")
    assert after["simulate"] == before["simulate"] and after["extract"] == before["extract"]
    assert after["label"]["output_digest"] != before["label"]["output_digest"]
    # workers only say how a stage runs: changing them re-runs nothing
    again = run("demo.toml", cwd, *sets([*TINY_DEMO, "label.split.seed=11", "label.workers=1"]))
    assert again.stdout.count(": up to date") == 5


def test_killed_mid_stage_then_run_again_gives_the_uninterrupted_outputs(demo, tmp_path):
    _, _, reference = demo  # the first, uninterrupted run (a later test changes its label)
    command = [sys.executable, "-m", "paintlabel", "run", str(PIPELINES / "demo.toml"),
               *sets(TINY_DEMO), "--until", "label"]
    process = subprocess.Popen(command, cwd=tmp_path, stdout=subprocess.PIPE, text=True,
                               stderr=subprocess.DEVNULL, start_new_session=True,
                               env={**os.environ, "PYTHONUNBUFFERED": "1"})
    for line in process.stdout:  # kill while simulate writes its recording (~5 s)
        if "simulate: running" in line:
            time.sleep(2.0)
            break
    os.killpg(process.pid, signal.SIGKILL)  # the runner and the stage's worker processes
    process.wait()
    # the lock holds only simulate's mark of having started: nothing taken as done
    killed = lock(tmp_path, "datasets/sim")
    assert set(killed) == {"simulate"} and "fingerprint" not in killed["simulate"]
    result = run("demo.toml", tmp_path, *sets(TINY_DEMO), "--until", "label")
    assert result.returncode == 0, result.stderr
    assert "[1/3] simulate: running (did not finish: stopped or killed)" in result.stdout
    assert "[3/3] label: ran in" in result.stdout
    after = lock(tmp_path, "datasets/sim")
    for stage in ("simulate", "extract", "label"):  # byte-identical to the uninterrupted run
        assert after[stage]["output_digest"] == reference[stage]["output_digest"], stage


def test_a_failing_stage_keeps_the_stages_before_it_and_the_next_run_resumes(tmp_path):
    bad = run("demo.toml", tmp_path, *sets([*TINY_DEMO, "label.paint=nosuch"]),
              "--until", "label")
    # the stages' progress bars go to stderr too: the error is its last line, and the only one
    assert bad.returncode == 2 and "Traceback" not in bad.stderr
    errors = [line for line in bad.stderr.splitlines() if "error:" in line]
    assert len(errors) == 1 and errors[0].startswith("paintlabel: error:")
    assert "nosuch" in errors[0] and bad.stderr.rstrip().endswith(errors[0])
    stages = lock(tmp_path, "datasets/sim")
    assert {name for name, entry in stages.items() if "fingerprint" in entry} == {
        "simulate", "extract"}
    assert "nosuch" in stages["label"]["failed"]  # why it failed, not taken as done
    good = run("demo.toml", tmp_path, *sets(TINY_DEMO), "--until", "label")
    assert good.returncode == 0, good.stderr
    assert "[1/3] simulate: up to date" in good.stdout
    assert "[3/3] label: running (failed the last time)" in good.stdout


@pytest.mark.slow  # about a minute: training under torchrun and a grasp table
def test_the_paper_pipeline_with_tiny_settings(tmp_path):
    # blocks of 0.2 s without guards: 10 captures still give all three splits
    tiny = ["simulate.seconds=2", "simulate.keep='all'", "label.split.block_seconds=0.2",
            "label.split.guard_seconds=0.0", "train.epochs=1",
            "train.network.base_channels=4", "train.network.depth=2", "train.max_batches=1",
            "train.loader_workers=0", "train.rrd_captures=0", "train.torchrun=2"]
    for stage in ("eval-edges", "eval-corners", "eval-edges-oracle", "eval-corners-oracle"):
        tiny += [f"{stage}.{item}" for item in (*TINY_EVAL, "methods='ours'")]
    # up to the first grasp table (the other three are the same stage with other settings:
    # their plan is checked by the dry run)
    result = run("paper.toml", tmp_path, *sets(tiny), "--until", "eval-edges")
    assert result.returncode == 0, result.stderr
    assert "pipeline: 5 stage(s) ran" in result.stdout
    assert "(2 processes under torchrun)" in result.stdout
    run_folder = tmp_path / "datasets/paper/runs/cpu"
    manifest = json.loads((tmp_path / "datasets/paper/eval/eval-edges/eval.json").read_text())
    assert manifest["settings"]["segmenter"] == str(Path("datasets/paper/runs/cpu"))
    assert run_folder.is_dir()
    assert "# Grasp evaluation: edges" in result.stdout
    plan = run("paper.toml", tmp_path, *sets(tiny), "--dry-run")
    assert plan.stdout.count(": up to date") == 5
    for stage in ("eval-corners", "eval-edges-oracle", "eval-corners-oracle"):
        assert f"{stage}: would run (never ran)" in plan.stdout


@pytest.mark.slow  # half a minute: extract, label twice, train, predict
def test_the_real_pipeline_on_a_recording_given_on_the_command_line(make_recording, tmp_path):
    pytest.importorskip("torch")
    recording = make_recording("cloth", captures=24, depth_mode="NFOV_UNBINNED")
    tiny = [f"extract.recording='{recording}'", "label.split.block_seconds=0.05",
            "label.split.guard_seconds=0.0", "train.epochs=1",
            "train.network.base_channels=4", "train.network.depth=2", "train.max_batches=1",
            "train.loader_workers=0", "train.rrd_captures=0"]
    result = run("real.toml", tmp_path, *sets(tiny))
    assert result.returncode == 0, result.stderr
    for stage in ("extract", "label-preview", "label", "train", "predict"):
        assert f"{stage}: ran in" in result.stdout
    assert list((tmp_path / "datasets/real/labels-preview").glob("*.png"))
    assert (tmp_path / "datasets/real/predict/predictions.jsonl").is_file()


@pytest.mark.parametrize("text, fragment", [
    ('[simulate]\nseconds = 1\n[fold]\nx = 1\n', "unknown stage kind 'fold'"),
    ('[simulate]\nsecond = 1\n', "unknown key 'simulate.second'"),
    ('[label]\nframes = ["stage:extract"]\n[extract]\nrecording = "stage:label"\n', "cycle"),
    ('[extract]\nrecording = "missing.mkv"\n', "missing.mkv does not exist"),
    ('[train]\ndataset = "stage:labels"\n', "no stage 'labels'"),
    ('workspace = "w"\nseed = 3\n', "a stage must be a table"),
])
def test_bad_pipeline_files_are_one_line_and_run_nothing(tmp_path, text, fragment):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    line = assert_clean_error(run_cli("run", path, cwd=tmp_path), fragment)
    assert "bad.toml" in line
    assert not (tmp_path / "datasets").exists() and not (tmp_path / "w").exists()


def test_unknown_until_or_force_stage_and_a_missing_file(tmp_path):
    assert_clean_error(run("demo.toml", tmp_path, "--until", "train", "--dry-run"),
                       "no stage 'train'")
    assert_clean_error(run_cli("run", tmp_path / "none.toml", cwd=tmp_path), "none.toml")
