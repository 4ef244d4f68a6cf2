"""A batch entry says why it did not pass (issue 22 item 4: no parsing of prose): the JUnit
type is read from the entry's ``failure``, whatever its message says."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import yaml

from preloadcli import api
from preloadcli.reports.batch import render_junit
from preloadcli.vocabulary import BatchFailure

SPECS = Path(__file__).resolve().parents[2] / "specs"


def test_the_junit_type_is_the_entrys_failure_not_its_words(tmp_path: Path) -> None:
    good = tmp_path / "good.yaml"
    good.write_text((SPECS / "wei-simaan-2010-path.yaml").read_text())
    bad = yaml.safe_load((SPECS / "wei-simaan-2010-path.yaml").read_text())
    bad["springs"]["stiffness"] = "-1 N*m/rad"  # an invalid spec
    (tmp_path / "bad.yaml").write_text(yaml.safe_dump(bad))
    report = api.batch([good, tmp_path / "bad.yaml"], jobs=1, certify=False)
    by_path = {Path(entry.path).name: entry for entry in report.specs}
    assert by_path["good.yaml"].failure is None
    assert by_path["bad.yaml"].failure is BatchFailure.invalid_spec

    # a message that reads like a timeout and a backlash changes nothing: the field decides
    entry = by_path["bad.yaml"].model_copy(update={"message": "timed out: backlash possible"})
    changed = report.model_copy(update={"specs": [by_path["good.yaml"], entry]})
    cases = {c.get("name"): c for c in ET.fromstring(render_junit(changed)).iter("testcase")}
    error = cases[entry.path].find("error")
    assert error is not None and error.get("type") == "invalid spec"
    assert cases[by_path["good.yaml"].path].find("error") is None
