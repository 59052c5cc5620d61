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
# every package of paintlabel in one layer: a layer imports only its own and those below
BASE = ("schemas", "paintlabel.errors")  # the contracts and the one error type
LOWER_LAYERS = ("paintlabel.k4a", "paintlabel.io", "paintlabel.calibration", "schemas",
                "sim_robot")
SHARED = ("paintlabel.config", "paintlabel.workspace",
          "paintlabel.provenance", "paintlabel.overlay", "paintlabel.models", "paintlabel.text",
          "paintlabel.rerun")
STAGE_PACKAGES = ("paintlabel.simulate", "paintlabel.extract", "paintlabel.label",
                  "paintlabel.train", "paintlabel.predict", "paintlabel.grasp",
                  "paintlabel.eval_grasp")
TOP = ("paintlabel.stages", "paintlabel.cli", "paintlabel.pipeline", "paintlabel.view",
       "paintlabel.__main__")
STAGES = (*STAGE_PACKAGES, *TOP)  # what a lower layer must never import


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


def package_of(module: str) -> str:
    """``paintlabel.label.stage`` -> ``paintlabel.label``; ``sim_robot.cloth`` -> ``sim_robot``;
    the root package's own module (``paintlabel``: its version) is its own package."""
    parts = module.split(".")
    return ".".join(parts[:2]) if parts[0] == "paintlabel" and len(parts) > 1 else parts[0]


def package_graph() -> dict[str, set[str]]:
    """Package A -> B when any module of A imports any module of B."""
    edges: dict[str, set[str]] = {}
    for module, targets in graph().items():
        source = package_of(module)
        edges.setdefault(source, set()).update(
            package_of(t) for t in targets if package_of(t) != source)
    return edges


def test_there_is_no_cycle_between_packages():
    edges = package_graph()
    reach: dict[str, set[str]] = {}

    def reachable(node: str, seen: set[str]) -> set[str]:
        for target in edges.get(node, ()):
            if target not in seen:
                seen.add(target)
                reachable(target, seen)
        return seen

    for node in edges:
        reach[node] = reachable(node, set())
    knots = sorted(node for node in edges if node in reach[node])
    assert knots == [], f"packages in a cycle: {', '.join(knots)}"


def test_every_package_has_a_layer_and_imports_only_downwards():
    lower = tuple(package for package in LOWER_LAYERS if package not in BASE)
    layers = [("base", BASE), ("lower", lower), ("shared", SHARED), ("stage", STAGE_PACKAGES),
              ("top", TOP)]
    rank = {package: number for number, (_, members) in enumerate(layers)
            for package in members}
    edges = package_graph()
    unplaced = sorted(p for p in edges if p not in rank and p != "paintlabel")
    assert unplaced == [], f"give these packages a layer in tests/test_layout.py: {unplaced}"
    upward = sorted(f"{source} -> {target}" for source, targets in edges.items()
                    for target in targets if source in rank and target in rank
                    and rank[target] > rank[source])
    assert upward == []


def test_every_stage_package_is_in_the_registry_and_follows_the_protocol():
    import dataclasses
    import importlib

    from paintlabel.stages import STAGES as REGISTRY

    assert sorted(stage.package for stage in REGISTRY) == sorted(STAGE_PACKAGES)
    for stage in REGISTRY:
        config = stage.config()
        assert dataclasses.is_dataclass(config), stage.name
        assert (REPO / stage.package.replace(".", "/") / "config.py").is_file(), stage.name
        module = importlib.import_module(f"{stage.package}.{stage.runner}")
        assert callable(module.run), f"{stage.name}: no run(config)"
        assert callable(stage.command()), f"{stage.name}: no CLI command"
        for field in (*stage.inputs, stage.output):
            assert field in {f.name for f in dataclasses.fields(config)}, (stage.name, field)
        if stage.pipeline:
            assert callable(getattr(config, "out_in", None)), f"{stage.name}: no out_in"
        for viewer in stage.viewer_list():
            assert viewer.write is not None or viewer.recording_of is not None, viewer.kind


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
