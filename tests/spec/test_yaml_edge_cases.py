"""YAML that a faster parser (libyaml) reads without an error where PyYAML refuses it or reads
other data: the spec loader, PyYAML's pure-Python one, refuses or reads them as PyYAML does
(the adversarial pass of stop 34 found these against a libyaml fast path, since withdrawn)."""

from __future__ import annotations

from pathlib import Path

import pytest

from preloadcli.errors import SpecError
from preloadcli.spec import load_spec
from tests.conftest import SPECS

PAPER = (SPECS / "wei-simaan-2010-disk.yaml").read_text(encoding="utf-8")


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (("\nname:", "\nname: {a: disk - backlash-free?, b: 1}\nformer_name:"), "got '?'"),
        (("\nname:", "\nname: |#\n  x\nformer_name:"), "chomping or indentation indicators"),
        (("\nname:", "\nname: !\nformer_name:"), "name: must be a string, got null"),
    ],
)
def test_yaml_a_faster_parser_reads_otherwise_is_refused(
    tmp_path: Path, edit: tuple[str, str], message: str
) -> None:
    assert edit[0] in PAPER
    spec = tmp_path / "spec.yaml"
    spec.write_text(PAPER.replace(edit[0], edit[1], 1), encoding="utf-8")
    with pytest.raises(SpecError, match=message.replace("?", r"\?")):
        load_spec(spec)


def test_a_byte_order_mark_past_the_start_is_part_of_a_key(tmp_path: Path) -> None:
    spec = tmp_path / "spec.yaml"
    spec.write_text("# header\n\ufeff" + PAPER, encoding="utf-8")
    with pytest.raises(SpecError, match="unknown key"):
        load_spec(spec)
