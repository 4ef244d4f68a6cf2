"""Issue 12, item 2: a singularity between samples is seen by the sampled solve and check.

The Sec. 6.2 robot at theta = -50 deg has a direct singularity on the x axis at x = +-14.45 mm
(det J changes sign there; found by a scan of 4001 poses, not assumed). Tasks whose samples
straddle it, but none of which is near it, used to be solved and checked as backlash-free.
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from preloadcli.analysis import robot_of
from preloadcli.cli import app
from preloadcli.core.robot import kinematics
from preloadcli.spec import spec_from_dict
from tests.conftest import SPECS

runner = CliRunner()


def _spec(task: dict[str, Any]) -> dict[str, Any]:
    data = yaml.safe_load((SPECS / "wei-simaan-2010-path.yaml").read_text())
    data = copy.deepcopy(data)
    data["task"] = task
    data["method"] = "robust"
    data["design"] = {"preloads": [0.6048, 0.8102, 0.9913]}
    return data


SEGMENT = {
    "path": {
        "segment": {"start": ["10 mm", "0 mm"], "end": ["18 mm", "0 mm"]},
        "orientation": "-50 deg",
        "samples": 5,
    }
}
ORIENTATIONS = {
    "workspace": {
        "disk": {"center": ["14.45 mm", "0 mm"], "radius": "0.2 mm"},
        "resolution": "0.1 mm",
        "orientation": {"min": "-56 deg", "max": "-44 deg", "samples": 2},
        "boundary_samples": 8,
    }
}
GRID = {
    "workspace": {
        "rectangle": {"min": ["13 mm", "-1 mm"], "max": ["16 mm", "1 mm"]},
        "resolution": "1 mm",
        "orientation": "-50 deg",
        "boundary_samples": 4,
    }
}


def test_the_samples_straddle_a_singularity_without_being_near_it() -> None:
    """The premise, checked independently: det J of the segment's five samples changes sign
    once (between 14 and 16 mm) and every sample is well conditioned."""
    spec = spec_from_dict(_spec(SEGMENT)).spec
    x = np.linspace(0.010, 0.018, 5)
    kin = kinematics(robot_of(spec), np.column_stack([x, 0 * x, np.full(5, np.deg2rad(-50))]))
    sign = np.sign(np.linalg.det(kin.j))
    assert np.count_nonzero(sign[1:] != sign[:-1]) == 1 and sign[2] != sign[3]
    assert np.all(np.linalg.cond(kin.j) < 1e-1 * spec.analysis.condition_limit)


@pytest.mark.parametrize(
    "task", [SEGMENT, ORIENTATIONS, GRID], ids=["path", "orientations", "grid"]
)
@pytest.mark.parametrize("command", ["solve", "check"])
def test_a_crossed_singularity_is_refused(
    task: dict[str, Any], command: str, tmp_path: Path
) -> None:
    path = tmp_path / "spec.yaml"
    path.write_text(yaml.safe_dump(_spec(task)))
    result = runner.invoke(app, [command, str(path)])
    assert result.exit_code == 2, result.output
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, result.stderr
    assert "det J changes sign" in lines[0] and "singularity" in lines[0]
    assert "-50.000 deg" in lines[0] or "-56.000 deg" in lines[0]


def test_paper_method_refuses_it_too(tmp_path: Path) -> None:
    data = _spec(SEGMENT)
    data["method"] = "paper"
    path = tmp_path / "spec.yaml"
    path.write_text(yaml.safe_dump(data))
    result = runner.invoke(app, ["solve", str(path)])
    assert result.exit_code == 2 and "det J changes sign" in result.stderr


def test_a_task_beside_the_singularity_passes(tmp_path: Path) -> None:
    """The same segment stopped short of the singularity is solved as before."""
    data = _spec(SEGMENT)
    data["task"]["path"]["segment"]["end"] = ["14 mm", "0 mm"]
    path = tmp_path / "spec.yaml"
    path.write_text(yaml.safe_dump(data))
    assert runner.invoke(app, ["solve", str(path)]).exit_code == 0
