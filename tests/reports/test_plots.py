"""Figures (--plot): every figure of every bundled spec, file formats, the report's links, and
the error without matplotlib.

The figure size is ``plots.FIGURE_SIZE`` at ``plots.DPI`` (1000 x 600 pixels); a PNG is checked
by its signature and the width and height in its IHDR chunk (PNG specification, Sec. 11.2.2).
The disk spec is drawn at a coarser grid (1 mm instead of 0.5 mm) to keep the tests fast.
"""

from __future__ import annotations

import builtins
import json
import re
import sys
import xml.etree.ElementTree as ElementTree
from io import StringIO
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

from preloadcli import tasks
from preloadcli.analysis import DesignPreloads, check, solve
from preloadcli.analysis.studies import statics_study, stiffness_study
from preloadcli.analysis.sweep import radius_sweep, sweep_radii
from preloadcli.cli import app
from preloadcli.reports import captions, plots
from preloadcli.reports.progress import ProgressBar, estimated_poses
from preloadcli.spec import LoadedSpec, load_spec
from tests.conftest import SPECS

pytest.importorskip("matplotlib")

runner = CliRunner()
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
WIDTH, HEIGHT = (round(side * plots.DPI) for side in plots.FIGURE_SIZE)
BUNDLED = ("path", "circle-2mm", "disk", "singularity", "stiffness", "experiment")
#: The 2 mm circle's preloads by the paper method (exact kinematics, ``solve`` of
#: specs/wei-simaan-2010-circle-2mm.yaml): too small for the 10 mm disk (Sec. 6.2.2, Fig. 9).
SMALL_CIRCLE_PRELOADS = np.array([0.5611, 0.5992, 0.6367])
#: Wei & Simaan 2010, Table 3, last row (10 mm circle; = Table 2) [N m].
TABLE_3_LAST_ROW = np.array([0.6048, 0.8102, 0.9913])


def spec_file(name: str) -> Path:
    return SPECS / f"wei-simaan-2010-{name}.yaml"


def coarse_disk(folder: Path) -> Path:
    """The bundled disk spec at a 1 mm grid, written into ``folder``."""
    text = spec_file("disk").read_text(encoding="utf-8")
    assert "resolution: 0.5 mm" in text
    target = folder / "disk-coarse.yaml"
    target.write_text(text.replace("resolution: 0.5 mm", "resolution: 1 mm"), encoding="utf-8")
    return target


def loaded_spec(name: str, folder: Path) -> LoadedSpec:
    return load_spec(coarse_disk(folder) if name == "disk" else spec_file(name))


def assert_png(path: Path) -> None:
    """A PNG file of the stated size: signature, IHDR first, width and height."""
    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE, f"{path.name}: not a PNG"
    assert data[12:16] == b"IHDR", f"{path.name}: IHDR is not the first chunk"
    width = int.from_bytes(data[16:20], "big")
    height = int.from_bytes(data[20:24], "big")
    assert (width, height) == (WIDTH, HEIGHT), f"{path.name}: {width} x {height} pixels"


def assert_only(folder: Path, names: list[str]) -> None:
    """Exactly these files in the folder (no temporary file left behind), each a valid PNG."""
    assert sorted(p.name for p in folder.iterdir()) == sorted(names)
    for name in names:
        assert_png(folder / name)


@pytest.mark.parametrize("name", BUNDLED)
def test_solve_draws_every_figure_of_every_bundled_spec(name: str, tmp_path: Path) -> None:
    loaded = loaded_spec(name, tmp_path)
    result = solve(loaded)
    workspace = name == "disk"
    sweep = radius_sweep(loaded) if workspace else None
    calls: list[tuple[int, int]] = []
    folder = tmp_path / "figures" / "nested"  # created with its parents
    paths = plots.solve_figures(
        result, folder, sweep=sweep, progress=lambda done, total: calls.append((done, total))
    )
    expected = (
        ["solve-robot.png", "solve-boundary-forces.png", "solve-margin-map.png"]
        + ["solve-preload-vs-radius.png"]
        if workspace
        else ["solve-robot.png", "solve-forces.png"]
    )
    assert result.certification is not None  # solve certifies by default
    expected.append("solve-certificate.png")
    assert [p.name for p in paths] == expected
    assert calls == [(k + 1, len(expected)) for k in range(len(expected))]
    assert_only(folder, expected)


@pytest.mark.parametrize(
    ("name", "design", "expected"),
    [
        ("experiment", None, ["check-robot.png", "check-forces.png"]),
        (
            "disk",
            DesignPreloads(SMALL_CIRCLE_PRELOADS, None, "2 mm circle"),
            ["check-robot.png", "check-boundary-forces.png", "check-margin-map.png"],
        ),
    ],
)
def test_check_draws_forces_and_a_workspace_margin_map(
    name: str, design: DesignPreloads | None, expected: list[str], tmp_path: Path
) -> None:
    result = check(loaded_spec(name, tmp_path), design)
    paths = plots.check_figures(result, tmp_path / "figures")
    assert [p.name for p in paths] == expected
    assert_only(tmp_path / "figures", expected)


def test_statics_and_stiffness_draw_figs_5_6_10_11(tmp_path: Path) -> None:
    statics = statics_study(load_spec(spec_file("singularity")))
    stiffness = stiffness_study(load_spec(spec_file("stiffness")))
    names = [p.name for p in plots.statics_figures(statics, tmp_path)]
    names += [p.name for p in plots.stiffness_figures(stiffness, tmp_path)]
    assert names == [
        "statics-robot.png",
        "statics-force-ellipses.png",
        "statics-conditioning.png",
        "stiffness-robot.png",
        "stiffness-ellipses.png",
        "stiffness-indices.png",
    ]
    assert_only(tmp_path, names)


def test_svg_output_parses_as_svg_xml(tmp_path: Path) -> None:
    statics = statics_study(load_spec(spec_file("singularity")))
    paths = plots.statics_figures(statics, tmp_path, fmt="svg")
    assert [p.suffix for p in paths] == [".svg"] * 3
    for path in paths:
        root = ElementTree.parse(path).getroot()
        assert root.tag == "{http://www.w3.org/2000/svg}svg"
        assert root.get("width") == f"{plots.FIGURE_SIZE[0] * 72:g}pt"  # SVG is in points
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(p.name for p in paths)


def test_an_unknown_plot_format_is_refused(tmp_path: Path) -> None:
    statics = statics_study(load_spec(spec_file("singularity")))
    with pytest.raises(ValueError, match="fmt 'jpg': must be png or svg"):
        plots.conditioning_figure(tmp_path, statics, fmt="jpg")
    assert list(tmp_path.iterdir()) == []


def _links(markdown: str) -> list[str]:
    return re.findall(r"^!\[[^\]]+\]\(([^)]+)\)$", markdown, flags=re.MULTILINE)


def test_markdown_report_links_its_figures_relative_to_the_report(tmp_path: Path) -> None:
    spec = coarse_disk(tmp_path)
    out = tmp_path / "out"
    report = out / "report.md"
    result = runner.invoke(
        app,
        ["solve", str(spec), "--no-certify", "--format", "markdown", "--plot", str(out)]
        + ["-o", str(report)],
    )
    assert result.exit_code == 0, result.stderr
    text = report.read_text(encoding="utf-8")
    assert "\n## Figures\n" in text
    links = _links(text)
    assert links == [
        "solve-robot.png",
        "solve-boundary-forces.png",
        "solve-margin-map.png",
        "solve-preload-vs-radius.png",
    ]
    assert (
        "![Required preload against circle radius (Table 3)](solve-preload-vs-radius.png)" in text
    )
    for link in links:
        assert_png(out / link)
        assert f"wrote {out / link}" in result.stderr
    assert sorted(p.name for p in out.iterdir()) == sorted(links + ["report.md"])


def test_json_report_names_the_figures_from_its_own_folder(tmp_path: Path) -> None:
    reports, figures = tmp_path / "reports", tmp_path / "figures"
    reports.mkdir()
    output = reports / "check.json"
    result = runner.invoke(
        app,
        ["check", str(spec_file("experiment")), "--no-certify", "--plot", str(figures)]
        + ["-o", str(output)],
    )
    assert result.exit_code == 0, result.stderr
    document = json.loads(output.read_text(encoding="utf-8"))
    assert document["figures"] == ["../figures/check-robot.png", "../figures/check-forces.png"]
    for link in document["figures"]:
        assert_png(reports / link)


@pytest.mark.parametrize(
    ("command", "name"),
    [("statics", "singularity"), ("stiffness", "stiffness")],
)
def test_study_reports_link_their_figures(command: str, name: str, tmp_path: Path) -> None:
    result = runner.invoke(
        app,
        [
            command,
            str(spec_file(name)),
            "--format",
            "markdown",
            "--plot",
            str(tmp_path),
            "--plot-format",
            "svg",
        ],
    )
    assert result.exit_code == 0, result.stderr
    links = _links(result.stdout)
    assert len(links) == 3 and all(link.endswith(".svg") for link in links)
    for link in links:
        assert Path(link).is_file()
        ElementTree.parse(link)


def test_without_plots_the_report_has_no_figures(tmp_path: Path) -> None:
    result = runner.invoke(app, ["solve", str(spec_file("path")), "--format", "json"])
    assert result.exit_code == 0
    assert "figures" not in json.loads(result.stdout)
    result = runner.invoke(app, ["solve", str(spec_file("path")), "--format", "markdown"])
    assert "## Figures" not in result.stdout


@pytest.fixture
def no_matplotlib(monkeypatch: pytest.MonkeyPatch) -> None:
    """Make ``import matplotlib`` (and its submodules) raise ImportError, as if not installed."""
    for module in [m for m in sys.modules if m == "matplotlib" or m.startswith("matplotlib.")]:
        monkeypatch.delitem(sys.modules, module)
    real_import = builtins.__import__

    def fake_import(name: str, *args: Any, **kwargs: Any) -> Any:
        if name == "matplotlib" or name.startswith("matplotlib."):
            raise ImportError(f"No module named {name!r}")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", fake_import)


@pytest.mark.parametrize(
    ("command", "name"),
    [
        ("solve", "path"),
        ("check", "experiment"),
        ("statics", "singularity"),
        ("stiffness", "stiffness"),
    ],
)
@pytest.mark.usefixtures("no_matplotlib")
def test_plot_without_matplotlib_exits_2_with_the_install_hint(
    command: str, name: str, tmp_path: Path
) -> None:
    folder = tmp_path / "figures"
    result = runner.invoke(app, [command, str(spec_file(name)), "--plot", str(folder)])
    assert result.exit_code == 2
    assert "pip install 'preloadcli[plot]'" in result.stderr
    assert result.stdout == ""
    assert not folder.exists()


@pytest.mark.usefixtures("no_matplotlib")
def test_without_matplotlib_the_commands_still_work_without_plot() -> None:
    result = runner.invoke(app, ["solve", str(spec_file("path")), "--format", "json"])
    assert result.exit_code == 0, result.stderr


def test_plot_into_a_file_is_bad_input(tmp_path: Path) -> None:
    blocker = tmp_path / "taken"
    blocker.write_text("not a folder", encoding="utf-8")
    result = runner.invoke(app, ["solve", str(spec_file("path")), "--plot", str(blocker)])
    assert result.exit_code == 2
    assert "exists and is not a folder" in result.stderr


def test_radius_sweep_reproduces_the_ten_mm_circle_and_grows_with_radius(tmp_path: Path) -> None:
    """Table 3: preloads increase with the radius, and the last row (10 mm) equals the 10 mm
    path's solve (Table 2) by the same method, exact kinematics."""
    sweep = radius_sweep(load_spec(spec_file("disk")))
    np.testing.assert_allclose(sweep.radii, [2e-3, 4e-3, 6e-3, 8e-3, 10e-3])
    assert sweep.method == "paper" and sweep.failures == ()
    # the last row against the published Table 3 (= Table 2), within the exact-kinematics
    # tolerance of tests/data/README.md, then against the 10 mm path's own solve
    assert sweep.preloads.shape == (1, 5, 3)  # one orientation
    preloads = sweep.preloads[0]
    assert np.all(preloads[-1] >= TABLE_3_LAST_ROW)
    assert np.all(preloads[-1] - TABLE_3_LAST_ROW <= 0.012)
    path = solve(load_spec(spec_file("path")))
    np.testing.assert_allclose(preloads[-1], path.preloads, rtol=1e-12)
    small = solve(load_spec(spec_file("circle-2mm")))
    np.testing.assert_allclose(preloads[0], small.preloads, rtol=1e-12)
    assert np.all(np.diff(preloads, axis=0) > 0)


def test_radius_sweep_takes_the_method_and_reports_progress() -> None:
    loaded = load_spec(spec_file("disk"))
    calls: list[tuple[int, int]] = []
    robust = radius_sweep(
        loaded, method="robust", radii=np.array([5e-3, 10e-3]), progress=lambda *a: calls.append(a)
    )
    assert robust.method == "robust" and calls == [(1, 2), (2, 2)]
    paper = radius_sweep(loaded, radii=np.array([10e-3]))
    # the exact minimum never needs more preload energy than the paper's heuristic
    assert float(np.sum(robust.preloads[0, -1] ** 2)) < float(np.sum(paper.preloads[0, -1] ** 2))


def test_radius_sweep_needs_a_disk_workspace() -> None:
    with pytest.raises(ValueError, match="task.workspace.disk"):
        radius_sweep(load_spec(spec_file("path")))


def test_sweep_radii_step_two_mm_and_end_at_the_radius() -> None:
    np.testing.assert_allclose(sweep_radii(10e-3), [2e-3, 4e-3, 6e-3, 8e-3, 10e-3])
    np.testing.assert_allclose(sweep_radii(5e-3), [2e-3, 4e-3, 5e-3])
    np.testing.assert_allclose(sweep_radii(1e-3), [2e-4, 4e-4, 6e-4, 8e-4, 1e-3])


def test_estimated_poses_is_close_to_the_real_count(tmp_path: Path) -> None:
    loaded = load_spec(spec_file("disk"))
    workspace = loaded.spec.task.workspace
    assert workspace is not None
    real = len(tasks.task_poses(loaded.spec.task, loaded.base_dir)) + workspace.boundary_samples
    assert abs(estimated_poses(loaded.spec) - real) <= 0.02 * real
    assert estimated_poses(load_spec(spec_file("path")).spec) == 360


def test_progress_bar_is_silent_off_a_terminal() -> None:
    stream = StringIO()
    with ProgressBar("work", stream, terminal=False, total=3) as bar:
        for done in range(1, 4):
            bar.update(done, 3)
    assert stream.getvalue() == ""


def test_figure_captions_name_what_is_drawn() -> None:
    assert captions.figure_caption("out/solve-forces.png").startswith("Actuator forces along")
    assert captions.figure_caption("stiffness-indices.svg").startswith("Stiffness performance")
    assert captions.figure_caption("check-margin-map.png").startswith("Backlash margin")
    assert captions.figure_caption("my-figure.png") == "my figure"


def test_force_profile_is_drawn_for_a_failing_design(tmp_path: Path) -> None:
    """The 2 mm circle's preloads traced on the 10 mm circle under [0, 0, 1.73 N m] put
    actuators 1 and 2 into backlash (Sec. 6.2.2, Fig. 9): the figure is drawn for a failing
    design too, with the forces below the shaded threshold."""
    loaded = load_spec(spec_file("path"))
    result = check(loaded, DesignPreloads(SMALL_CIRCLE_PRELOADS, None, "2 mm circle"))
    assert result.evaluation.failing_actuators == [1, 2]
    path = plots.force_profile_figure(tmp_path, result.evaluation, result.spec)
    assert_png(path)
