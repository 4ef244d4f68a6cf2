"""Issue 23, items 8, 14, 16, 17, 18, 19: what the figures show, read back from the figures.

Each figure kind is drawn once for a 3-PRR path (the paper's 10 mm circle), a 3-RRR workspace
with an orientation range and a spec with tolerances and a margin; the figure objects are caught
on their way to the file (``plots.canvas.save``) and their titles, legends, axes and lines are
checked against the result they draw, computed here again where the figure shows a number.
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from preloadcli.analysis import DesignPreloads, check, solve
from preloadcli.analysis.certification import budget_of
from preloadcli.analysis.drawing import robot_drawing
from preloadcli.analysis.sweep import radius_sweep
from preloadcli.reports import plots
from preloadcli.spec import spec_from_dict
from tests.conftest import SPECS

pytest.importorskip("matplotlib")

PATH_SPEC = SPECS / "wei-simaan-2010-path.yaml"
RRR_SPEC = SPECS / "3rrr.yaml"
#: Wei & Simaan 2010, Table 2 [N m].
TABLE_2 = np.array([0.6048, 0.8102, 0.9913])


@pytest.fixture
def drawn(monkeypatch: pytest.MonkeyPatch) -> dict[str, Any]:
    """The figures drawn during a test, by file stem (each also written to its file)."""
    figures: dict[str, Any] = {}
    save = plots.canvas.save

    def catch(figure: Any, folder: Any, stem: str, fmt: str) -> Path:
        figures[stem] = figure
        return save(figure, folder, stem, fmt)

    monkeypatch.setattr(plots.canvas, "save", catch)
    return figures


def _texts(figure: Any) -> str:
    """Every text of a figure: titles, labels, legend entries, colour bar labels."""
    found = [figure._suptitle.get_text() if figure._suptitle else ""]
    if figure._supxlabel is not None:
        found.append(figure._supxlabel.get_text())
    for legend in figure.legends:
        found += [text.get_text() for text in legend.get_texts()]
    for ax in figure.axes:
        found += [ax.get_title(loc) for loc in ("left", "center", "right")]
        found += [ax.get_xlabel(), ax.get_ylabel()]
        if ax.get_legend() is not None:
            found += [text.get_text() for text in ax.get_legend().get_texts()]
    return "\n".join(found)


def _rrr_workspace(samples: int = 3) -> dict[str, Any]:
    """The bundled 3-RRR over a 5 mm disk at -5..5 deg with a margin (a coarse grid)."""
    data = yaml.safe_load(RRR_SPEC.read_text())
    data["name"] = "3-RRR, 5 mm disk at -5..5 deg"
    data["limits"] = {"margin": "0.005 N*m"}
    data["task"] = {
        "workspace": {
            "disk": {"center": ["0 mm", "0 mm"], "radius": "5 mm"},
            "resolution": "2 mm",
            "orientation": {"min": "-5 deg", "max": "5 deg", "samples": samples},
            "boundary_samples": 60,
        }
    }
    return data


def _toleranced_path() -> dict[str, Any]:
    data = yaml.safe_load(PATH_SPEC.read_text())
    data["method"] = "robust"
    data["tolerances"] = {"springs": {"stiffness": "10 %"}}
    data["limits"] = {"margin": "0.5 N"}
    return data


def test_the_robot_figure_marks_each_spring_and_gives_its_assembly_angle(
    drawn: dict[str, Any], tmp_path: Path
) -> None:
    """Item 19: the springs are drawn at the joints of springs.location and the figure gives
    each spring's assembly angle and preload; the elbow of a 3-RRR leg is where the proximal
    link from the motor and the distal link to the platform joint meet (checked by their
    lengths, independently of the drawing's own kinematics)."""
    data = yaml.safe_load(RRR_SPEC.read_text())
    data["springs"]["location"] = "elbow"
    loaded = spec_from_dict(data)
    home = np.array([15e-3, 0.0, 0.0])
    picture = robot_drawing(loaded.spec, home)
    assert picture.spring_location == "elbow"
    for i, leg in enumerate(data["robot"]["legs"]):
        base = np.array([float(v.split()[0]) for v in leg["base"]]) * 1e-3
        elbow = picture.springs[i]
        assert np.linalg.norm(elbow - base) == pytest.approx(80e-3, rel=1e-9)
        assert np.linalg.norm(picture.platform[i] - elbow) == pytest.approx(80e-3, rel=1e-9)
    angles = np.deg2rad([-15.699, -15.4327, -6.966])
    preloads = 0.5 * angles
    turn = np.linspace(0.0, 2 * np.pi, 36, endpoint=False)
    poses = np.stack([15e-3 * np.cos(turn), 15e-3 * np.sin(turn), 0 * turn], axis=-1)
    plots.robot_figure(
        tmp_path, loaded.spec, home, poses, "path", assembly_angles=angles, preloads=preloads
    )
    text = _texts(drawn["robot"])
    assert "springs (at the elbows)" in text
    assert "assembly angles -15.70, -15.43, -6.97 deg" in text
    assert "preloads " + ", ".join(f"{v:.4g}" for v in preloads) + " N m" in text
    marked = [
        line
        for ax in drawn["robot"].axes
        for line in ax.get_lines()
        if line.get_marker() == plots.SPRING_MARKER
    ]
    assert len(marked) == 6  # three springs in each panel
    xy = np.array([line.get_xydata()[0] for line in marked[:3]])
    np.testing.assert_allclose(xy, picture.springs * 1e3)


def test_forces_shade_the_margin_and_say_the_robot_is_nominal(
    drawn: dict[str, Any], tmp_path: Path
) -> None:
    """Item 18: with limits.margin the band up to -epsilon + margin is shaded at its level, and
    with tolerances the title says the nominal robot is drawn."""
    loaded = spec_from_dict(_toleranced_path())
    result = solve(loaded, certify=False)
    plots.solve_figures(result, tmp_path)
    figure = drawn["solve-forces"]
    text = _texts(figure)
    assert "the nominal robot: the tolerances are not drawn" in text
    assert "inside the required margin (< -epsilon + margin = -0.5 N)" in text
    assert "backlash onset (force < -epsilon = -1 N)" in text
    for ax in figure.axes:
        levels = sorted(
            round(float(line.get_ydata()[0]), 12)
            for line in ax.get_lines()
            if len(line.get_ydata()) == 2 and line.get_ydata()[0] == line.get_ydata()[1]
        )
        assert levels == [-1.0, -0.5]  # -epsilon and -epsilon + margin


def test_a_path_without_tolerances_says_nothing_of_a_nominal_robot(
    drawn: dict[str, Any], tmp_path: Path
) -> None:
    loaded = spec_from_dict(yaml.safe_load(PATH_SPEC.read_text()))
    result = check(loaded, DesignPreloads(TABLE_2, None, "Table 2"))
    plots.check_figures(result, tmp_path)
    text = _texts(drawn["check-forces"])
    assert "nominal" not in text and "required margin" not in text
    assert "angle along the circle [deg]" in text
    axis = drawn["check-forces"].axes[0]
    assert axis.get_xlim()[1] < 360.0


def test_boundary_forces_with_an_orientation_range_one_curve_per_orientation(
    drawn: dict[str, Any], tmp_path: Path
) -> None:
    """Item 17: a 3-RRR disk over 3 orientations: one panel per actuator, one curve per
    orientation along its own boundary (0 to 360 deg, not 3 x 360 in a row), the orientations
    on a colour bar, efforts in N m; each curve is that orientation's slice of the evaluation."""
    loaded = spec_from_dict(_rrr_workspace(samples=3))
    result = solve(loaded, certify=False)
    plots.solve_figures(result, tmp_path)
    figure = drawn["solve-boundary-forces"]
    text = _texts(figure)
    assert "orientation [deg] (3 samples, each its own boundary curve)" in text
    assert "torque [N m]" in text and "force [N]" not in text
    panels = [ax for ax in figure.axes if ax.get_title(loc="left").startswith("actuator")]
    assert len(panels) == 3
    boundary = result.evaluation.forces[-3 * 60 :]
    for i, ax in enumerate(panels):
        assert ax.get_xlim()[1] <= 360.0
        curves = [line for line in ax.get_lines() if len(line.get_xdata()) == 60]
        assert len(curves) == 3
        for k, curve in enumerate(curves):
            np.testing.assert_allclose(curve.get_ydata(), boundary[k * 60 : (k + 1) * 60, i])


def test_preload_against_radius_is_drawn_per_orientation(
    drawn: dict[str, Any], tmp_path: Path
) -> None:
    """Item 8: a disk with an orientation range gets the Table 3 figure, one curve per
    orientation in each spring's panel; each point is the solve of that circle at that
    orientation (solved here again as a path)."""
    data = _rrr_workspace(samples=3)
    loaded = spec_from_dict(data)
    radii = np.array([2.5e-3, 5e-3])
    sweep = radius_sweep(loaded, radii=radii, certify=False)
    assert sweep.preloads.shape == (3, 2, 3) and not sweep.failures
    np.testing.assert_allclose(np.rad2deg(sweep.orientations), [-5.0, 0.0, 5.0])
    circle = copy.deepcopy(data)
    circle["task"] = {
        "path": {
            "circle": {"center": ["0 mm", "0 mm"], "radius": "5 mm"},
            "orientation": "5 deg",
            "samples": 60,
        }
    }
    again = solve(spec_from_dict(circle), certify=False)
    np.testing.assert_allclose(sweep.preloads[2, 1], again.preloads, rtol=1e-9)
    plots.preload_sweep_figure(tmp_path, sweep)
    figure = drawn["preload-vs-radius"]
    panels = [ax for ax in figure.axes if ax.get_title(loc="left").startswith("spring")]
    assert len(panels) == 3
    for i, ax in enumerate(panels):
        lines = ax.get_lines()
        assert len(lines) == 3
        for k, line in enumerate(lines):
            np.testing.assert_allclose(line.get_ydata(), sweep.preloads[k, :, i])
    assert "orientation [deg] (3 orientations, one curve each)" in _texts(figure)


def test_the_cli_draws_preload_against_radius_for_an_orientation_range(tmp_path: Path) -> None:
    """Item 8 through the command: solve --plot of a disk with an orientation range writes
    solve-preload-vs-radius (it was skipped without a word)."""
    from typer.testing import CliRunner

    from preloadcli.cli import app

    data = yaml.safe_load((SPECS / "wei-simaan-2010-disk.yaml").read_text())
    data["task"]["workspace"].update(
        resolution="5 mm",
        boundary_samples=24,
        orientation={"min": "-1 deg", "max": "1 deg", "samples": 2},
    )
    data["method"] = "robust"
    spec = tmp_path / "ranged.yaml"
    spec.write_text(yaml.safe_dump(data))
    result = CliRunner().invoke(
        app, ["solve", str(spec), "--no-certify", "--plot", str(tmp_path / "out")]
    )
    assert result.exit_code == 0, result.stderr
    assert (tmp_path / "out" / "solve-preload-vs-radius.png").is_file()


def test_the_certificate_figure_counts_agree_and_undecided_boxes_show(
    drawn: dict[str, Any], tmp_path: Path
) -> None:
    """Items 16 and 14: on a path with a budget too small (undecided), the title and the legend
    give the same counts of proven and undecided boxes, each undecided box is marked at its
    centre (visible however thin), and the bounds panel names both minima: the certifier's own
    points and the task's samples (the report's tables), the latter equal to the check's."""
    loaded = spec_from_dict(yaml.safe_load(PATH_SPEC.read_text()) | {"method": "robust"})
    solved = solve(loaded)
    budget = budget_of(loaded.spec, max_boxes=200)
    result = check(
        loaded,
        DesignPreloads(solved.preloads, solved.home_pose, "solved"),
        certify=True,
        budget=budget,
    )
    assert result.certification is not None
    certificate = result.certification.certificate
    assert certificate.status == "undecided"
    proven, undecided = len(certificate.proven_boxes), len(certificate.undecided)
    assert undecided > 0
    plots.check_figures(result, tmp_path)
    figure = drawn["check-certificate"]
    boxes_ax = figure.axes[0]
    title = boxes_ax.get_title()
    assert f"{certificate.boxes} boxes evaluated" in title
    assert f"the {proven} proven and {undecided} undecided boxes" in title
    labels = [text.get_text() for text in boxes_ax.get_legend().get_texts()]
    assert f"proven ({proven})" in labels and f"undecided ({undecided})" in labels
    centres = [line for line in boxes_ax.get_lines() if len(line.get_xdata()) == undecided]
    assert len(centres) == 1 and centres[0].get_markeredgecolor() == "tab:orange"
    bounds_ax = figure.axes[1]
    legend = [text.get_text() for text in bounds_ax.get_legend().get_texts()]
    assert "least evaluated by the certifier (its boxes' points)" in legend
    assert "least at the 360 task samples (the report's tables)" in legend
    squares = [line for line in bounds_ax.get_lines() if line.get_marker() == "s"]
    evaluation = result.evaluation
    minima = np.min([evaluation.min_actuator_force] + [c.min_force for c in evaluation.cases], 0)
    np.testing.assert_allclose(squares[0].get_ydata(), minima)


def test_the_text_report_says_which_sampled_minimum_is_which() -> None:
    """Item 14: the certificate's least values are said to be the certifier's own evaluation
    points, the tables' the task's samples."""
    from preloadcli.reports.convert import check_report
    from preloadcli.reports.markdown import certificate_lines

    loaded = spec_from_dict(yaml.safe_load(PATH_SPEC.read_text()))
    result = check(loaded, DesignPreloads(TABLE_2, None, "Table 2"), certify=True)
    text = " ".join(certificate_lines(check_report(result)))
    assert "the least the certifier evaluated at its own boxes' points" in text
    assert "the margin tables give the minima at the task's 360 sampled poses" in text
    assert "least sampled" not in text
