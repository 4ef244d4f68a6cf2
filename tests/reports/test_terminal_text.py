"""Terminal escape sequences in spec strings (issue 15): a spec's name with ESC, BEL, a C1 CSI
or a bidirectional override never reaches the terminal raw, in text, Markdown or messages."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from preloadcli.cli import app
from preloadcli.reports.markdown import render_rich
from preloadcli.spec.text import terminal_safe
from tests.conftest import SPECS

PATH_SPEC = SPECS / "wei-simaan-2010-path.yaml"
#: An OSC title change, a colour, a C1 "clear screen", a right-to-left override, a newline.
HOSTILE = r"\e]0;pwned\a\e[31mRED\x9b2J \u202eevil\nline2"
RAW = "\x1b]0;pwned\x07\x1b[31mRED\x9b2J \u202eevil\nline2"
ACTIVE = ("\x1b", "\x07", "\x9b", "\u202e", "\r")
runner = CliRunner()


def _hostile_spec(folder: Path) -> Path:
    lines = PATH_SPEC.read_text().splitlines()
    lines = [f'name: "{HOSTILE}"' if line.startswith("name:") else line for line in lines]
    spec = folder / "hostile.yaml"
    spec.write_text("\n".join(lines).replace("samples: 360", "samples: 12") + "\n")
    return spec


def _assert_inert(text: str) -> None:
    for character in ACTIVE:
        assert character not in text, repr(character)


@pytest.mark.parametrize("report_format", ["text", "markdown", "json"])
@pytest.mark.parametrize("command", ["solve", "check", "statics"])
def test_a_hostile_name_is_escaped_in_every_format(
    command: str, report_format: str, tmp_path: Path
) -> None:
    spec = _hostile_spec(tmp_path)
    options = ["--no-certify"] if command == "solve" else []
    options += ["--preloads", "1,1,1"] if command == "check" else []
    result = runner.invoke(app, [command, str(spec), *options, "-f", report_format])
    assert result.exit_code in (0, 1), result.stderr
    _assert_inert(result.stdout)
    _assert_inert(result.stderr)
    if report_format == "json":
        assert json.loads(result.stdout)["name"] == RAW  # the value itself is kept
    else:
        assert "\\x1b]0;pwned\\x07\\x1b[31mRED\\x9b2J \\u202eevil" in result.stdout
    if report_format == "markdown":  # the title stays one heading line
        assert result.stdout.splitlines()[0].endswith("evil\\nline2")


def test_rich_colours_survive_and_the_name_does_not(tmp_path: Path) -> None:
    from preloadcli import api

    report = api.solve(api.load_spec(_hostile_spec(tmp_path)), certify=False)
    text = render_rich(report, width=100, color=True)
    assert "\x1b[" in text  # rich's own colour codes
    assert "\x1b]0;" not in text and "\x1b[31mRED" not in text and "\x9b" not in text
    assert "\u202e" not in text


def test_messages_and_batch_rows_are_escaped(tmp_path: Path) -> None:
    folder = tmp_path / "specs"
    folder.mkdir()
    broken = folder / "bad\x1b[2J.yaml"
    broken.write_text("robot: [\n")
    result = runner.invoke(app, ["batch", str(folder), "--jobs", "1"])
    assert result.exit_code == 2
    _assert_inert(result.stdout)
    _assert_inert(result.stderr)
    assert "bad\\x1b[2J.yaml" in result.stdout and "bad\\x1b[2J.yaml" in result.stderr


def test_terminal_safe_keeps_what_is_only_shown() -> None:
    kept = "Wei & Simaan\t2010 — 3-PRR, ψ = 30°, 机器人 👨\u200d👩\u200d👧\nline"
    assert terminal_safe(kept) == kept
    assert terminal_safe("\x00\x1b\x7f\x85\u2066\u200f") == "\\x00\\x1b\\x7f\\x85\\u2066\\u200f"
