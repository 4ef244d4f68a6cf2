"""A robust design as the tool prints it passes the tool's own check (issue 15).

The robust optimum sits on the margin; printed to 6 decimals it used to fail ``check`` (0.5 N
margin: 0.499994 N; margin 0: -3.9e-9 N). The solve now aims a guard inside the margin and
rounds its design to the printed decimals. Each case here solves through the command line,
reads the preloads from the printed design table (Markdown) and from the JSON report, and
checks them through the command line: exit 0, the margin met.
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from preloadcli.cli import app
from preloadcli.solvers.robust import PRELOAD_DECIMALS
from tests.conftest import SPECS
from tests.soundness import random_spec

runner = CliRunner()
#: The bundled specs a certified solve takes (the five-bar's sampled round trip of printed
#: designs: tests/e2e/test_five_bar_cli.py).
BUNDLED = sorted(path.name for path in SPECS.glob("*.yaml") if path.name != "five-bar.yaml")
#: A design table row of the Markdown report: | spring | preload [N m] | ...
ROW = re.compile(r"^\| ([123]) \| (-?\d+\.\d+) \| (-?\d+\.\d+) \|", re.MULTILINE)


def _printed_design(markdown: str) -> tuple[list[str], list[str]]:
    """The preloads [N m] and assembly angles [deg] as the Markdown report's design table
    prints them."""
    design = markdown.split("## Design", 1)[1].split("\n## ", 1)[0]
    rows = ROW.findall(design)
    assert [spring for spring, _, _ in rows] == ["1", "2", "3"]
    values = [value for _, value, _ in rows]
    assert all(len(value.split(".")[1]) == PRELOAD_DECIMALS for value in values)
    return values, [angle for _, _, angle in rows]


def _printed_preloads(markdown: str) -> list[str]:
    """The preloads as the Markdown report's design table prints them."""
    return _printed_design(markdown)[0]


def _check_built_from_angles(
    data: dict[str, Any], angles: list[str], folder: Path, *options: str
) -> dict[str, Any]:
    """Check the springs built from the printed assembly angles (the spec's design section,
    mounted at the spec's home pose as solve mounts them): exit 0, the JSON report."""
    built = dict(data, design={"assembly_angles": [f"{angle} deg" for angle in angles]})
    spec = folder / "built.yaml"
    spec.write_text(yaml.safe_dump(built))
    scope = () if "--certify" in options else ("--no-certify",)  # sampled unless asked
    checked = runner.invoke(app, ["check", str(spec), *options, *scope, "-f", "json"])
    assert checked.exit_code == 0, (angles, checked.stderr)
    return json.loads(checked.stdout)


@contextmanager
def _one_solve() -> Iterator[None]:
    """Within the block, ``solve`` of the same spec and options (hence budget: the spec's) is
    computed once: the second command line renders the first one's result (what is tested is
    how each format prints the design; that a solve repeats exactly is
    tests/reports/test_outputs.py::test_the_same_spec_gives_byte_identical_json)."""
    from preloadcli import commands

    real = commands.run_solve
    done: dict[str, Any] = {}

    def once(loaded: Any, options: Any, *, budget: Any) -> Any:
        key = f"{loaded.spec.model_dump_json()} {options!r}"
        if key not in done:
            done[key] = real(loaded, options, budget=budget)
        return done[key]

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(commands, "run_solve", once)
        yield


def _solve_then_check(data: dict[str, Any], folder: Path, certify: bool = True) -> float | None:
    """Solve (robust; certified unless ``certify`` is False), check the printed preloads and
    the JSON report's; the check's minimum margin, or None when no design exists (exit 1 with
    a certificate)."""
    spec = folder / "spec.yaml"
    spec.write_text(yaml.safe_dump(data))
    flag = "--certify" if certify else "--no-certify"
    with _one_solve():  # the Markdown and the JSON report print the same solve
        solved = runner.invoke(
            app, ["solve", str(spec), "--method", "robust", flag, "-f", "markdown"]
        )
        if solved.exit_code == 1:
            assert solved.stderr.startswith("infeasible: ")
            return None
        assert solved.exit_code == 0, solved.stderr
        preloads, angles = _printed_design(solved.stdout)
        printed = ",".join(preloads)
        report = folder / "solved.json"
        written = runner.invoke(
            app, ["solve", str(spec), "--method", "robust", flag, "-o", str(report)]
        )
        assert written.exit_code == 0, written.stderr
    margins = []
    for preloads in (printed, str(report)):
        arguments = ["check", str(spec), "--preloads", preloads, "--no-certify", "-f", "json"]
        checked = runner.invoke(app, arguments)  # the sampled check, as before issue 21
        assert checked.exit_code == 0, (preloads, checked.stderr)
        document = json.loads(checked.stdout)
        assert document["backlash_free"] is True and document["limits"]["meets_margin"] is True
        margins.append(document["min_margin"])
    built = _check_built_from_angles(data, angles, folder)
    assert built["limits"]["meets_margin"] is True
    margins.append(built["min_margin"])
    required = float(data.get("limits", {}).get("margin", 0.0))
    assert min(margins) >= required  # met, not just within check's tolerance
    assert margins[0] == pytest.approx(margins[1], abs=1e-12)  # the same design both ways
    return margins[0]


@pytest.mark.parametrize("margin", [0.0, 0.5], ids=["margin 0", "margin 0.5 N"])
@pytest.mark.parametrize("name", BUNDLED)
def test_bundled_specs_printed_designs_pass_check(name: str, margin: float, tmp_path: Path) -> None:
    data = yaml.safe_load((SPECS / name).read_text())
    data.pop("design", None)  # check the solved design, not the one the spec states
    data["limits"] = {"margin": margin}
    if "size" in data["springs"]:  # the part the solve sizes, fixed: check takes a part
        sized = tmp_path / "sized.yaml"
        sized.write_text(yaml.safe_dump(data))
        solved = runner.invoke(app, ["solve", str(sized), "--no-certify", "-f", "json"])
        if solved.exit_code == 1 and "springs.size: no " in solved.stderr:
            pytest.skip("no part of the spec's grid carries this margin")
        assert solved.exit_code == 0, solved.stderr
        springs = json.loads(solved.stdout)["spec"]["springs"]
        data["springs"] = {k: v for k, v in springs.items() if k not in ("size", "stiffness")}
    assert _solve_then_check(data, tmp_path) is not None


@pytest.mark.parametrize("margin", [0.0, 0.5], ids=["margin 0", "margin 0.5 N"])
def test_random_specs_printed_designs_pass_check(margin: float, tmp_path: Path) -> None:
    """Random robots, tasks and wrench sets (tests/soundness.py); at least six solvable. The
    sampled designs (--no-certify; the bundled specs above are solved certified)."""
    solved = 0
    for seed in range(12):
        data = json.loads(json.dumps(random_spec(np.random.default_rng(seed)), default=int))
        data["limits"] = {"margin": margin}
        folder = tmp_path / str(seed)
        folder.mkdir()
        if _solve_then_check(data, folder, certify=False) is not None:
            solved += 1
    assert solved >= 6


def test_stiff_springs_built_from_their_printed_angles_are_certified(tmp_path: Path) -> None:
    """Springs of 200 N m/rad (the red team's case): at 4 decimals of a degree the printed
    angles were up to 1.7e-4 N m off the design, and springs built from them had backlash
    between the samples (certifier: -1.0037 N). The angles are printed with the digits their
    stiffness needs, and the certified design allows both roundings: built from its printed
    angles it is certified."""
    data = yaml.safe_load((SPECS / "wei-simaan-2010-path.yaml").read_text())
    data.pop("design", None)
    data["method"] = "robust"
    data["springs"] = {"stiffness": "200 N*m/rad"}
    data["task"]["path"]["samples"] = 90
    spec = tmp_path / "stiff.yaml"
    spec.write_text(yaml.safe_dump(data))
    solved = runner.invoke(app, ["solve", str(spec), "-f", "markdown"])
    assert solved.exit_code == 0, solved.stderr
    _, angles = _printed_design(solved.stdout)
    assert all(len(angle.split(".")[1]) == 7 for angle in angles)  # 200 N m/rad: 7 decimals
    built = _check_built_from_angles(data, angles, tmp_path, "--certify")
    assert built["certificate"]["status"] == "certified"


def test_a_feasible_set_thinner_than_the_printing_keeps_full_precision(tmp_path: Path) -> None:
    """Spring 1's torque window only 4e-7 N m wider than its travel over the path: the printing
    guard (1e-6 N m inside each limit: the preload's and the angle's rounding) leaves no point,
    so the unguarded optimum is reported at full precision with a note, and passes check as the
    JSON report gives it."""
    from preloadcli.analysis import DesignPreloads, check, solve
    from preloadcli.spec import spec_from_dict

    data = yaml.safe_load((SPECS / "wei-simaan-2010-path.yaml").read_text())
    data["method"] = "robust"
    free = solve(spec_from_dict(data), certify=False)
    low, high = free.evaluation.spring_torque_min[0], free.evaluation.spring_torque_max[0]
    top = float(high + 0.05)  # a window above the free optimum's torques: the limit binds
    data["limits"] = {
        "max_spring_torque": [top, 10.0, 10.0],
        "min_spring_torque": [top - float(high - low) - 4e-7, -10.0, -10.0],
    }
    loaded = spec_from_dict(data)
    result = solve(loaded, certify=False)
    assert result.passed and result.robust is not None and result.robust.guard == 0.0
    assert any("thinner than the printing's rounding" in note for note in result.notes)
    assert not np.allclose(result.preloads, np.round(result.preloads, PRELOAD_DECIMALS), 0, 1e-12)
    checked = check(loaded, DesignPreloads(result.preloads, result.home_pose, "solve"))
    assert checked.passed
