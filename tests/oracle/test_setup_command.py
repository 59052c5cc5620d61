"""The README's one test command, .ci/run and the oracle's skip message agree: the command
makes the SDK's side environment (sdk_env.SETUP) before it runs pytest, installs with the
tested constraints, and CI then runs the simulation tests perturbed and the slow tests."""

import re

from sim_robot.scene import PERTURB_ENV
from tests.oracle.sdk_env import REPO, SETUP


def readme_test_command() -> str:
    readme = (REPO / "README.md").read_text()
    match = re.search(r"\*\*One command sets up and runs the tests\*\*.*?```sh\n(.*?)\n```",
                      readme, re.S)
    assert match, "README has no test command block"
    return match.group(1).strip()


def test_ci_runs_exactly_the_readmes_command_which_sets_up_the_sdk():
    command = readme_test_command()
    ci = (REPO / ".ci" / "run").read_text().strip().splitlines()
    assert command in ci  # then only CI's own checks: the perturbed simulation tests, the slow
    after = [line for line in ci[ci.index(command) + 1:] if not line.startswith("#")]
    assert after == [f"{PERTURB_ENV}=1e-9 .venv/bin/pytest tests/sim_robot tests/eval_grasp",
                     ".venv/bin/pytest -m slow"]
    assert command.index(SETUP) < command.index(".venv/bin/pytest")
    assert f"`{SETUP}`" in (REPO / "README.md").read_text().replace("\n  ", " ")


def test_the_side_environment_is_not_committed():
    assert ".venv-k4a/" in (REPO / ".gitignore").read_text().splitlines()


def test_the_test_command_installs_what_was_tested():
    command = readme_test_command()
    assert "pip install -c constraints.txt -e '.[dev]'" in command
    pins = dict(line.split("==") for line in (REPO / "constraints.txt").read_text().splitlines()
                if line and not line.startswith("#"))
    for name in ("mujoco", "numpy", "torch", "onnxruntime", "opencv-python-headless"):
        assert name in pins, f"constraints.txt does not pin {name}"
    assert "numpy==1.26.4" in SETUP  # the SDK's side environment too
