"""The home pose is explicit in solve and check reports (issue 15, Sec. 6.2.2): where the springs
are mounted and where that pose comes from, and a warning where a --preloads report mounts them
elsewhere than the spec would."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

from preloadcli.cli import app
from tests.conftest import SPECS

PATH_SPEC = SPECS / "wei-simaan-2010-path.yaml"
CIRCLE_2MM = SPECS / "wei-simaan-2010-circle-2mm.yaml"
runner = CliRunner()


def _json(args: list[str]) -> tuple[int, dict[str, Any], str]:
    result = runner.invoke(app, [*args, "-f", "json"])
    return result.exit_code, json.loads(result.stdout), result.stderr


@pytest.mark.parametrize(
    ("spec", "source", "home"),
    [
        (PATH_SPEC, "the path's first pose", [0.01, 0.0, 0.0]),
        (SPECS / "wei-simaan-2010-disk.yaml", "task.home_pose", [0.01, 0.0, 0.0]),
        (SPECS / "3rpr.yaml", "the workspace's centre", None),
    ],
)
def test_solve_reports_say_where_the_home_pose_comes_from(
    spec: Path, source: str, home: list[float] | None
) -> None:
    code, document, err = _json(["solve", str(spec), "--no-certify"])
    assert code in (0, 1), err
    assert document["home_pose_source"] == source
    if home is not None:
        assert document["home_pose"] == pytest.approx(home)


def test_sec_6_2_2_a_report_mounts_its_springs_at_its_own_home_pose(tmp_path: Path) -> None:
    """The 2 mm circle's preloads from its report are mounted at that report's home pose
    (2 mm, 0, 0): all three actuators fall into backlash on the 10 mm circle, and a warning says
    so. The same numbers typed in are mounted at the 10 mm circle's start, as the paper reads
    Sec. 6.2.2: actuators 1 and 2 (Fig. 9)."""
    report = tmp_path / "c2.json"
    solved = runner.invoke(app, ["solve", str(CIRCLE_2MM), "--no-certify", "-o", str(report)])
    assert solved.exit_code == 0, solved.stderr
    stated = json.loads(report.read_text())
    assert stated["home_pose"] == pytest.approx([0.002, 0.0, 0.0])

    code, document, err = _json(["check", str(PATH_SPEC), "--preloads", str(report)])
    assert code == 1
    assert document["home_pose"] == pytest.approx([0.002, 0.0, 0.0])
    assert document["home_pose_source"] == f"the home pose of report {report}"
    assert document["failing_actuators"] == [1, 2, 3]
    warning = next(line for line in err.splitlines() if line.startswith("Warning:"))
    assert "[2.000 mm, 0.000 mm, 0.000 deg]" in warning and "[10.000 mm, 0.000 mm" in warning
    assert "the path's first pose" in warning

    typed = ",".join(repr(v) for v in stated["preloads"])
    code, document, err = _json(["check", str(PATH_SPEC), "--preloads", typed])
    assert code == 1
    assert document["home_pose_source"] == "the path's first pose"
    assert document["failing_actuators"] == [1, 2]
    assert "Warning:" not in err

    markdown = runner.invoke(app, ["check", str(PATH_SPEC), "--preloads", str(report), "-f", "md"])
    assert (
        "Home pose (springs mounted, preloads stated there): (2.000 mm, 0.000 mm, 0.00 deg), "
        f"the home pose of report {report}." in markdown.stdout
    )


def test_a_report_at_the_same_home_pose_and_a_design_home_pose(tmp_path: Path) -> None:
    report = tmp_path / "r.json"
    assert runner.invoke(app, ["solve", str(PATH_SPEC), "--no-certify", "-o", str(report)])
    code, document, err = _json(["check", str(PATH_SPEC), "--preloads", str(report)])
    assert code == 0 and "Warning:" not in err
    assert document["home_pose_source"] == f"the home pose of report {report}"
    spec = tmp_path / "designed.yaml"
    spec.write_text(
        PATH_SPEC.read_text()
        + "design:\n  preloads: [0.7 N*m, 0.9 N*m, 1.1 N*m]\n  home_pose: [0 mm, 0 mm, 0 deg]\n"
    )
    code, document, err = _json(["check", str(spec), "--preloads", str(report)])
    assert document["home_pose_source"] == "design.home_pose"
    assert document["home_pose"] == [0.0, 0.0, 0.0]


@pytest.mark.parametrize("method", ["paper", "robust"])
def test_both_methods_give_the_spring_joint_angles_at_the_home_pose(method: str) -> None:
    """Issue 23, item 21: only the paper method's requirement gave psi at the home pose. The
    angles put each slider joint ``S_i = C_i + l (cos psi_i, sin psi_i)`` (theta = 0; platform
    joints C_i at 150, 270, 30 deg on the 30 mm circle around the home pose (10 mm, 0)) on
    its side of the base triangle: 50 mm (the inradius of the 100 mm triangle) from the
    centre along that side's normal, at 150, 270 and 30 deg too."""
    code, report, err = _json(["solve", str(PATH_SPEC), "--no-certify", "--method", method])
    assert code == 0, err
    psi = np.radians(report["spring_angles_home_deg"])
    assert report["home_pose"] == [0.01, 0.0, 0.0]
    normals = np.radians([150.0, 270.0, 30.0])
    joints = np.array([0.01, 0.0]) + 0.03 * np.column_stack([np.cos(normals), np.sin(normals)])
    sliders = joints + 0.05 * np.column_stack([np.cos(psi), np.sin(psi)])
    along = np.sum(sliders * np.column_stack([np.cos(normals), np.sin(normals)]), axis=1)
    np.testing.assert_allclose(along, 0.05, atol=1e-12)
    if method == "paper":
        assert report["spring_angles_home_deg"] == report["requirement"]["spring_angles_home_deg"]
    text = runner.invoke(
        app, ["solve", str(PATH_SPEC), "--no-certify", "--method", method, "-f", "markdown"]
    )
    angles = ", ".join(f"{a:.3f}" for a in report["spring_angles_home_deg"])
    assert f"Spring joint angles psi at the home pose: {angles} deg." in text.stdout
