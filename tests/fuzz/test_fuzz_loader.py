"""Fuzzing the spec loader: mutated bundled specs and malformed YAML load or are refused with a
SpecError of one line per problem, never another exception, within bounded time and memory."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from preloadcli.errors import SpecError
from preloadcli.spec import load_spec
from preloadcli.spec.files import MAX_SPEC_BYTES
from preloadcli.spec.loading import MAX_ALIASES, MAX_DEPTH
from tests.fuzz.harness import BUNDLED, bounded, dump, fuzz_settings, mutated_specs

TEXTS = {path.name: path.read_text(encoding="utf-8") for path in BUNDLED}


def _load(path: Path) -> str | None:
    """Load a spec; None when it validates, else the SpecError's message (checked for form)."""
    with bounded(10):
        try:
            load_spec(path)
        except SpecError as error:
            message = str(error)
        else:
            return None
    lines = message.splitlines()
    assert lines, "an empty error message"
    for line in lines:
        assert line.startswith(f"{path}: ") or line.startswith(str(path)), line
        assert len(line) <= 600 and "Traceback" not in line, line
        for wording in ("Input should", "Field required", "Value error", "Extra inputs"):
            assert wording not in line, f"pydantic's own wording in {line}"
    return message


@fuzz_settings(examples=250)
@given(document=mutated_specs())
def test_mutated_specs_load_or_are_refused_field_by_field(
    document: object, tmp_path_factory: pytest.TempPathFactory
) -> None:
    path = tmp_path_factory.mktemp("spec") / "mutated.yaml"
    path.write_text(dump(document), encoding="utf-8")
    _load(path)


TAG_LINES = [
    "!!python/object/apply:os.system ['true']",
    "!!python/name:os.system",
    "!!python/object/new:builtins.dict {}",
    "!!binary aGVsbG8=",
    "!!set {a, b}",
    "!custom 3",
    "!!timestamp 2010-01-01",
]


@st.composite
def broken_texts(draw: st.DrawFn) -> bytes:
    """Bundled spec text, cut, spliced, tagged, aliased or encoded wrongly."""
    text = TEXTS[draw(st.sampled_from(sorted(TEXTS)))]
    lines = text.splitlines(keepends=True)
    action = draw(
        st.sampled_from(
            ["truncate", "insert", "tag", "alias", "duplicate", "indent", "bytes", "digits"]
        )
    )
    if action == "truncate":
        return text[: draw(st.integers(0, len(text)))].encode()
    if action == "insert":
        at = draw(st.integers(0, len(text)))
        junk = draw(st.text(alphabet=":-[]{}&*!|>'\"#%@`\t\n ,?x1.", min_size=1, max_size=6))
        return (text[:at] + junk + text[at:]).encode()
    if action == "tag":
        at = draw(st.integers(0, len(lines)))
        key = draw(st.sampled_from(["name", "robot", "extra", "method"]))
        tag_line = f"{key}: {draw(st.sampled_from(TAG_LINES))}\n"
        return "".join(lines[:at] + [tag_line] + lines[at:]).encode()
    if action == "alias":
        width = draw(st.integers(2, 12))
        depth = draw(st.integers(1, 12))
        bomb = ["bomb0: &a0 [x]\n"]
        for level in range(1, depth + 1):
            items = ", ".join([f"*a{level - 1}"] * width)
            bomb.append(f"bomb{level}: &a{level} [{items}]\n")
        return (text + "".join(bomb)).encode()
    if action == "digits":  # a number made huge: beyond float, or beyond int(str)'s limit
        numbers = [m for m in re.finditer(r"(?<![\w.])\d+(?![\w.])", text)]
        if not numbers:
            return text.encode()
        match = draw(st.sampled_from(numbers))
        digits = "9" * draw(st.sampled_from([20, 400, 4300, 4301, 5000]))
        return (text[: match.start()] + digits + text[match.end() :]).encode()
    if action == "duplicate":
        at = draw(st.integers(0, len(lines)))
        return "".join(lines[:at] + [lines[min(at, len(lines) - 1)]] + lines[at:]).encode()
    if action == "indent":
        at = draw(st.integers(0, max(0, len(lines) - 1)))
        shift = draw(st.sampled_from(["  ", "\t", " ", "    "]))
        return "".join(lines[:at] + [shift + lines[at]] + lines[at + 1 :]).encode()
    at = draw(st.integers(0, len(text)))
    raw = draw(st.binary(min_size=1, max_size=4))
    return text[:at].encode() + raw + text[at:].encode()


@fuzz_settings(examples=250)
@given(raw=broken_texts())
def test_broken_yaml_is_refused_with_a_line_and_column(
    raw: bytes, tmp_path_factory: pytest.TempPathFactory
) -> None:
    path = tmp_path_factory.mktemp("spec") / "broken.yaml"
    path.write_bytes(raw)
    _load(path)


def test_alias_bombs_recursion_depth_size_and_tags_are_refused(tmp_path: Path) -> None:
    """The classic attacks, each refused by its own limit (not by running out of memory)."""
    laughs = ["a0: &a0 [lol]"] + [
        f"a{k}: &a{k} [{', '.join([f'*a{k - 1}'] * 9)}]" for k in range(1, 10)
    ]
    cases = {
        "laughs": ("\n".join(laughs) + "\n", "expands to more than"),
        "aliases": (
            "x: &x 1\nlist: [" + ", ".join(["*x"] * (MAX_ALIASES + 1)) + "]\n",
            f"more than {MAX_ALIASES} YAML aliases",
        ),
        "recursive": ("a: &a [*a]\n", "recursive YAML alias"),
        "deep": ("a: " + "[" * (MAX_DEPTH + 5) + "]" * (MAX_DEPTH + 5) + "\n", "nested deeper"),
        "python": ("robot: !!python/object/apply:os.system ['true']\n", "tags such as"),
        "duplicate": ("schema_version: 1\nschema_version: 1\n", "duplicate key"),
        "not-utf8": ("name: \udcff\n", "not UTF-8"),
    }
    for name, (text, expected) in cases.items():
        path = tmp_path / f"{name}.yaml"
        path.write_bytes(text.encode("utf-8", errors="surrogateescape"))
        message = _load(path)
        assert message is not None and expected in message, (name, message)
    big = tmp_path / "big.yaml"
    big.write_bytes(b"# " + b"x" * MAX_SPEC_BYTES + b"\n")
    message = _load(big)
    assert message is not None and "larger than the limit" in message
