"""The layer contract (docs/architecture.md), read from the sources with ``ast``.

* ``master/`` (FMI, SSP, runs, logs, campaigns) imports nothing of the application (``upset``),
  of ``analysis`` or of the units (``upset_*``), and names no unit or signal of the airplane;
* ``analysis/`` imports of the master only its log reader, and nothing of the application;
* nothing imports the command line (``upset.cli``) but its own entry points;
* the import graph of the three packages, function-local imports included, has no cycle, and
  function-local imports of the project's own modules appear only in the command line (which loads
  each command's modules on demand).
"""

from __future__ import annotations

import ast
import re
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("master", "upset", "analysis")
FIRST_PARTY = re.compile(r"^(master|upset|analysis)(\.|$)")
UNIT_PACKAGE = re.compile(r"^upset_[a-z]+")
CLI_ENTRY_POINTS = {"upset.cli", "upset.campaign.__main__"}
#: function-local imports kept on purpose, with the reason (none of them breaks a cycle: the graph
#: test includes them)
LAZY_IMPORTS = {
    ("master.campaign.backends", "master.campaign.dask_setup"): "imports distributed, an optional dependency",
}
#: words that belong to the airplane, never to the generic master (besides the unit names)
AIRPLANE_WORDS = ("alpha", "beta", "V_tas", "nz", "phi", "theta", "psi", "altitude", "airspeed", "stabilizer",
                  "elevator", "aileron", "rudder", "throttle", "flap", "flaps", "spoiler", "pedal", "pedals",
                  "washout", "hexapod", "aircraft", "airplane", "747", "boeing", "upset", "trim", "trimmed",
                  "scenario", "scenarios", "stall", "bank")


def _within(target: str, module: str) -> bool:
    return target == module or target.startswith(module + ".")


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def sources() -> dict[str, Path]:
    return {module_name(p): p for package in PACKAGES for p in sorted((ROOT / package).rglob("*.py"))}


def _resolve(node: ast.ImportFrom, module: str, is_package: bool) -> str:
    if node.level == 0:
        return node.module or ""
    base = module.split(".")
    base = base if is_package else base[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join([*base, node.module] if node.module else base)


def imports(path: Path, module: str) -> list[tuple[str, bool]]:
    """(imported module, imported inside a function) for every import of a source file."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found: list[tuple[str, bool]] = []

    def visit(node: ast.AST, local: bool) -> None:
        for child in ast.iter_child_nodes(node):
            inner = local or isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef)
            if isinstance(child, ast.Import):
                found.extend((alias.name, local) for alias in child.names)
            elif isinstance(child, ast.ImportFrom):
                target = _resolve(child, module, path.name == "__init__.py")
                found.append((target, local))
                found.extend((f"{target}.{alias.name}", local) for alias in child.names)
            visit(child, inner)

    visit(tree, False)
    return found


def first_party_graph() -> dict[str, set[str]]:
    """module -> the project modules it imports (names that are attributes, not modules, dropped)."""
    modules = sources()
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        targets = {t for t, _ in imports(path, name) if FIRST_PARTY.match(t)}
        graph[name] = {t for t in targets if t in modules and t != name}
    return graph


def test_the_master_imports_neither_the_application_nor_analysis_nor_the_units():
    offending = [(name, target) for name, path in sources().items() if name.startswith("master")
                 for target, _ in imports(path, name)
                 if target.split(".")[0] in ("upset", "analysis") or UNIT_PACKAGE.match(target)]
    assert offending == []


def _unit_names() -> list[str]:
    system = tomllib.loads((ROOT / "scenarios" / "systems" / "default_system.toml").read_text())
    return list(system["components"])


def test_the_master_names_no_unit_or_signal_of_the_airplane():
    words = [*_unit_names(), *AIRPLANE_WORDS]
    pattern = re.compile(r"(?<![A-Za-z0-9_])(" + "|".join(map(re.escape, words)) + r")(?![A-Za-z0-9_])",
                         re.IGNORECASE)
    hits = []
    for name, path in sources().items():
        if not name.startswith("master"):
            continue
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            hits += [f"{path.relative_to(ROOT)}:{number}: {m.group(0)!r} in {line.strip()!r}"
                     for m in pattern.finditer(line)]
    assert hits == []


def test_analysis_reads_logs_and_knows_nothing_else_of_the_master_or_the_application():
    allowed = {"master.logging"}
    offending = []
    for name, path in sources().items():
        if not name.startswith("analysis"):
            continue
        for target, _ in imports(path, name):
            head = target.split(".")[0]
            if head == "upset" or (head == "master" and not any(
                    target == a or target.startswith(a + ".") for a in allowed)):
                offending.append((name, target))
    assert offending == []


def test_only_the_entry_points_import_the_command_line():
    offending = [(name, target) for name, path in sources().items() if name not in CLI_ENTRY_POINTS
                 for target, _ in imports(path, name) if _within(target, "upset.cli")]
    assert offending == []


def test_function_local_imports_of_project_modules_only_in_the_command_line():
    offending = [(name, target) for name, path in sources().items() if name not in CLI_ENTRY_POINTS
                 for target, local in imports(path, name) if local and FIRST_PARTY.match(target)
                 and not any(name == m and _within(target, t) for m, t in LAZY_IMPORTS)]
    assert offending == []


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state and (found := visit(nxt)):
                return found
        state[node] = 2
        stack.pop()
        return None

    for node in sorted(graph):
        if node not in state and (found := visit(node)):
            return found
    return None


def _package_graph(graph: dict[str, set[str]]) -> dict[str, set[str]]:
    """Edges from a module to its targets, plus from a package to its modules' parents: importing
    ``a.b.c`` runs ``a/__init__`` and ``a/b/__init__`` first."""
    expanded = {name: set(targets) for name, targets in graph.items()}
    for name, targets in graph.items():
        for target in targets:
            parts = target.split(".")
            parents = (".".join(parts[:k]) for k in range(1, len(parts)))
            expanded[name].update(p for p in parents if p in graph)
    return {n: {t for t in ts if t != n and not n.startswith(t + ".")} for n, ts in expanded.items()}


def test_the_import_graph_has_no_cycle():
    assert _cycle(_package_graph(first_party_graph())) is None


def test_the_cycle_finder_finds_a_cycle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None


@pytest.mark.parametrize("module", ["master.runner", "master.campaign.engine", "upset.api",
                                    "analysis.report"])
def test_the_contract_sees_the_real_imports(module):
    """The graph is not empty by accident: known edges are found."""
    graph = first_party_graph()
    expected = {"master.runner": "master.ordering", "master.campaign.engine": "master.campaign.records",
                "upset.api": "upset.scenario_run", "analysis.report": "master.logging"}[module]
    assert expected in graph[module]
