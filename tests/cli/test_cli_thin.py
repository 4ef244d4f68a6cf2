"""The command line is a thin shell: small commands that parse, call preloadcli.commands and
render, and that decide on typed notes and failure reasons, never on the words of a message."""

from __future__ import annotations

import ast
import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from preloadcli import analysis
from preloadcli.cli import app
from preloadcli.spec import load_spec
from preloadcli.vocabulary import FailureReason, NoteSeverity
from tests.conftest import ROOT, SPECS

CLI = ROOT / "preloadcli" / "cli"
PATH_SPEC = SPECS / "wei-simaan-2010-path.yaml"
runner = CliRunner()

#: The issue's bounds: a command of about 40-50 lines (its options and --help text included,
#: which are its signature and docstring), no function over 80 lines, no module over 800.
MAX_COMMAND_LINES = 60
MAX_FUNCTION_LINES = 80
MAX_MODULE_LINES = 800


def _functions(path: Path) -> list[ast.FunctionDef]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    return [node for node in ast.walk(tree) if isinstance(node, ast.FunctionDef)]


def _is_command(function: ast.FunctionDef) -> bool:
    return any("app.command" in ast.unparse(decorator) for decorator in function.decorator_list)


def _lines(node: ast.AST) -> int:
    assert node.end_lineno is not None
    return node.end_lineno - node.lineno + 1  # type: ignore[attr-defined]


@pytest.mark.parametrize("path", sorted(CLI.glob("*.py")), ids=lambda p: p.name)
def test_the_command_line_modules_are_small(path: Path) -> None:
    assert len(path.read_text(encoding="utf-8").splitlines()) <= MAX_MODULE_LINES
    long = [(f.name, _lines(f)) for f in _functions(path) if _lines(f) > MAX_FUNCTION_LINES]
    assert long == []
    commands = [(f.name, _lines(f)) for f in _functions(path) if _is_command(f)]
    assert [c for c in commands if c[1] > MAX_COMMAND_LINES] == []


def test_every_command_is_measured() -> None:
    """The size test above sees every command of ``preload --help``."""
    found = {
        function.name
        for path in CLI.glob("*.py")
        for function in _functions(path)
        if _is_command(function)
    }
    assert found == {
        "solve", "check", "statics", "stiffness", "batch", "sweep", "synthesize", "init_spec",
        "schema",
    }  # fmt: skip


#: The one place of the command line that still reads a message's start: whether an error's
#: message names the spec file or an option already, before the spec's name is prefixed.
READS_A_MESSAGE = {("app.py", "_about")}


@pytest.mark.parametrize("path", sorted(CLI.glob("*.py")), ids=lambda p: p.name)
def test_the_command_line_decides_on_no_words(path: Path) -> None:
    """No ``startswith``/``endswith`` or ``"..." in text`` on a message: a note's or a reason's
    kind is a type (NoteSeverity, FailureReason), a file's kind its suffix."""
    found = []
    for function in _functions(path):
        if (path.name, function.name) in READS_A_MESSAGE:
            continue
        for node in ast.walk(function):
            if (
                isinstance(node, ast.Call)
                and isinstance(node.func, ast.Attribute)
                and node.func.attr in ("startswith", "endswith")
            ):
                found.append((function.name, ast.unparse(node)))
            if (
                isinstance(node, ast.Compare)
                and isinstance(node.left, ast.Constant)
                and isinstance(node.left.value, str)
                and any(isinstance(op, ast.In | ast.NotIn) for op in node.ops)
            ):
                found.append((function.name, ast.unparse(node)))
    assert found == []


def test_the_reasons_of_a_verdict_carry_their_kinds() -> None:
    """The 2 mm circle's preloads on the 10 mm path (Fig. 9): backlash at actuators 1 and 2,
    the first reason and of kind backlash; every reason has its kind."""
    loaded = load_spec(PATH_SPEC)
    design = analysis.preloads_from_text("0.5611,0.5992,0.6367")
    verdict = analysis.check(loaded, design, certify=False).verdict
    assert len(verdict.reason_kinds) == len(verdict.reasons) >= 1
    assert verdict.reason_kinds[0] is FailureReason.backlash
    assert "actuator(s) 1, 2" in verdict.reasons[0]


def test_a_check_says_each_backlash_once() -> None:
    """The per-actuator lines stand for the backlash reason, which is not repeated; the
    reasons of other kinds are said."""
    result = runner.invoke(
        app, ["check", str(PATH_SPEC), "-p", "0.5611,0.5992,0.6367", "--no-certify"]
    )
    assert result.exit_code == 1
    lines = result.stderr.splitlines()
    assert [line.split(":")[0] for line in lines] == ["backlash possible"] * 2
    assert not any(line.startswith("the design does not pass") for line in lines)


def test_a_check_repeats_its_warnings_and_not_its_information(tmp_path: Path) -> None:
    """A solve report of other springs (the stiffness spec's, checked on the path spec): its
    preloads are checked with a warning (a note of severity warning, on stderr as the report
    words it); a workspace's note of its grid is information, in the report only."""
    other = SPECS / "wei-simaan-2010-stiffness.yaml"
    solved = runner.invoke(app, ["solve", str(other), "--no-certify", "-f", "json"])
    assert solved.exit_code == 0, solved.stderr
    report = tmp_path / "solve.json"
    report.write_text(solved.stdout, encoding="utf-8")
    loaded = load_spec(PATH_SPEC)
    result = analysis.check(loaded, analysis.preloads_from_report(report), certify=False)
    assert len(result.note_severities) == len(result.notes)
    assert result.warnings and set(result.warnings) <= set(result.notes)
    checked = runner.invoke(app, ["check", str(PATH_SPEC), "-p", str(report), "--no-certify"])
    assert checked.exit_code in (0, 1), checked.stderr
    for warning in result.warnings:
        assert warning in checked.stderr.splitlines()

    disk = SPECS / "wei-simaan-2010-disk.yaml"
    checked = runner.invoke(app, ["check", str(disk), "-p", "1,1,1", "--no-certify", "-f", "json"])
    notes = json.loads(checked.stdout)["notes"]
    grid = analysis.check(
        load_spec(disk), analysis.preloads_from_text("1,1,1"), certify=False
    ).note_severities
    assert NoteSeverity.information in grid and NoteSeverity.warning not in grid
    assert any(note.startswith("Workspace:") for note in notes)
    assert not any(line.startswith("Workspace:") for line in checked.stderr.splitlines())
