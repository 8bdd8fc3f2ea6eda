"""The shape of the code: no import cycle among the project's modules (imports inside functions count), the
analysis package's one-way chain, no function of the product code longer than 100 lines, and the parser's
commands (each one's --help: tests/integration/test_cli.py)."""

import ast
import sys
from pathlib import Path

from tests.helpers import ROOT

PACKAGES = ("poet", "envs", "policies", "terrains")
ANALYSIS_CHAIN = ("statistics", "metrics", "runs", "archives", "curves", "final_tests", "comparisons", "plots")


def project_modules() -> dict[str, Path]:
    """Every module of the product code by dotted name (a package by its own name)."""
    modules = {}
    for package in PACKAGES:
        for path in (ROOT / package).rglob("*.py"):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            modules[".".join(parts)] = path
        for path in (ROOT / package).rglob("*.c"):  # a compiled extension (policies._forward): a leaf
            modules[".".join(path.relative_to(ROOT).with_suffix("").parts)] = path
    return modules


def imports_of(name: str, path: Path, modules: dict) -> set[str]:
    """The project modules that ``name`` imports anywhere in its file, inside functions too."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    if path.suffix != ".py":
        return found
    for node in ast.walk(ast.parse(path.read_text())):
        targets = []
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1] + ([base] if base else []))
            targets = [f"{base}.{alias.name}" if f"{base}.{alias.name}" in modules else base for alias in node.names]
        for target in targets:
            while target and target not in modules:
                target = target.rpartition(".")[0]
            if target and target != name:
                found.add(target)
    return found


def import_graph() -> dict[str, set[str]]:
    modules = project_modules()
    return {name: imports_of(name, path, modules) for name, path in modules.items()}


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of ``graph`` as a list of modules, or None."""
    state, stack = {}, []

    def visit(node):
        state[node] = "open"
        stack.append(node)
        for other in sorted(graph.get(node, ())):
            if state.get(other) == "open":
                return stack[stack.index(other):] + [other]
            if other not in state:
                cycle = visit(other)
                if cycle:
                    return cycle
        state[node] = "done"
        stack.pop()
        return None

    sys.setrecursionlimit(max(sys.getrecursionlimit(), 10_000))
    for node in sorted(graph):
        if node not in state:
            cycle = visit(node)
            if cycle:
                return cycle
    return None


def test_find_cycle_finds_one_and_only_one_that_is_there():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]


def test_no_import_cycle_among_the_project_modules():
    graph = import_graph()
    assert len(graph) > 80 and "poet.curricula.engine.loop" in graph["poet.cli.runs"]  # the graph is read
    cycle = find_cycle(graph)
    assert cycle is None, " -> ".join(cycle)


def test_the_analysis_package_is_a_one_way_chain():
    graph = import_graph()
    for index, module in enumerate(ANALYSIS_CHAIN):
        later = {f"poet.analysis.{m}" for m in ANALYSIS_CHAIN[index + 1:]}
        assert not graph[f"poet.analysis.{module}"] & later, module
    # The library below the analysis reads only its leaf (the success rule), never runs or comparisons.
    for name, imported in graph.items():
        if name.startswith(("poet.curricula", "envs", "terrains", "policies")):
            assert {m for m in imported if m.startswith("poet.analysis")} <= {"poet.analysis.metrics"}, name


def test_no_function_of_the_product_code_is_longer_than_100_lines():
    long = []
    for name, path in project_modules().items():
        if path.suffix != ".py":
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and node.end_lineno - node.lineno >= 100:
                long.append(f"{name}.{node.name} ({node.end_lineno - node.lineno + 1} lines)")
    assert not long, long


def sub_commands() -> list[tuple[str, ...]]:
    """Every command and sub-command of ``poet``, from its parser."""
    import argparse

    from poet.cli import build_parser

    found = []

    def walk(parser, prefix):
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for name, child in action.choices.items():
                    found.append(prefix + (name,))
                    walk(child, prefix + (name,))

    walk(build_parser(), ())
    return found


def test_the_parser_has_every_command():
    names = {" ".join(command) for command in sub_commands()}
    assert {"run", "sweep", "status", "compare", "final-test", "plot compare", "bench policy", "terrain sample"} <= names


# What experiment scripts may import from the project: a package's exports (its __all__) and these modules,
# whose functions the docs name.
PUBLIC_MODULES = {"poet.evaluate", "poet.rollout", "poet.workers", "poet.sweep", "poet.robustness",
                  *(f"poet.analysis.{name}" for name in ANALYSIS_CHAIN)}
PUBLIC_PACKAGES = {"poet", "poet.analysis", "poet.curricula", "envs", "policies", "terrains"}


def test_experiment_scripts_use_only_the_public_api():
    import importlib

    public = PUBLIC_MODULES | PUBLIC_PACKAGES
    for path in sorted((ROOT / "experiments").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if not isinstance(node, ast.ImportFrom) or not node.module or node.module.split(".")[0] not in PACKAGES:
                continue
            where = f"{path.relative_to(ROOT)}:{node.lineno}: from {node.module}"
            assert node.module in public, f"{where}: not a public module"
            module = importlib.import_module(node.module)
            for alias in node.names:
                name = alias.name
                if node.module in PUBLIC_PACKAGES:
                    assert name in getattr(module, "__all__", ()) or f"{node.module}.{name}" in public, \
                        f"{where} import {name}: not exported"
                else:
                    assert hasattr(module, name) and not name.startswith("_"), f"{where} import {name}: not public"
