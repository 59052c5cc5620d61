"""What a pipeline refuses before it runs anything: an input no stage writes (one line, also
under --dry-run), a stage whose extra is not installed, and replacing an output the pipeline
did not write (unless forced)."""

from __future__ import annotations

import json

from tests.helpers import assert_clean_error, blocked_import_env, run_cli


def test_an_extract_with_no_recording_and_no_simulate_is_one_line(tmp_path):
    pipeline = tmp_path / "p.toml"
    pipeline.write_text(f'workspace = "{tmp_path / "ws"}"\n[extract]\n[label]\n')
    for extra in ((), ("--dry-run",)):
        result = run_cli("run", pipeline, *extra, cwd=tmp_path)
        assert_clean_error(result, "extract has no recording")
    assert not (tmp_path / "ws").exists()


def test_a_stage_whose_extra_is_missing_is_named_before_anything_runs(tmp_path):
    recording = tmp_path / "take.mkv"
    recording.write_bytes(b"")
    pipeline = tmp_path / "p.toml"
    pipeline.write_text(f'workspace = "{tmp_path / "ws"}"\n[extract]\nrecording = '
                        f'"{recording}"\n[label]\n[train]\n')
    env = blocked_import_env(tmp_path / "blocked", "torch")
    for extra in (("--dry-run",), ()):
        result = run_cli("run", pipeline, *extra, cwd=tmp_path, env=env)
        assert_clean_error(result, "train needs torch: pip install 'paintlabel[train]'")
        assert "[1/3]" not in result.stdout  # nothing ran, not even extract
    assert not (tmp_path / "ws" / "frames").exists()


def test_an_output_the_pipeline_did_not_write_is_replaced_only_when_forced(tmp_path):
    workspace = tmp_path / "ws"
    made_by_hand = workspace / "recordings" / "sim.mkv"
    made_by_hand.parent.mkdir(parents=True)
    made_by_hand.write_bytes(b"a recording made stage by stage")
    pipeline = tmp_path / "p.toml"
    pipeline.write_text(f'workspace = "{workspace}"\n[simulate]\nseconds = 0.4\n')
    dry = run_cli("run", pipeline, "--dry-run", cwd=tmp_path)
    assert dry.returncode == 0, dry.stderr
    assert "[1/1] simulate: would stop (never ran, but its output" in dry.stdout
    assert "--force simulate replaces it" in dry.stdout
    refused = run_cli("run", pipeline, cwd=tmp_path)
    assert_clean_error(refused, "has no record of writing it")
    assert made_by_hand.read_bytes() == b"a recording made stage by stage"
    forced = run_cli("run", pipeline, "--force", "simulate", cwd=tmp_path)
    assert forced.returncode == 0, forced.stderr
    assert made_by_hand.read_bytes()[:4] == b"\x1a\x45\xdf\xa3"  # now the simulated Matroska
    entry = json.loads((workspace / "pipeline.lock.json").read_text())["stages"]["simulate"]
    assert "fingerprint" in entry
    again = run_cli("run", pipeline, cwd=tmp_path)  # its own output now: up to date
    assert again.returncode == 0 and "[1/1] simulate: up to date" in again.stdout


def test_a_stage_killed_midway_is_run_again_over_its_own_output(tmp_path):
    """The lock marks a stage as started before it runs: what a killed run left is the
    pipeline's own, so the next run replaces it without --force."""
    workspace = tmp_path / "ws"
    left = workspace / "recordings" / "sim.mkv"
    left.parent.mkdir(parents=True)
    left.write_bytes(b"half a recording")
    (workspace / "pipeline.lock.json").write_text(json.dumps(
        {"stages": {"simulate": {"output": str(left), "started": True}}, "digests": {}}))
    pipeline = tmp_path / "p.toml"
    pipeline.write_text(f'workspace = "{workspace}"\n[simulate]\nseconds = 0.4\n')
    dry = run_cli("run", pipeline, "--dry-run", cwd=tmp_path)
    assert "[1/1] simulate: would run (did not finish: stopped or killed)" in dry.stdout
    result = run_cli("run", pipeline, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert left.read_bytes()[:4] == b"\x1a\x45\xdf\xa3"
