"""``paintlabel label --engine ray`` where Ray is not installed (an optional extra): one line
saying how to install it, exit code 2, and no dataset or hidden partial folder left."""

from __future__ import annotations

from tests.helpers import assert_clean_error, blocked_import_env, run_cli


def test_engine_ray_without_ray_is_one_line_saying_how_to_install_it(make_frames, tmp_path):
    frames = make_frames("rec", captures=6)
    env = blocked_import_env(tmp_path / "no-ray", "ray")
    out = tmp_path / "ws" / "labels"
    result = run_cli("label", frames.parent, "--engine", "ray", "--out", out, env=env)
    assert_clean_error(result, "--engine ray needs Ray: pip install 'paintlabel[ray]'")
    assert not out.exists()
    assert sorted(p.name for p in out.parent.iterdir()) == ["frames"]  # no .labels.partial-*
    # the local engine, same environment: Ray is needed only where it is asked for
    result = run_cli("label", frames.parent, "--out", out, env=env)
    assert result.returncode == 0, result.stderr
    assert (out / "meta" / "info.json").is_file()
