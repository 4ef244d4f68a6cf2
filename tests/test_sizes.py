"""Issue 22: no module of preloadcli/ over 800 lines, no function over 80 lines.

The code meets both. The lists below name what may exceed a limit and must stay empty unless a
reason is written beside an entry; a module or function not listed fails when it grows past its
limit, and a listed one fails once it meets its limit (strike it off then).
"""

from __future__ import annotations

import ast

from tests.conftest import ROOT

PACKAGE = ROOT / "preloadcli"
MAX_MODULE_LINES = 800
MAX_FUNCTION_LINES = 80

#: Modules still over the limit (issue 22: split them).
LONG_MODULES: set[str] = set()

#: Functions still over the limit, as ``module:function`` (issue 22: split them).
LONG_FUNCTIONS: set[str] = set()


def _sizes() -> tuple[dict[str, int], dict[str, int]]:
    """Lines of every module and of every function (nested ones included, decorators not)."""
    modules: dict[str, int] = {}
    functions: dict[str, int] = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        name = path.relative_to(PACKAGE).as_posix()
        text = path.read_text(encoding="utf-8")
        modules[name] = len(text.splitlines())
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                assert node.end_lineno is not None
                key = f"{name}:{node.name}"
                functions[key] = max(functions.get(key, 0), node.end_lineno - node.lineno + 1)
    return modules, functions


def test_no_module_grows_past_800_lines() -> None:
    modules, _ = _sizes()
    long = {name for name, lines in modules.items() if lines > MAX_MODULE_LINES}
    assert long - LONG_MODULES == set(), "modules over 800 lines: split them"
    assert LONG_MODULES - long == set(), "now within 800 lines: strike them off LONG_MODULES"


def test_no_function_grows_past_80_lines() -> None:
    _, functions = _sizes()
    long = {name for name, lines in functions.items() if lines > MAX_FUNCTION_LINES}
    assert long - LONG_FUNCTIONS == set(), "functions over 80 lines: split them"
    assert LONG_FUNCTIONS - long == set(), "now within 80 lines: strike them off LONG_FUNCTIONS"
