"""The spec's two YAML loaders read a document alike: libyaml's parser (the fast path) and
PyYAML's pure-Python one (which defines what a spec's YAML is and every message about it)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml

from preloadcli.errors import SpecError
from preloadcli.spec import loading
from tests.conftest import ROOT, SPECS

pytestmark = pytest.mark.skipif(len(loading._LOADERS) < 2, reason="PyYAML without libyaml")

DOCUMENTS = [path.read_text(encoding="utf-8") for path in sorted(SPECS.glob("*.yaml"))] + [
    (ROOT / "preloadcli" / "templates" / "spec.yaml").read_text(encoding="utf-8"),
    "a: &x [1, 2.5e3, 1e-3, 0x1f, 2001-12-14, ~, yes, '3']\nb: *x\nc: {d: [e, {f: g}]}\n",
    "- 1.5e3\n- -2E-4\n- 1_000\n- .inf\n- -.nan\n- 'quoted: x'\n- |\n  block\n  text\n",
    "name: ünïcödé ✓\nlist:\n  - x\n  -\n  - - nested\n",
    "# header\n\ufeffa: 1\n",  # a byte order mark past the start: libyaml skips it, PyYAML not
    "---\n\ufeffb: 2\n",
]


def _marks(node: yaml.Node | None, found: list[tuple[str, int, int]]) -> list[tuple[str, int, int]]:
    if node is not None:
        found.append((node.tag, node.start_mark.line, node.start_mark.column))
        for kid in loading._children(node):
            _marks(kid, found)
    return found


def _read(text: str, tmp_path: Path, fast: bool) -> tuple[str, Any]:
    path = tmp_path / "spec.yaml"
    path.write_text(text, encoding="utf-8")
    loaders = loading._LOADERS
    loading._LOADERS = loaders if fast else loaders[:1]
    try:
        data, node = loading._read_yaml(path, "spec.yaml")
        return "read", (data, _marks(node, []))
    except SpecError as error:
        return "refused", str(error)
    finally:
        loading._LOADERS = loaders


@pytest.mark.parametrize("index", range(len(DOCUMENTS)))
def test_both_loaders_give_the_same_document_and_lines(index: int, tmp_path: Path) -> None:
    """The bundled specs and documents of every scalar kind: the same data (types included)
    and the same start line and column of every node (error messages cite them)."""
    fast = _read(DOCUMENTS[index], tmp_path, fast=True)
    slow = _read(DOCUMENTS[index], tmp_path, fast=False)
    assert fast[0] == "read"
    assert repr(fast[1]) == repr(slow[1])


@pytest.mark.parametrize(
    "text",
    [
        "schema_version: 1\nrobot: [1, 2\nname: x\n",  # libyaml words this error otherwise
        "a: 1\nb:\t2\n",  # a tab libyaml takes and PyYAML refuses
        "a: \x07\n",  # a control character
        "a: 1\na: 2\n",  # the spec's own rule
        "a: " + "[" * 200 + "]" * 200 + "\n",  # the spec's depth limit
        "x: !!python/object:os.system {}\n",
    ],
)
def test_a_refused_document_gets_the_pure_python_loaders_message(text: str, tmp_path: Path) -> None:
    fast = _read(text, tmp_path, fast=True)
    assert fast[0] == "refused"
    assert fast == _read(text, tmp_path, fast=False)


def test_a_plain_document_is_read_by_libyaml(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The fast path is taken (the tests above would pass if it never were), and not for a
    document with a byte order mark past its start (the reviewer's case)."""
    used: list[str] = []
    fast = loading._LOADERS[-1]

    def spy(text: str) -> Any:
        used.append(text)
        return fast(text)

    monkeypatch.setattr(loading, "_LOADERS", [*loading._LOADERS[:-1], spy])
    assert _read(DOCUMENTS[0], tmp_path, fast=True)[0] == "read"
    assert used == [DOCUMENTS[0]]
    _read("# header\n\ufeffa: 1\n", tmp_path, fast=True)
    assert len(used) == 1
