"""Issue 22's proof of the registry: a new architecture is its module, its spec fixtures and its
tests. The five-bar (2-RRR) was added so; this lists its files and fails when preloadcli/ names
it anywhere but its module and the registry's entry."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: What adding the five-bar took: its module, its fixtures and example, its tests.
FIVE_BAR_FILES = {
    "module": ["preloadcli/core/architectures/five_bar.py"],
    "fixtures": ["specs/five-bar.yaml", "tests/architectures/five_bar.py"],
    "example": ["examples/design_five_bar.py"],
    "tests": [
        "tests/core/test_five_bar.py",
        "tests/core/test_five_bar_certified.py",
        "tests/core/test_five_bar_paper.py",
        "tests/solvers/test_five_bar_robust.py",
        "tests/spec/test_five_bar_spec.py",
        "tests/e2e/test_five_bar_cli.py",
    ],
}

#: Where preloadcli/ may name it: its module and the registry's entry.
ALLOWED = {"preloadcli/core/architectures/five_bar.py", "preloadcli/core/architectures/__init__.py"}

#: How code or prose would name it.
NAMES = re.compile(r"five[-_ ]?bar|fivebar|2-RRR|2RRR|\bRR?R5\b", re.IGNORECASE)


def test_the_files_a_new_architecture_needs_exist() -> None:
    missing = [path for paths in FIVE_BAR_FILES.values() for path in paths]
    missing = [path for path in missing if not (ROOT / path).is_file()]
    assert missing == []


def test_the_five_bar_is_named_only_by_its_own_module_and_the_registry() -> None:
    """Every other layer reads the registry (an architecture's declarations), never a name."""
    named = []
    for path in sorted((ROOT / "preloadcli").rglob("*")):
        relative = path.relative_to(ROOT).as_posix()
        if not path.is_file() or path.suffix not in (".py", ".md", ".yaml", ".txt", ".json"):
            continue
        if relative in ALLOWED:
            continue
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if NAMES.search(line):
                named.append(f"{relative}:{number}: {line.strip()}")
    assert named == [], "\n".join(named)


def test_the_test_finds_a_name_where_one_is_written(tmp_path: Path) -> None:
    """The pattern catches the ways a name would be written (so the test above can fail)."""
    for text in ("a five-bar's", "FIVE_BAR", "FiveBarLeg", "five bar", "2-RRR", "fivebar"):
        assert NAMES.search(text), text
    for text in ("3-RRR", "five", "bar", "RRR", "2-RPR"):
        assert not NAMES.search(text), text
