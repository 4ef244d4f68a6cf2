"""The layers keep to themselves: the analysis speaks no command-line words, the reports compute
no kinematics, no module imports another's private names, the examples use only the public API,
and every closed set of words is one enumeration used by the spec, the command line and the
analysis."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from preloadcli.cli import app
from preloadcli.spec import Spec
from preloadcli.vocabulary import BatchMode, Method, Objective, PlotFormat, PsiMode, VertexMap
from tests.conftest import ROOT, SPECS

PACKAGE = ROOT / "preloadcli"
#: An option of the command line inside a text: ``--monte-carlo`` (not ``-epsilon``).
CLI_WORD = re.compile(r"(?<![\w-])--[a-z][a-z-]*")
runner = CliRunner()


def _modules(folder: Path) -> list[Path]:
    return sorted(folder.rglob("*.py"))


def _strings(path: Path) -> list[tuple[int, str]]:
    """The string constants of a module (f-string parts included), docstrings left out."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    docstrings = {
        id(node.body[0].value)
        for node in ast.walk(tree)
        if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef)
        and node.body
        and isinstance(node.body[0], ast.Expr)
        and isinstance(node.body[0].value, ast.Constant)
    }
    return [
        (node.lineno, node.value)
        for node in ast.walk(tree)
        if isinstance(node, ast.Constant)
        and isinstance(node.value, str)
        and id(node) not in docstrings
    ]


@pytest.mark.parametrize(
    "path",
    _modules(PACKAGE / "analysis") + _modules(PACKAGE / "solvers") + _modules(PACKAGE / "tasks"),
    ids=lambda p: p.relative_to(PACKAGE).as_posix(),
)
def test_the_analysis_speaks_no_command_line_words(path: Path) -> None:
    found = [(line, text) for line, text in _strings(path) if CLI_WORD.search(text)]
    assert found == [], f"{path.name}: command-line options in messages: {found}"


@pytest.mark.parametrize("path", _modules(PACKAGE / "reports"), ids=lambda p: p.name)
def test_the_reports_compute_no_kinematics(path: Path) -> None:
    """Reports import nothing of the core: what they draw or print comes from the analysis."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    imported = [
        node.module or "" for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)
    ] + [
        alias.name
        for node in ast.walk(tree)
        if isinstance(node, ast.Import)
        for alias in node.names
    ]
    assert [name for name in imported if name.startswith("preloadcli.core")] == []


@pytest.mark.parametrize("path", _modules(PACKAGE), ids=lambda p: p.relative_to(PACKAGE).as_posix())
def test_no_private_name_is_imported_across_modules(path: Path) -> None:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    private = [
        f"{node.module}.{alias.name}"
        for node in ast.walk(tree)
        if isinstance(node, ast.ImportFrom)
        for alias in node.names
        if alias.name.startswith("_") and not alias.name.startswith("__")
    ]
    assert private == []


@pytest.mark.parametrize("path", sorted((ROOT / "examples").glob("*.py")), ids=lambda p: p.name)
def test_the_examples_use_only_the_public_api(path: Path) -> None:
    """An example imports ``preloadcli`` itself, never one of its modules."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names = [node.module or "" for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)] + [
        alias.name
        for node in ast.walk(tree)
        if isinstance(node, ast.Import)
        for alias in node.names
    ]
    ours = [name for name in names if name.startswith("preloadcli")]
    assert ours and all(name == "preloadcli" for name in ours), ours


@pytest.mark.parametrize(
    ("command", "option", "words"),
    [
        ("solve", "--method", Method),
        ("solve", "--objective", Objective),
        ("solve", "--psi", PsiMode),
        ("solve", "--plot-format", PlotFormat),
        ("stiffness", "--vertex-map", VertexMap),
        ("batch", "--mode", BatchMode),
    ],
)
def test_the_command_line_offers_the_vocabulary(command: str, option: str, words: type) -> None:
    """An option's choices, as ``--help`` lists them, are the enumeration's, in its order."""
    result = runner.invoke(app, [command, "--help"], env={"COLUMNS": "200"})
    assert result.exit_code == 0
    choices = "<" + "|".join(member.value for member in words) + ">"  # type: ignore[attr-defined]
    assert re.search(rf"{re.escape(option)} {re.escape(choices)}", result.stdout), result.stdout


@pytest.mark.parametrize(
    ("definition", "words"),
    [("Method", Method), ("Objective", Objective), ("PsiMode", PsiMode)],
)
def test_the_spec_schema_offers_the_vocabulary(definition: str, words: type) -> None:
    schema = Spec.model_json_schema()
    assert schema["$defs"][definition]["enum"] == [member.value for member in words]  # type: ignore[attr-defined]


def test_an_option_error_names_the_option_at_the_command_line() -> None:
    """The analysis names the parameter (``monte_carlo``); the command line, its option."""
    disk = SPECS / "wei-simaan-2010-disk.yaml"
    result = runner.invoke(
        app, ["check", str(disk), "--preloads", "1,1,1", "--monte-carlo", "100000"]
    )
    assert result.exit_code == 2
    assert result.stderr.startswith("error: --monte-carlo 100000: ")
    assert "analysis.max_poses" in result.stderr
    result = runner.invoke(app, ["check", str(SPECS / "wei-simaan-2010-path.yaml")])
    assert result.exit_code == 2 and "--preloads" in result.stderr


#: What the core must never load: the spec's and the command line's libraries, and plotting.
HEAVY = ("pydantic", "yaml", "typer", "rich", "matplotlib")


def test_the_core_loads_no_library_of_the_layers_above_it() -> None:
    """Every module of preloadcli.core imported in a fresh interpreter: none of pydantic, yaml,
    typer, rich or matplotlib is loaded, and no preloadcli module outside the core but the two
    leaves every layer shares (the vocabulary's enumerations and the error types)."""
    import subprocess
    import sys

    modules = sorted(
        ".".join(path.relative_to(ROOT).with_suffix("").parts)
        for path in (PACKAGE / "core").rglob("*.py")
        if path.name != "__init__.py"
    )
    code = (
        "import sys\n"
        + "".join(f"import {name}\n" for name in modules)
        + "print('\\n'.join(sorted(sys.modules)))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    loaded = done.stdout.split()
    heavy = [m for m in loaded if m.split(".")[0] in HEAVY]
    above = [
        m
        for m in loaded
        if m.startswith("preloadcli.")
        and not m.startswith("preloadcli.core")
        and m not in ("preloadcli.vocabulary", "preloadcli.errors")
    ]
    assert len(modules) > 20
    assert heavy == [] and above == [], (heavy, above)


def _imports(path: Path, module: str, known: set[str]) -> set[str]:
    """The preloadcli modules a module imports anywhere in it (functions included; not under
    ``if TYPE_CHECKING``, which runs no import)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    skipped = {
        id(node)
        for block in ast.walk(tree)
        if isinstance(block, ast.If) and "TYPE_CHECKING" in ast.unparse(block.test)
        for node in ast.walk(block)
    }
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(tree):
        if id(node) in skipped:
            continue
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(parts + ([node.module] if node.module else []))
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                found.add(sub if sub in known else base)
    return {name for name in found if name in known and name != module}


def test_no_module_imports_itself_through_others() -> None:
    """The import graph of preloadcli (imports inside functions included) has no cycle."""
    paths = {
        ".".join(p.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__"): p
        for p in PACKAGE.rglob("*.py")
    }
    known = set(paths)
    graph = {name: _imports(path, name, known) for name, path in paths.items()}
    cycles: list[list[str]] = []
    state: dict[str, int] = {}  # 1: on the current path, 2: done

    def visit(name: str, trail: list[str]) -> None:
        state[name] = 1
        for other in sorted(graph[name]):
            if state.get(other) == 1:
                cycles.append(trail[trail.index(other) :] + [name, other])
            elif other not in state:
                visit(other, trail + [name] if trail and trail[-1] != name else [*trail, name])
        state[name] = 2

    for name in sorted(graph):
        if name not in state:
            visit(name, [])
    assert cycles == []


#: Packages the architecture page leaves out of its picture: every layer may use them.
EVERYWHERE = {"errors", "vocabulary", "__init__", "__main__", "__version__"}


def _layer(module: str) -> str:
    """``preloadcli.core.kernel`` -> ``core``, ``preloadcli.api`` -> ``api``."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def test_the_architecture_page_draws_the_imports_between_the_layers() -> None:
    """docs/architecture.md's picture has an arrow exactly where a module of one layer imports
    one of another (the page is kept up to date by this test), and the layers it draws are
    stacked: no import runs upwards (the picture has no cycle)."""
    page = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    drawn = set(re.findall(r"^\s+(\w+) --> (\w+)$", page, flags=re.M))
    paths = {
        ".".join(p.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__"): p
        for p in PACKAGE.rglob("*.py")
    }
    known = set(paths)
    actual = {
        (_layer(name), _layer(other))
        for name, path in paths.items()
        for other in _imports(path, name, known)
    }
    actual = {(a, b) for a, b in actual if a != b and not {a, b} & EVERYWHERE}
    assert sorted(actual - drawn) == [], "imports between layers the page does not draw"
    assert sorted(drawn - actual) == [], "arrows on the page that no import makes"
    below: dict[str, set[str]] = {}
    for a, b in sorted(drawn):
        below.setdefault(a, set()).add(b)

    def reaches(start: str, goal: str, seen: frozenset[str] = frozenset()) -> bool:
        return any(
            nxt == goal or (nxt not in seen and reaches(nxt, goal, seen | {nxt}))
            for nxt in below.get(start, ())
        )

    assert [layer for layer in below if reaches(layer, layer)] == []


@pytest.mark.parametrize(
    ("package", "names"),
    [("preloadcli", "__all__"), ("preloadcli.analysis", "__all__"),
     ("preloadcli.analysis.certification", "_CERTIFIER_NAMES")],
)  # fmt: skip
def test_every_name_imported_on_first_use_is_there(package: str, names: str) -> None:
    """The modules that import their names when first asked for (a module ``__getattr__``, so
    that a command imports only what it runs) offer every name they list, each from the module
    their table names."""
    import importlib

    module = importlib.import_module(package)
    listed = list(getattr(module, names))
    lazy = getattr(module, "_LAZY", getattr(module, "_CERTIFIER_NAMES", {}))
    assert set(lazy) <= set(listed), "a name imported on first use that the module does not list"
    for name in listed:
        value = getattr(module, name)
        if name in lazy:
            assert value is getattr(importlib.import_module(lazy[name]), name), name
