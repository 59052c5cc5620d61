from paintlabel import __version__
from tests.extract.helpers import run_cli


def test_help_lists_only_implemented_commands():
    result = run_cli("--help")
    assert result.returncode == 0
    # commands of later issues do not exist yet: no placeholders
    commands = {line.split()[1] for line in result.stdout.splitlines()
                if line.startswith("│ ") and len(line.split()) > 2}
    assert {"extract", "simulate", "label", "grasp", "train", "predict", "export"} <= commands
    for later in ("eval-grasp", "view", "run"):
        assert later not in commands


def test_version():
    result = run_cli("--version")
    assert result.returncode == 0 and result.stdout.strip() == f"paintlabel {__version__}"


def test_unknown_command_is_a_usage_error():
    result = run_cli("frobnicate")
    assert result.returncode == 2 and "Traceback" not in result.stderr
