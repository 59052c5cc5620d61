from paintlabel import __version__
from tests.helpers import run_cli


def test_help_lists_only_implemented_commands():
    result = run_cli("--help")
    assert result.returncode == 0
    commands = {line.split()[1] for line in result.stdout.splitlines()
                if line.startswith("│ ") and len(line.split()) > 2}
    assert {"extract", "simulate", "label", "grasp", "train", "predict", "export",
            "eval-grasp", "run", "view"} <= commands


def test_version():
    result = run_cli("--version")
    assert result.returncode == 0 and result.stdout.strip() == f"paintlabel {__version__}"


def test_unknown_command_is_a_usage_error():
    result = run_cli("frobnicate")
    assert result.returncode == 2 and "Traceback" not in result.stderr


def test_usage_errors_are_one_line_with_exit_code_2():
    for args, fragment in ((("frobnicate",), "No such command 'frobnicate'"),
                           (("label", "--engine", "spark"), "'spark' is not one of 'local', 'ray'"),
                           (("train", "--epochs", "many"), "Invalid value for '--epochs'"),
                           (("simulate", "--bogus"), "No such option: --bogus")):
        result = run_cli(*args)
        lines = [line for line in result.stderr.splitlines() if line.strip()]
        assert result.returncode == 2 and len(lines) == 1, result.stderr
        assert lines[0].startswith("paintlabel: error: ") and fragment in lines[0], lines[0]


def test_help_keeps_the_install_extra_in_brackets():
    result = run_cli("label", "--help", env={"COLUMNS": "300"})
    assert result.returncode == 0 and "pip install 'paintlabel[ray]'" in result.stdout
