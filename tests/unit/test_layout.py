"""The shape of the code: no import cycle among the project's modules (imports inside functions count, and so
does the parent package's ``__init__`` that importing a module runs), the one-way layers of ``poet.LAYERS``, the
analysis package's one-way chain, every module importable first in a fresh interpreter, imports inside functions
only where they put off a heavy library, the command line's back-ends imported when a command runs, ``poet --help``
without PyBullet or Ray, no function of the product code longer than 100 lines, and the parser's commands (each one's
--help: tests/integration/test_cli.py)."""

import ast
import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from tests.helpers import ROOT, shared_fixture

PACKAGES = ("poet", "envs", "policies", "terrains")
ANALYSIS_CHAIN = ("statistics", "metrics", "runs", "archives", "curves", "comparisons", "plots")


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


def runtime_nodes(tree: ast.AST):
    """Every node of ``tree`` but those under ``if TYPE_CHECKING:`` (imports for annotations, never run)."""
    for node in ast.iter_child_nodes(tree):
        if isinstance(node, ast.If) and getattr(node.test, "id", getattr(node.test, "attr", None)) == "TYPE_CHECKING":
            yield from (n for child in node.orelse for n in [child, *runtime_nodes(child)])
            continue
        yield node
        yield from runtime_nodes(node)


def imports_of(name: str, path: Path, modules: dict) -> set[str]:
    """The project modules that ``name`` imports anywhere in its file, inside functions too, with the packages
    above each (importing ``a.b.c`` runs ``a/__init__`` and ``a/b/__init__`` first), but for ``name``'s own."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    own = {".".join(name.split(".")[:i]) for i in range(1, name.count(".") + 1)}
    found = set()
    if path.suffix != ".py":
        return found
    for node in runtime_nodes(ast.parse(path.read_text())):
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
            while target and target != name and target not in own:
                found.add(target)
                target = target.rpartition(".")[0]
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


def test_the_graph_counts_parent_packages_and_skips_annotation_imports(tmp_path):
    (tmp_path / "a.py").write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    import p.q\n"
                                   "import p.r.s\n")
    modules = {"a": tmp_path / "a.py", "p": tmp_path, "p.q": tmp_path, "p.r": tmp_path, "p.r.s": tmp_path}
    assert imports_of("a", tmp_path / "a.py", modules) == {"p", "p.r", "p.r.s"}


def test_no_import_cycle_among_the_project_modules():
    graph = import_graph()
    assert len(graph) > 80 and "poet.curricula.engine.loop" in graph["poet.cli.runs"]  # the graph is read
    assert {"poet.curricula", "poet.curricula.engine"} <= graph["poet.cli.runs"]  # parent packages are edges
    cycle = find_cycle(graph)
    assert cycle is None, " -> ".join(cycle)


def layer_of(module: str) -> int:
    """The index in ``poet.LAYERS`` of the longest layer name that is ``module`` or a package above it."""
    from poet import LAYERS

    best = None
    for index, names in enumerate(LAYERS):
        for name in names:
            if (module == name or module.startswith(name + ".")) and (best is None or len(name) > len(best[1])):
                best = (index, name)
    assert best is not None, f"{module} is in no layer of poet.LAYERS"
    return best[0]


def test_layers_import_only_downwards():
    upward = []
    for name, imported in import_graph().items():
        if name == "policies._forward":
            continue
        mine = layer_of(name)
        upward += [f"{name} -> {other}" for other in sorted(imported) if layer_of(other) > mine]
    assert not upward, upward


def test_layer_of_takes_the_longest_name():
    assert layer_of("poet.curricula.engine.loop") < layer_of("poet.curricula") < layer_of("poet.curricula.teachers")
    assert layer_of("poet") < layer_of("terrains.generate") < layer_of("poet.cli.runs")


# Third-party libraries that a command may not need and that take a tenth of a second or more to import
# (python -c "import time; t = time.perf_counter(); import pandas; print(time.perf_counter() - t)"): a module may
# import one of these, or a project module that loads one, inside the function that uses it.
HEAVY = ("pybullet", "ray", "pandas", "matplotlib", "scipy", "sklearn", "optuna", "tensorboardX", "rliable",
         "gymnasium", "PIL", "tqdm")


def function_imports(path: Path, is_module) -> list[tuple[int, str]]:
    """(line, module) of each import inside a function of ``path``; ``from a import b`` counts as importing
    ``a.b`` when that is a module (``is_module``), else ``a``."""
    found = set()
    for function in ast.walk(ast.parse(path.read_text())):
        if not isinstance(function, (ast.FunctionDef, ast.AsyncFunctionDef)):
            continue
        for node in ast.walk(function):
            if isinstance(node, ast.Import):
                found |= {(node.lineno, alias.name) for alias in node.names}
            elif isinstance(node, ast.ImportFrom):
                found |= {(node.lineno, f"{node.module}.{alias.name}" if is_module(f"{node.module}.{alias.name}")
                           else node.module) for alias in node.names}
    return sorted(found)


def _is_module(name: str) -> bool:
    import importlib.util

    try:
        return importlib.util.find_spec(name) is not None
    except (ImportError, ValueError):
        return False


def _fresh_import(name: str) -> dict:
    """Import ``name`` first in a new interpreter: whether it worked, and which of HEAVY it loaded."""
    script = (f"import json, sys\nimport {name}\n"
              f"print(json.dumps(sorted(h for h in {HEAVY!r} if h in sys.modules)))")
    done = subprocess.run([sys.executable, "-c", script], cwd=ROOT, capture_output=True, text=True,
                          env={**os.environ, "PYTHONWARNINGS": "ignore"})
    if done.returncode != 0:
        return {"error": (done.stderr.strip().splitlines() or [""])[-1]}
    return {"heavy": json.loads(done.stdout.strip().splitlines()[-1])}


@pytest.fixture(scope="module")
def fresh_imports(tmp_path_factory) -> dict:
    """Each product module, and each module imported inside a function, imported first in its own interpreter
    (made once for the test processes; see ``_fresh_import``)."""
    def make(folder):
        modules = project_modules()
        names = {n for n, p in modules.items() if p.suffix == ".py" and n != "poet.__main__"}
        names |= {target for p in modules.values() if p.suffix == ".py"
                  for _, target in function_imports(p, lambda m: m in modules or _is_module(m))}
        with ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
            found = dict(zip(sorted(names), pool.map(_fresh_import, sorted(names))))
        (folder / "imports.json").write_text(json.dumps(found))

    return json.loads((shared_fixture(tmp_path_factory, "fresh_imports", make) / "imports.json").read_text())


@pytest.mark.slow
def test_every_module_imports_first_in_a_fresh_interpreter(fresh_imports):
    names = [n for n, p in project_modules().items() if p.suffix == ".py" and n != "poet.__main__"]
    failed = [f"{name}: {fresh_imports[name]['error']}" for name in names if "error" in fresh_imports[name]]
    assert len(names) > 80 and not failed, failed


@pytest.mark.slow
def test_imports_inside_functions_only_put_off_a_heavy_library(fresh_imports):
    """Outside the command line, an import sits in a function only if it loads one of HEAVY that its module
    does not load anyway; anything else is imported at the top, where a reader looks for it."""
    modules = project_modules()
    needless = []
    for name, path in sorted(modules.items()):
        if path.suffix != ".py" or name.startswith("poet.cli") or name == "poet.__main__":
            continue
        mine = set(fresh_imports[name]["heavy"])
        for line, target in function_imports(path, lambda m: m in modules or _is_module(m)):
            if not set(fresh_imports[target].get("heavy", ())) - mine:
                needless.append(f"{path.relative_to(ROOT)}:{line}: {target}")
    assert sum(len(function_imports(p, _is_module)) for p in modules.values() if p.suffix == ".py") > 50
    assert not needless, needless


def test_the_command_line_imports_its_back_ends_when_a_command_runs():
    """poet.cli's modules import only the standard library and each other at their top, so that building the
    parser (``poet --help``) loads none of the back-ends; a handler imports what it runs."""
    at_top = []
    for name, path in project_modules().items():
        if not name.startswith("poet.cli"):
            continue
        for node in ast.parse(path.read_text()).body:
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module] if isinstance(node, ast.ImportFrom) else [])
            at_top += [f"{name}: {n}" for n in names if n.split(".")[0] not in sys.stdlib_module_names
                       and n != "poet.cli" and not n.startswith("poet.cli.")]
    assert not at_top, at_top


def test_a_needless_function_import_is_found(tmp_path):
    (tmp_path / "m.py").write_text("import json\n\ndef f():\n    import csv\n    from os import path\n"
                                   "    from json import loads\n    return csv, path, loads\n")
    assert function_imports(tmp_path / "m.py", _is_module) == [(4, "csv"), (5, "os.path"), (6, "json")]


def test_poet_help_loads_neither_pybullet_nor_ray():
    script = ("import sys\nfrom poet.cli import main\ntry:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
              "print(sorted(m for m in ('pybullet', 'ray', 'envs', 'poet.learner') if m in sys.modules))")
    done = subprocess.run([sys.executable, "-c", script], cwd=ROOT, capture_output=True, text=True, check=True)
    assert done.stdout.strip().splitlines()[-1] == "[]"


def test_the_analysis_package_is_a_one_way_chain():
    graph = import_graph()
    for index, module in enumerate(ANALYSIS_CHAIN):
        later = {f"poet.analysis.{m}" for m in ANALYSIS_CHAIN[index + 1:]}
        assert not graph[f"poet.analysis.{module}"] & later, module
    # The analysis reads run directories: it scores nothing itself and runs no episode.
    for module in ANALYSIS_CHAIN:
        assert not {m for m in graph[f"poet.analysis.{module}"] if m.startswith(("poet.learner", "envs"))}, module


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
PUBLIC_MODULES = {"poet.commands.evaluate", "poet.commands.tune", "poet.learner.rollout", "poet.learner.workers", "poet.commands.sweep", "poet.commands.robustness",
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


def test_every_experiment_shell_script_parses():
    """The experiments' scripts run for hours in the background: a syntax error found there costs a session."""
    import subprocess

    scripts = sorted((ROOT / "experiments").rglob("*.sh"))
    assert scripts
    for path in scripts:
        checked = subprocess.run(["bash", "-n", str(path)], capture_output=True, text=True)
        assert checked.returncode == 0, f"{path.relative_to(ROOT)}: {checked.stderr.strip()}"
