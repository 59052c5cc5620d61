"""The commands are wired: ``paintlabel import authors`` and ``paintlabel export-dataset`` run
as a user types them, take ``--config``, and say what they did in one line."""

from __future__ import annotations

from tests.helpers import assert_clean_error, run_cli
from tests.label.authors.folders import folder_bytes, write_authors_folder


def test_the_commands_are_listed_and_have_help():
    listed = run_cli("--help", env={"COLUMNS": "200"})
    assert listed.returncode == 0 and "import" in listed.stdout
    assert "export-dataset" in listed.stdout
    group = run_cli("import", "--help", env={"COLUMNS": "200"})
    assert group.returncode == 0 and "authors" in group.stdout
    result = run_cli("import", "authors", "--help", env={"COLUMNS": "200"})
    assert result.returncode == 0
    assert all(option in result.stdout for option in ("--out", "--name", "--overwrite",
                                                       "--config"))
    result = run_cli("export-dataset", "--help", env={"COLUMNS": "200"})
    assert result.returncode == 0 and "--layout" in result.stdout


def test_import_then_export_from_the_command_line(tmp_path):
    write_authors_folder(tmp_path / "theirs", ids=range(12))
    result = run_cli("import", "authors", tmp_path / "theirs", "--out", tmp_path / "labels")
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("imported 12 captures") and "train 8, validation 2, " \
        "test 2" in result.stdout
    result = run_cli("export-dataset", tmp_path / "labels", "--layout", "authors", "--out",
                     tmp_path / "back")
    assert result.returncode == 0 and result.stderr == "", result.stderr
    assert "exported 12 captures" in result.stdout and "ids their capture_index" in result.stdout
    assert folder_bytes(tmp_path / "back") == folder_bytes(tmp_path / "theirs")


def test_settings_come_from_a_config_file_and_typed_options_win(tmp_path):
    write_authors_folder(tmp_path / "theirs", ids=range(6))
    settings = tmp_path / "import.toml"
    settings.write_text(f'folder = "{tmp_path / "theirs"}"\nout = "{tmp_path / "a"}"\n'
                        'name = "fromfile"\n')
    result = run_cli("import", "authors", "--config", settings, "--out", tmp_path / "b")
    assert result.returncode == 0, result.stderr
    assert not (tmp_path / "a").exists() and (tmp_path / "b" / "data").is_dir()
    assert '"fromfile"' in (tmp_path / "b" / "meta" / "info.json").read_text()
    settings.write_text("bogus = 1\n")
    assert_clean_error(run_cli("import", "authors", "--config", settings), str(settings),
                       "unknown key 'bogus'")


def test_the_labels_view_of_an_imported_dataset_says_what_it_lacks(tmp_path):
    write_authors_folder(tmp_path / "theirs", ids=range(6))
    run_cli("import", "authors", tmp_path / "theirs", "--out", tmp_path / "labels")
    result = run_cli("view", tmp_path / "labels", "--save", tmp_path / "v.rrd")
    assert_clean_error(result, "recording 'theirs' has no calibration")
