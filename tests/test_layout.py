"""The house rules of the source tree, checked so they stay true: no import cycles (function-
level imports included), lower layers never import stages, bench/ uses public names only,
and nothing cites files a user's clone does not have."""

from __future__ import annotations

import ast
import re
import subprocess
from pathlib import Path

from tests.conftest import REPO

PACKAGES = ("paintlabel", "schemas", "sim_robot")
STAGES = ("paintlabel.simulate", "paintlabel.extract", "paintlabel.label", "paintlabel.train",
          "paintlabel.predict", "paintlabel.grasp", "paintlabel.cli")
LOWER_LAYERS = ("paintlabel.k4a", "paintlabel.io", "paintlabel.calibration", "schemas",
                "sim_robot")


def modules() -> dict[str, Path]:
    found = {}
    for package in PACKAGES:
        for path in (REPO / package).rglob("*.py"):
            parts = path.relative_to(REPO).with_suffix("").parts
            found[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return found


def imports_of(name: str, path: Path, known: dict[str, Path]) -> set[str]:
    """Every module of ours that ``name`` imports, anywhere in its body."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    targets = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            candidates = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*parts, base] if base else parts)
            candidates = [base, *(f"{base}.{alias.name}" for alias in node.names)]
        else:
            continue
        for candidate in candidates:
            while candidate and candidate not in known:
                candidate = candidate.rpartition(".")[0]
            if candidate and candidate != name and not name.startswith(candidate + "."):
                targets.add(candidate)
    return targets


def graph() -> dict[str, set[str]]:
    known = modules()
    return {name: imports_of(name, path, known) for name, path in known.items()}


def test_there_is_no_import_cycle():
    edges = graph()
    cycles = []
    state: dict[str, int] = {}  # 1 on the stack, 2 done

    def visit(node: str, stack: list[str]) -> None:
        state[node] = 1
        stack.append(node)
        for target in sorted(edges[node]):
            if state.get(target) == 1:
                cycles.append(stack[stack.index(target):] + [target])
            elif target not in state:
                visit(target, stack)
        stack.pop()
        state[node] = 2

    for node in sorted(edges):
        if node not in state:
            visit(node, [])
    assert cycles == [], " ; ".join(" -> ".join(cycle) for cycle in cycles)


def test_lower_layers_never_import_a_stage():
    upward = sorted((module, target) for module, targets in graph().items()
                    for target in targets
                    if module.startswith(LOWER_LAYERS) and target.startswith(STAGES))
    assert upward == []
    # the contracts need nothing from paintlabel, and the file formats nothing from the sim
    edges = graph()
    assert not [t for m, ts in edges.items() if m.startswith("schemas") for t in ts
                if t.startswith("paintlabel")]
    assert not [t for m, ts in edges.items() if m.startswith(("paintlabel.k4a", "paintlabel.io"))
                for t in ts if t.startswith("sim_robot")]
    # sim_robot may use the calibration and the error type (its README says so), nothing else
    allowed = ("paintlabel.calibration", "paintlabel.errors")
    assert not [t for m, ts in edges.items() if m.startswith("sim_robot") for t in ts
                if t.startswith("paintlabel") and not t.startswith(allowed)]


def test_benchmarks_use_public_names_only():
    private = []
    for path in sorted((REPO / "bench").glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if (isinstance(node, ast.ImportFrom) and node.module and not node.level
                    and node.module.split(".")[0] in PACKAGES):
                private += [f"{path.name}: {node.module}.{alias.name}"
                            for alias in node.names if alias.name.startswith("_")]
    assert private == []


def test_no_file_cites_what_a_clone_does_not_have():
    tracked = subprocess.run(["git", "ls-files"], cwd=REPO, capture_output=True, text=True,
                             check=True).stdout.split()
    outside = re.compile(r"\.\./shared|shared/DESIGN|shared/fixtures|DESIGN\.md")
    offenders = [name for name in tracked
                 if name.endswith((".py", ".md", ".toml", ".txt", ".cfg"))
                 and name != "tests/test_layout.py"
                 and outside.search((REPO / name).read_text(errors="replace"))]
    assert offenders == []
