"""A whole check gives the same report, to the last printed digit, with and without the compiled
kernel (issue 24: "identical reports with and without [fast]").

The check kernel runs numba's compiled body from ``compiled_kernel.BREAK_EVEN`` poses on; the
tests set that threshold to 0 for one run and above the task for the other, and compare the
JSON reports byte for byte (every number with all its 17 digits). Their tasks are workspaces of
some chunks (a grid streamed to the compiled body), a path (its spring angles unwrapped between
the body's two passes), several orientations, every 3-DOF architecture and a design that fails.
Where the C library's sin and cos are not numpy's the two kernels agree to rounding only (the
compiled kernel's docstring): the tests are skipped there, saying so.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from preloadcli.cli import app
from tests.conftest import SPECS

pytest.importorskip("numba")

from preloadcli.core import compiled_intervals, compiled_kernel, compiled_runs  # noqa: E402

runner = CliRunner()

pytestmark = pytest.mark.skipif(
    not compiled_intervals.transcendentals_are_numpys("sin", "cos"),
    reason="the C library's sin and cos are not numpy's here: the kernels agree to rounding",
)


def _finer(name: str, resolution: str, **workspace: Any) -> dict[str, Any]:
    """A bundled spec with its workspace at ``resolution`` (and ``workspace``'s entries; a
    path's task becomes the disk its circle bounds)."""
    spec = yaml.safe_load((SPECS / name).read_text())
    if "path" in spec["task"]:
        circle = spec["task"].pop("path")["circle"]
        spec["task"]["workspace"] = {"disk": {key: circle[key] for key in ("center", "radius")}}
    spec["task"]["workspace"].update(resolution=resolution, **workspace)
    spec["analysis"] = {"max_poses": 5_000_000}
    return spec


CASES = {
    "disk grid, 1.5e5 poses": (
        _finer("wei-simaan-2010-disk.yaml", "0.045 mm"),
        ["-p", "0.6048,0.8102,0.9913"],
    ),
    "disk grid, a failing design": (
        _finer("wei-simaan-2010-disk.yaml", "0.05 mm"),
        ["-p", "0.1,0.1,0.1"],
    ),
    "disk grid, 5 orientations": (
        _finer(
            "wei-simaan-2010-disk.yaml",
            "0.12 mm",
            orientation={"min": "-3 deg", "max": "3 deg", "samples": 5},
        ),
        ["-p", "0.6048,0.8102,0.9913"],
    ),
    "3-RRR grid": (_finer("3rrr.yaml", "0.1 mm"), ["-p", "0.5,0.5,0.5"]),
    "3-RPR grid": (_finer("3rpr.yaml", "0.1 mm"), ["-p", "0.5,0.5,0.5"]),
}


def _report(spec: Path, options: list[str], break_even: int, monkeypatch: Any) -> str:
    """The check's JSON report with the compiled kernel from ``break_even`` poses on, and
    that kernel ran (or did not) as that asks: else the test would compare numpy with itself."""
    monkeypatch.setattr(compiled_kernel, "BREAK_EVEN", break_even)
    calls: list[int] = []
    original = compiled_runs.compiled_check

    def counted(*args: Any) -> Any:
        calls.append(1)
        return original(*args)

    monkeypatch.setattr(compiled_runs, "compiled_check", counted)
    result = runner.invoke(app, ["check", str(spec), *options, "--no-certify", "-f", "json"])
    assert result.exit_code in (0, 1), result.stdout
    assert bool(calls) == (break_even == 0), calls
    return result.stdout


@pytest.mark.parametrize("case", sorted(CASES))
def test_a_workspace_check_reports_the_same_digits_with_and_without_the_compiled_kernel(
    case: str, tmp_path: Path, monkeypatch: Any
) -> None:
    spec, options = CASES[case]
    path = tmp_path / "spec.yaml"
    path.write_text(yaml.safe_dump(spec))
    compiled = _report(path, options, 0, monkeypatch)
    numpy = _report(path, options, 10**12, monkeypatch)
    assert '"min_actuator_force"' in numpy
    assert compiled == numpy


@pytest.mark.parametrize("turning", [False, True])
def test_a_path_check_reports_the_same_digits_with_and_without_the_compiled_kernel(
    turning: bool, tmp_path: Path, monkeypatch: Any
) -> None:
    """The paper's path at 2e5 samples, its spring angles unwrapped across chunks: the
    circle at a constant orientation, or one turning +-6 deg twice round (a CSV path)."""
    spec = yaml.safe_load((SPECS / "wei-simaan-2010-path.yaml").read_text())
    if turning:
        turn = np.linspace(0.0, 2.0 * np.pi, 200_000)
        rows = np.column_stack([10 * np.cos(turn), 10 * np.sin(turn), 6 * np.sin(2 * turn)])
        header = "x [mm], y [mm], theta [deg]"
        np.savetxt(tmp_path / "path.csv", rows, delimiter=",", header=header, comments="")
        spec["task"]["path"] = {"csv": "path.csv"}
    else:
        spec["task"]["path"]["samples"] = 200_000
    spec["analysis"] = {"max_poses": 5_000_000}
    path = tmp_path / "path.yaml"
    path.write_text(yaml.safe_dump(spec))
    options = ["-p", "0.6048,0.8102,0.9913"]
    compiled = _report(path, options, 0, monkeypatch)
    assert '"min_actuator_force"' in compiled
    assert compiled == _report(path, options, 10**12, monkeypatch)
