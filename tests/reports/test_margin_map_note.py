"""The note a check report gives when it holds no margin map (issue 24, left alone in stop 33).

It said "write it as CSV with --map FILE" even to a user who had passed ``--map``: it now says
what ``--map`` writes, which is true with and without it.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from preloadcli.cli import app
from tests.conftest import SPECS


@pytest.mark.parametrize("mapped", [False, True])
def test_a_grid_beyond_the_json_limit_names_what_the_map_holds(
    tmp_path: Path, mapped: bool
) -> None:
    data = copy.deepcopy(yaml.safe_load((SPECS / "wei-simaan-2010-disk.yaml").read_text()))
    data["task"]["workspace"]["resolution"] = "2 mm"
    spec = tmp_path / "disk.yaml"
    spec.write_text(yaml.safe_dump(data))
    out = tmp_path / "report.json"
    args = [
        "check",
        str(spec),
        "--preloads",
        "0.6048,0.8102,0.9913",
        "--no-certify",
        "-o",
        str(out),
    ]
    if mapped:
        args += ["--map", str(tmp_path / "map.csv")]
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr("preloadcli.analysis.verification.PER_POSE_LIMIT", 10)
        patch.setattr("preloadcli.reports.convert.MARGIN_MAP_JSON_LIMIT", 10)
        result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    report = json.loads(out.read_text())
    assert report["margin_map"] is None
    (note,) = [n for n in report["notes"] if n.startswith("margin_map:")]
    assert "exceed 10 for a JSON report" in note
    assert "the CSV that --map FILE writes holds every pose" in note
    assert "write it" not in note  # no instruction to do what --map may already have done
    if mapped:
        rows = (tmp_path / "map.csv").read_text().splitlines()
        assert len(rows) > 11  # header and every grid pose: more than the limit
