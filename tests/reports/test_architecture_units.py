"""Issue 22: every unit a user sees comes from the architecture.

Each command's text and Markdown report, and every figure its ``--plot`` draws, is rendered for a
robot with revolute actuators (the bundled 3-RRR: efforts are torques [N m], actuated coordinates
angles), for one with prismatic actuators (the bundled 3-RPR: forces [N]) and for the bundled
five-bar (torques, and a wrench that is a force [N, N] without a moment), and searched for the
unit of the other kind where an actuator quantity is named. The patterns are
the wrong units a review of main found (a force unit on a 3-RRR's margin, epsilon, K_P,
ellipses, manipulability ratio, infeasibility shortfall, ...), and their mirror images.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import pytest
import yaml
from typer.testing import CliRunner

from preloadcli.cli import app
from preloadcli.reports import plots
from tests.conftest import SPECS

pytest.importorskip("matplotlib")

NUMBER = r"-?[0-9][0-9.e+-]*"

#: Where a revolute robot's report would wrongly say N (a force) for an actuator quantity.
WRONG_FOR_REVOLUTE = [
    r"margin above -epsilon \[N\]",
    rf"margin {NUMBER} N(?! m)",
    rf"-epsilon = {NUMBER} N(?! m)",
    rf"short by at least {NUMBER} N(?! m)",
    r"min margin \[N\]",
    r"force \[N\]",
    r"actuator forces",
    r"N/N\b",
    r"1/m\^3",
    r"K_P = [^,]* N/m",
    r"every actuator force",
]

#: Where a prismatic robot's report would wrongly say N m (a torque) for an actuator quantity.
WRONG_FOR_PRISMATIC = [
    r"margin above -epsilon \[N m\]",
    rf"margin {NUMBER} N m",
    rf"-epsilon = {NUMBER} N m",
    rf"short by at least {NUMBER} N m",
    r"min margin \[N m\]",
    r"min torque",
    r"actuator torques",
    r"K_P = [^,]* N m/rad",
    r"every actuator torque",
]


def _spec(tmp_path: Path, name: str, changes: dict[str, Any]) -> Path:
    data = yaml.safe_load((SPECS / name).read_text(encoding="utf-8"))
    for section, values in changes.items():
        if section == "task":  # a task replaces the spec's
            data["task"] = values
        else:
            data.setdefault(section, {}).update(values)
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


#: Where a robot without orientation (its wrench a force [fx, fy]) would wrongly show a moment.
WRONG_WITHOUT_ORIENTATION = [r"\[N, N, N m\]", r"\bmz\b", r"N m/rad, N/m, N"]

ROBOTS = {
    "3-RRR": ("3rrr.yaml", {"actuators": {"stiffness": "50 N*m/rad"}}, WRONG_FOR_REVOLUTE),
    "3-RPR": ("3rpr.yaml", {"actuators": {"stiffness": "2000 N/m"}}, WRONG_FOR_PRISMATIC),
    "2-RRR": ("five-bar.yaml", {}, WRONG_FOR_REVOLUTE + WRONG_WITHOUT_ORIENTATION),
    # workspaces: the margin map (its colour bar and its worst pose's legend)
    "3-RRR workspace": (
        "3rrr.yaml",
        {
            "actuators": {"stiffness": "50 N*m/rad"},
            "task": {"workspace": {"disk": {"radius": "10 mm"}, "resolution": "2 mm"}},
        },
        WRONG_FOR_REVOLUTE,
    ),
    "2-RRR workspace": (
        "five-bar.yaml",
        {
            "task": {
                "workspace": {
                    "disk": {"center": ["0 mm", "130 mm"], "radius": "10 mm"},
                    "resolution": "2 mm",
                }
            }
        },
        WRONG_FOR_REVOLUTE + WRONG_WITHOUT_ORIENTATION,
    ),
}


def _figure_texts(figure: Any) -> list[str]:
    found = [figure._suptitle.get_text() if figure._suptitle else ""]
    for legend in figure.legends:
        found += [text.get_text() for text in legend.get_texts()]
    for ax in figure.axes:
        found += [ax.get_title(loc) for loc in ("left", "center", "right")]
        found += [ax.get_xlabel(), ax.get_ylabel()]
        found += [text.get_text() for text in ax.texts]
        if ax.get_legend() is not None:
            found += [text.get_text() for text in ax.get_legend().get_texts()]
    return found


@pytest.mark.parametrize("robot", list(ROBOTS))
def test_every_report_and_figure_names_the_architectures_units(
    robot: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    name, changes, wrong = ROBOTS[robot]
    spec = _spec(tmp_path, name, changes)
    texts: list[tuple[str, str]] = []
    save = plots.canvas.save

    def catch(figure: Any, folder: Any, stem: str, fmt: str) -> Path:
        texts.extend((f"figure {stem}", text) for text in _figure_texts(figure))
        return save(figure, folder, stem, fmt)

    monkeypatch.setattr(plots.canvas, "save", catch)
    runner = CliRunner()
    design = tmp_path / "solve.json"
    solved = runner.invoke(app, ["solve", "--no-certify", str(spec), "-o", str(design)])
    assert solved.exit_code == 0, solved.output
    preloads = ["--preloads", str(design)]
    commands = [
        ["solve", "--no-certify"],
        ["check", "--no-certify", *preloads, "--map", str(tmp_path / "map.csv")]
        if "workspace" in spec.read_text(encoding="utf-8")
        else ["check", "--no-certify", *preloads, "--forces", str(tmp_path / "forces.csv")],
        ["statics"],
        ["stiffness"],
    ]
    for command in commands:
        for form in ("text", "markdown"):
            plot = ["--plot", str(tmp_path / "figures")] if form == "text" else []
            result = runner.invoke(app, [*command, str(spec), "--format", form, *plot])
            assert result.exit_code in (0, 1), (command, result.output)
            texts.append((f"{command[0]} {form}", " ".join(result.output.split())))
    assert any(where.startswith("figure") for where, _ in texts)
    found = [
        (where, text[max(0, match.start() - 60) : match.end() + 20])
        for where, text in texts
        for pattern in wrong
        for match in re.finditer(pattern, text)
    ]
    assert found == [], f"{robot}: units of the other actuator kind: {found[:5]}"


@pytest.mark.parametrize("robot", ["3-RRR", "3-RPR"])
def test_an_infeasible_design_names_its_shortfall_in_the_actuators_unit(
    robot: str, tmp_path: Path
) -> None:
    name, changes, wrong = ROBOTS[robot]
    spec = _spec(
        tmp_path,
        name,
        {**changes, "limits": {"max_spring_torque": "1e-6 N*m"}},
    )
    result = CliRunner().invoke(app, ["solve", "--no-certify", str(spec)])
    message = " ".join(result.output.split())
    assert result.exit_code == 1 and "short by at least" in message, message
    assert [pattern for pattern in wrong if re.search(pattern, message)] == []
