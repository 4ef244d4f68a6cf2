"""The paper's published numbers through the whole pipeline: spec file -> solve -> report.

Reference values and their sources are listed in tests/data/README.md.
"""

from __future__ import annotations

import numpy as np

from preloadcli.analysis import solve
from preloadcli.spec import load_spec
from tests.conftest import SPECS

#: Wei & Simaan 2010, Table 2 (and Table 3, last row): preloads for the 10 mm circle [N m],
#: printed to 4 decimals.
TABLE_2 = np.array([0.6048, 0.8102, 0.9913])


def test_table_2_exact_kinematics_from_the_bundled_spec() -> None:
    """Exact kinematics: within 0.012 N m of Table 2 and not below it (conventions.md)."""
    result = solve(load_spec(SPECS / "wei-simaan-2010-path.yaml"))
    assert np.all(result.preloads >= TABLE_2)
    assert np.all(result.preloads - TABLE_2 <= 0.012)
    np.testing.assert_allclose(result.assembly_angles, result.preloads / 1.0)  # K_S = 1 N m/rad
    assert result.evaluation.backlash_free  # Sec. 6.2.1: "all points ... verified"


def test_table_2_integrated_psi_24_steps_from_the_bundled_spec() -> None:
    """The diagnostic integrated-psi mode, 24 forward-Euler steps: within 6e-4 N m."""
    result = solve(load_spec(SPECS / "wei-simaan-2010-path.yaml"), psi_mode="integrated", steps=24)
    np.testing.assert_allclose(result.preloads, TABLE_2, rtol=0, atol=6e-4)
    assert result.requirement.poses.shape[0] == 24


def test_table_3_last_row_from_the_disk_workspace() -> None:
    """Sec. 6.2.2: the 10 mm disk's preloads come from its boundary circle, i.e. Table 2 again."""
    disk = solve(load_spec(SPECS / "wei-simaan-2010-disk.yaml"))
    path = solve(load_spec(SPECS / "wei-simaan-2010-path.yaml"))
    np.testing.assert_allclose(disk.preloads, path.preloads, rtol=1e-12)
    assert disk.evaluation.backlash_free  # "no backlash ... at all points within the workspace"
    assert disk.evaluation.poses.shape[0] > 1000  # the whole grid was evaluated, not the boundary


def test_table_3_preloads_grow_with_the_circle_radius() -> None:
    """Table 3: "increased preload requirements as the workspace radius increases"."""
    small = solve(load_spec(SPECS / "wei-simaan-2010-circle-2mm.yaml")).preloads
    large = solve(load_spec(SPECS / "wei-simaan-2010-path.yaml")).preloads
    assert np.all(small < large)


def test_fig_8_pure_moment_case_and_its_boundary() -> None:
    """Fig. 8: [0, 0, 1.73 N m] is backlash-free, and 3 N m (Fig. 8(c)) is beyond the boundary."""
    result = solve(load_spec(SPECS / "wei-simaan-2010-path.yaml"))
    case = next(c for c in result.evaluation.cases if np.allclose(c.wrench, [0, 0, 1.73]))
    assert case.backlash_free
    assert case.max_scale is not None
    assert 1.73 < 1.73 * case.max_scale < 3.0
