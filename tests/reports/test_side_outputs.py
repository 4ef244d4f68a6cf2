"""Per-pose side outputs (issues 15 and 16): ``check --map`` (CSV or NPZ) and ``check --forces``;
the vectorised CSV writer gives Python's ``% .8e`` text for every number, and the JSON report
writes numeric arrays on one line."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from preloadcli.analysis import DesignPreloads, check
from preloadcli.analysis.forces import path_forces
from preloadcli.cli import app
from preloadcli.reports.convert import check_report
from preloadcli.reports.output import to_json
from preloadcli.reports.tables import BLOCK_ROWS, NumericTable, csv_chunks, format_rows
from preloadcli.spec import load_spec
from tests.conftest import SPECS

PATH_SPEC = SPECS / "wei-simaan-2010-path.yaml"
DISK_SPEC = SPECS / "wei-simaan-2010-disk.yaml"
#: Wei & Simaan 2010, Table 2 [N m].
TABLE_2 = "0.6048,0.8102,0.9913"
runner = CliRunner()


def _reference(values: np.ndarray) -> bytes:
    return "".join(",".join(f"{v: .8e}" for v in row) + "\n" for row in values.tolist()).encode()


def test_the_vectorised_writer_is_python_formatting_across_magnitudes() -> None:
    rng = np.random.default_rng(16)
    values = rng.normal(size=(3000, 4)) * 10.0 ** rng.integers(-97, 98, (3000, 4))
    values[0] = [0.0, -0.0, 1.0, -1.0]
    values[1] = [999999999.5, 9.9999999995, 99999999.95, 1e-5]  # mantissa carries
    values[2] = [0.1, 1e97, -9.99999999999e97, 123456789012.0]
    values[3] = [2.0**-300 * 3, 5e-98, 1e-97, 7e97]
    assert format_rows(values) == _reference(values)


def test_the_vectorised_writer_rounds_halves_exactly() -> None:
    """Mantissas m + 0.5 (exact and not exactly representable) at many scales: where scaling
    could round the wrong way, Python's correctly rounded digits are taken."""
    rng = np.random.default_rng(3)
    mantissa = rng.integers(10**8, 10**9, 4000)
    values = ((mantissa + 0.5) * 10.0 ** rng.integers(-30, 30, 4000)).reshape(-1, 2)
    assert format_rows(values) == _reference(values)


def test_non_finite_and_three_digit_exponents_fall_back_to_python() -> None:
    values = np.array([[np.nan, np.inf, -np.inf, 1e-300, 1e200]])
    assert format_rows(values) == _reference(values)
    assert format_rows(values) == b" nan, inf,-inf, 1.00000000e-300, 1.00000000e+200\n"


def test_csv_chunks_stream_a_table_in_blocks() -> None:
    rows = np.arange(3 * (2 * BLOCK_ROWS + 5), dtype=np.float64).reshape(-1, 3) / 7
    table = NumericTable(header=("a [m]", "b", "c"), rows=rows, arrays={})
    chunks = list(csv_chunks(table))
    assert chunks[0] == b"a [m],b,c\n" and len(chunks) == 1 + 3
    assert b"".join(chunks[1:]) == _reference(rows)
    with pytest.raises(ValueError, match="3 columns"):
        list(csv_chunks(NumericTable(header=("a", "b", "c"), rows=rows[:, :2], arrays={})))


def test_margin_map_csv_and_npz_hold_the_json_margin_map(tmp_path: Path) -> None:
    """The map is of the sampled grid, certified or not: the sampled verdict (--no-certify)
    keeps the three checks to a second."""
    csv_file, npz_file = tmp_path / "map.csv", tmp_path / "map.npz"
    check = ["check", str(DISK_SPEC), "--preloads", TABLE_2, "--no-certify"]
    result = runner.invoke(app, [*check, "--map", str(csv_file), "-f", "json"])
    assert result.exit_code == 0, result.stderr
    document = json.loads(result.stdout)
    assert runner.invoke(app, [*check, "--map", str(npz_file)]).exit_code == 0
    reference = document["margin_map"]
    with csv_file.open() as stream:
        rows = list(csv.reader(stream))
    assert rows[0] == [
        "x [mm]", "y [mm]", "theta [deg]", "force_1 [N]", "force_2 [N]", "force_3 [N]",
        "margin [N]",
    ]  # fmt: skip
    table = np.array(rows[1:], dtype=np.float64)
    assert table.shape == (document["task"]["grid_poses"], 7)
    np.testing.assert_allclose(table[:, 0], np.array(reference["x"]) * 1e3, rtol=5e-9, atol=0)
    np.testing.assert_allclose(table[:, 6], reference["margin"], rtol=5e-9)
    np.testing.assert_allclose(table[:, 3:6].min(axis=1) + 1.0, table[:, 6], rtol=1e-8)
    with np.load(npz_file) as arrays:  # SI, exactly the JSON's numbers
        for key in ("x", "y", "theta", "margin", "limiting_actuator"):
            assert arrays[key].tolist() == reference[key], key
        assert arrays["forces"].shape == (len(reference["x"]), 3)
        assert str(arrays["effort_unit"]) == "N"
    again = tmp_path / "again.npz"
    runner.invoke(app, [*check, "--map", str(again)])
    assert again.read_bytes() == npz_file.read_bytes()  # no timestamps


def test_forces_along_a_path_match_the_check(tmp_path: Path) -> None:
    """The forces are the check's; the spring torques, recomputed from the kinematics, span
    the check's torque range and equal the preloads at the home pose (the path's start)."""
    target = tmp_path / "forces.csv"
    result = runner.invoke(
        app,
        ["check", str(PATH_SPEC), "--preloads", TABLE_2, "--no-certify", "--forces", str(target)]
        + ["-f", "json"],
    )
    assert result.exit_code == 0, result.stderr
    document = json.loads(result.stdout)
    with target.open() as stream:
        rows = list(csv.reader(stream))
    header = rows[0]
    cases = len(document["cases"])
    assert header[3:6] == ["force_1 [N]", "force_2 [N]", "force_3 [N]"]
    assert header[-3:] == [f"spring_torque_{i} [N m]" for i in (1, 2, 3)]
    assert len(header) == 3 + 3 + 3 * cases + 3 and header[6] == "case_1 force_1 [N]"
    table = np.array(rows[1:], dtype=np.float64)
    assert table.shape[0] == document["evaluated_poses"]
    np.testing.assert_allclose(table[:, 3:6].min(axis=0), document["min_actuator_force"], rtol=5e-9)
    for k, case in enumerate(document["cases"]):
        columns = table[:, 6 + 3 * k : 9 + 3 * k]
        np.testing.assert_allclose(columns.min(axis=0), case["min_actuator_force"], rtol=5e-9)
    torques = table[:, -3:]
    limits = document["limits"]
    np.testing.assert_allclose(torques.min(axis=0), limits["spring_torque_min"], rtol=5e-9)
    np.testing.assert_allclose(torques.max(axis=0), limits["spring_torque_max"], rtol=5e-9)
    np.testing.assert_allclose(torques[0], [0.6048, 0.8102, 0.9913], rtol=5e-9)


def test_forces_across_chunks_are_continuous(monkeypatch: pytest.MonkeyPatch) -> None:
    """Chunked kinematics give the same torques as one chunk (the angles unwrapped across)."""
    from preloadcli.analysis import forces

    loaded = load_spec(PATH_SPEC)
    result = check(loaded, DesignPreloads(np.array([0.6, 0.8, 1.0]), None, "test"))
    whole = path_forces(result).spring_torques
    monkeypatch.setattr(forces, "CHUNK_POSES", 7)
    np.testing.assert_allclose(path_forces(result).spring_torques, whole, rtol=0, atol=1e-12)


def test_forces_of_a_workspace_name_the_margin_map() -> None:
    result = runner.invoke(
        app, ["check", str(DISK_SPEC), "--preloads", TABLE_2, "--forces", "f.csv"]
    )
    assert result.exit_code == 2 and "--map FILE" in result.stderr
    assert not Path("f.csv").exists()


def test_json_numeric_arrays_are_on_one_line_and_parse_as_before() -> None:
    """Compact arrays: the margin map's lines do not grow with the grid, and the document is
    the model's dump exactly."""
    loaded = load_spec(DISK_SPEC)
    result = check(loaded, DesignPreloads(np.array([0.6048, 0.8102, 0.9913]), None, "test"))
    report = check_report(result)
    text = to_json(report)
    assert json.loads(text) == report.model_dump(mode="json")
    lines = text.splitlines()
    map_lines = [line for line in lines if line.startswith('    "margin": [')]
    assert len(map_lines) == 1 and map_lines[0].rstrip(",").count(",") == result.grid_size - 1
    assert '  "home_pose": [0.01,0.0,0.0],' in lines
    assert len(lines) < 400  # independent of the grid's size
