"""Statics and stiffness studies: Secs. 6.1 and 6.3 of the paper, the singularity locator, CLI."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from preloadcli.analysis import robot_of
from preloadcli.analysis.studies import nearest_singularity, statics_study, stiffness_study
from preloadcli.cli import app
from preloadcli.core.robot import kinematics
from preloadcli.errors import SpecError
from preloadcli.spec import LoadedSpec, load_spec
from tests.conftest import SPECS
from tests.soundness import jacobians

SINGULARITY_SPEC = SPECS / "wei-simaan-2010-singularity.yaml"
STIFFNESS_SPEC = SPECS / "wei-simaan-2010-stiffness.yaml"
runner = CliRunner()


def _invoke(*args: str) -> tuple[int, str, str]:
    result = runner.invoke(app, list(args))
    return result.exit_code, result.stdout, result.stderr


@pytest.fixture(scope="module")
def sec61():  # type: ignore[no-untyped-def]
    return statics_study(load_spec(SINGULARITY_SPEC))


def test_sec61_manipulability_ratio_is_of_order_1e3(sec61) -> None:  # type: ignore[no-untyped-def]
    """Fig. 6(a): the ratio of J^T J_psi_q^T to J^T is "in the order of 10^3" along the path."""
    ratio = sec61.manipulability_ratio
    assert ratio.shape == (101,)
    assert np.all(np.floor(np.log10(ratio)) == 3)


def test_sec61_spring_map_is_better_conditioned(sec61) -> None:  # type: ignore[no-untyped-def]
    """Fig. 6(b): the inverse condition of J^T J_psi_q^T stays above that of J^T."""
    assert np.all(sec61.springs.inverse_condition_number > sec61.actuators.inverse_condition_number)


def test_sec61_path_moves_away_from_the_ill_conditioned_side(sec61) -> None:  # type: ignore[no-untyped-def]
    """Finding, not the paper's claim: under our conventions the path from A (20 mm) to
    B (-5 mm) does not approach a singularity. sigma_min(J^T) and 1/cond(J^T) are least at A,
    largest at the centre and only slightly smaller at B, and no pose is near singular."""
    sigma = sec61.actuators.smallest_singular_value
    inverse = sec61.actuators.inverse_condition_number
    assert np.argmin(sigma) == 0 and np.argmin(inverse) == 0
    assert sigma[-1] > 1.15 * sigma[0]
    assert inverse[-1] > 2.0 * inverse[0]
    assert not np.any(sec61.near_singular)


def test_locator_reports_no_singularity_where_det_j_keeps_its_sign() -> None:
    """Issue 15: at theta = 0 the Sec. 6.1 robot has no direct singularity in its reachable
    workspace: det J keeps its sign over every reachable grid pose (checked here on a random
    sample, independently of the scan's edges), and the scan says so rather than reporting
    the edge of a leg's reach as a singularity. Its pose of least sigma_min(J^T) is at most
    every Sec. 6.1 path pose's and every pose's of a random sample of the base triangle, their
    J by the oracle's finite differences (tests/soundness.py), not by the package's."""
    spec = load_spec(SINGULARITY_SPEC).spec
    found = nearest_singularity(spec, resolution=1e-3)
    assert not found.found and found.crossings == 0
    assert found.scanned_poses > 1000
    path = statics_study(load_spec(SINGULARITY_SPEC))
    assert found.smallest_singular_value <= path.actuators.smallest_singular_value.min()
    angles = np.deg2rad(90.0 + 120.0 * np.arange(3))
    vertices = spec.robot.base_radius * np.stack([np.cos(angles), np.sin(angles)], axis=-1)
    positions = np.random.default_rng(5).dirichlet([1.0, 1.0, 1.0], size=20_000) @ vertices
    poses = np.column_stack([positions, np.full(len(positions), found.pose[2])])
    j, _ = jacobians(spec.robot.model_dump(), poses)  # NaN where a leg cannot reach
    finite = np.all(np.isfinite(j), axis=(-1, -2))
    assert np.count_nonzero(finite) > 500
    sampled = np.linalg.svd(np.swapaxes(j[finite], -1, -2), compute_uv=False)[:, -1]
    assert found.smallest_singular_value <= sampled.min()
    rng = np.random.default_rng(3)
    sample = np.column_stack([rng.uniform(-0.06, 0.06, (20000, 2)), np.zeros(20000)])
    sample_kin = kinematics(robot_of(spec), sample)
    reached = np.all(sample_kin.reach > 0, axis=-1)
    signs = np.sign(np.linalg.det(sample_kin.j[reached]))
    assert reached.sum() > 1000 and np.all(signs == signs[0])


def test_locator_finds_a_true_singularity_of_the_sec62_robot() -> None:
    """The Sec. 6.2 robot at theta = -40 deg has a parallel singularity inside its workspace:
    det J changes sign across the reported pose, sigma_min(J^T) there is below 1e-3 of its
    value at the centre pose (0.0289 in SI), and the oracle's finite-difference J
    (tests/soundness.py) gives the same sigma_min there."""
    spec = load_spec(SPECS / "wei-simaan-2010-path.yaml").spec
    found = nearest_singularity(spec, resolution=5e-4, orientation=np.deg2rad(-40.0))
    assert found.found and found.crossings > 0
    assert found.smallest_singular_value < 1e-3 * 0.0289
    assert found.pose[2] == pytest.approx(np.deg2rad(-40.0))
    steps = np.array([[1e-4, 0, 0], [0, 1e-4, 0]])
    around = found.pose + np.vstack([steps, -steps])
    det = np.linalg.det(kinematics(robot_of(spec), around).j)
    assert np.sign(det[0]) != np.sign(det[2]) or np.sign(det[1]) != np.sign(det[3])
    j, _ = jacobians(spec.robot.model_dump(), found.pose[None])
    sigma = np.linalg.svd(j[0].T, compute_uv=False)
    # J by central differences agrees to ~1e-9 relative: sigma_min to that share of sigma_max
    assert abs(sigma[-1] - found.smallest_singular_value) <= 1e-8 * sigma[0]


def test_sec63_spi_are_positive_at_every_pose() -> None:
    """Fig. 11: the robot with flexures is stiffer by every index, at every pose of the path."""
    result = stiffness_study(load_spec(STIFFNESS_SPEC))
    assert result.indices.as_array().shape == (360, 4)
    assert np.all(result.indices.as_array() > 0.0)
    assert np.all(result.positive_definite)


def _with_actuator_stiffness(loaded: LoadedSpec) -> LoadedSpec:
    spec = loaded.spec
    if spec.actuators.stiffness is None:
        actuators = spec.actuators.model_copy(update={"stiffness": (2000.0, 2000.0, 2000.0)})
        spec = spec.model_copy(update={"actuators": actuators})
    return LoadedSpec(spec=spec, path=loaded.path, base_dir=loaded.base_dir)


#: Bundled paper tasks with their springs' rates (a spec whose springs.size `solve` chooses has
#: no rate until solved; `stiffness` refuses it).
RATED_TASKS = [
    p for p in sorted(SPECS.glob("wei-simaan-*.yaml")) if "\n  size:" not in p.read_text()
]


@pytest.mark.parametrize("path", RATED_TASKS, ids=lambda p: p.stem)
def test_k_flex_is_symmetric_positive_definite_on_the_bundled_tasks(path: Path) -> None:
    """Every bundled task (K_P 2000 N/m where the spec has none): Cholesky of K_flex exists."""
    result = stiffness_study(_with_actuator_stiffness(load_spec(path)))
    np.linalg.cholesky(result.k_flex)
    scale = np.max(np.abs(result.k_flex))
    np.testing.assert_allclose(
        result.k_flex, np.swapaxes(result.k_flex, -1, -2), rtol=0, atol=1e-13 * scale
    )
    assert np.all(result.positive_definite)


def test_missing_actuator_stiffness_is_a_spec_error_naming_it() -> None:
    with pytest.raises(SpecError, match=r"actuators\.stiffness"):
        stiffness_study(load_spec(SINGULARITY_SPEC))


# --- the command line --------------------------------------------------------------------------


def test_statics_prints_the_summary() -> None:
    code, out, err = _invoke("statics", str(SINGULARITY_SPEC))
    assert code == 0, err
    for text in ("manipulability ratio", "inverse condition", "No task pose", "Summary"):
        assert text in out
    assert "warning" not in err


def test_statics_json_has_per_pose_arrays_and_the_located_singularity() -> None:
    code, out, err = _invoke(
        "statics",
        str(SINGULARITY_SPEC),
        "-f",
        "json",
        "--locate-singularity",
        "--resolution",
        "1 mm",
    )
    assert code == 0, err
    document = json.loads(out)
    assert document["command"] == "statics"
    assert len(document["poses"]) == 101
    assert len(document["manipulability_ratio"]) == 101
    assert np.shape(document["actuator_map"]["force_ellipse_semi_axes"]) == (101, 2)
    assert np.shape(document["spring_map"]["force_ellipse_angles_deg"]) == (101, 2)
    found = document["nearest_singularity"]
    assert found["resolution"] == pytest.approx(1e-3)
    assert found["smallest_singular_value"] <= min(
        document["actuator_map"]["smallest_singular_value"]
    )


def test_statics_warns_on_stderr_near_a_singularity() -> None:
    """With the threshold lowered to 50 the start of the path (cond 98.9) is flagged."""
    code, out, err = _invoke("statics", str(SINGULARITY_SPEC), "--warn-condition", "50")
    assert code == 0
    assert "warning:" in err and "task pose 1" in err
    assert "Near a singularity" in out


def test_stiffness_markdown_to_a_file(tmp_path: Path) -> None:
    target = tmp_path / "stiffness.md"
    code, _, err = _invoke("stiffness", str(STIFFNESS_SPEC), "-o", str(target))
    assert code == 0, err
    text = target.read_text()
    assert text.startswith("# preload stiffness:")
    assert "| SPI 1 (Frobenius norm) |" in text


def test_stiffness_json_has_the_indices_per_pose() -> None:
    code, out, err = _invoke(
        "stiffness", str(STIFFNESS_SPEC), "--format", "json", "--vertex-map", "least_squares"
    )
    assert code == 0, err
    document = json.loads(out)
    assert document["vertex_map"] == "least_squares"
    assert np.shape(document["k_tilde_with"]) == (360, 3, 6)
    assert all(len(document["spi"][name]) == 360 for name in ("spi1", "spi2", "spi3", "spi4"))
    assert document["positive_definite"] is True


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (("stiffness", str(SINGULARITY_SPEC)), "actuators.stiffness"),
        (("statics", str(SINGULARITY_SPEC), "--warn-condition", "1"), "condition threshold"),
        (
            ("statics", str(SINGULARITY_SPEC), "--locate-singularity", "--resolution", "2 s"),
            "--resolution",
        ),
        (("stiffness", "no-such-spec.yaml"), "no-such-spec.yaml"),
    ],
    ids=["missing-actuator-stiffness", "threshold", "resolution-unit", "missing-file"],
)
def test_bad_input_exits_2_naming_the_problem(args: tuple[str, ...], needle: str) -> None:
    code, out, err = _invoke(*args)
    assert code == 2
    assert needle in err
    assert out == ""


def test_an_undefined_paper_vertex_map_falls_back_to_least_squares(tmp_path: Path) -> None:
    """Issue 23, item 6: a 3-RPR platform with tr P = rho_1,x + rho_2,y = -43.3 + 43.3 mm = 0
    at orientation 0, where Eq. 40's D is singular: by default the study uses the least-squares
    map and says so; ``--vertex-map paper`` is refused naming the option that works."""
    text = (SPECS / "3rpr.yaml").read_text()
    text = text.replace("anchor: [0 mm, -50 mm]", "anchor: [0 mm, 43.3 mm]")
    text = text.replace("anchor: [43.3 mm, 25 mm]", "anchor: [43.3 mm, -68.3 mm]")
    text = text.replace("  epsilon: 1 N\n", "  epsilon: 1 N\n  stiffness: 2000 N/m\n")
    spec = tmp_path / "trace.yaml"
    spec.write_text(text)
    code, out, err = _invoke("stiffness", str(spec), "--format", "json")
    assert code == 0, err
    document = json.loads(out)
    assert document["vertex_map"] == "least_squares"
    assert document["notes"][0].startswith("Vertex map least_squares, not the paper's: at task")
    code, explicit, err = _invoke(
        "stiffness", str(spec), "--format", "json", "--vertex-map", "least_squares"
    )
    assert code == 0, err
    assert json.loads(explicit)["spi"] == document["spi"]
    code, out, err = _invoke("stiffness", str(spec), "--vertex-map", "paper")
    assert code == 2 and out == ""
    assert err.startswith("error: --vertex-map 'paper': task pose 1 of ")
    assert "Eq. 40 is undefined" in err and "least_squares is defined at every orientation" in err
    # where the paper's map is defined, the default is still the paper's
    code, out, err = _invoke("stiffness", str(STIFFNESS_SPEC), "--format", "json")
    assert code == 0 and json.loads(out)["vertex_map"] == "paper"
