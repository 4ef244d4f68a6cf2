"""Issue 24: the attribute docstrings of the spec's and the reports' models become their fields'
descriptions as pydantic's ``use_attribute_docstrings`` made them, read once per module
(:mod:`preloadcli.spec.docstrings`) instead of by a walk of the interpreter's frames."""

from __future__ import annotations

import importlib.util
import json
import sys
import textwrap
import zlib
from pathlib import Path
from typing import Any

import pytest
from pydantic import BaseModel, ConfigDict
from pydantic._internal._docs_extraction import extract_docstrings_from_cls

import preloadcli.reports.models  # noqa: F401  (defines the report models)
from preloadcli.reports.models.common import ReportModel
from preloadcli.spec.docstrings import (
    BUNDLE,
    attribute_docstrings,
    bundle,
    bundled_classes,
    source_classes,
)
from preloadcli.spec.fields import SpecModel


def _subclasses(base: type) -> list[type]:
    found: list[type] = []
    for sub in base.__subclasses__():
        found += [sub, *_subclasses(sub)]
    return found


MODELS = sorted(
    {*_subclasses(SpecModel), *_subclasses(ReportModel)},
    key=lambda model: f"{model.__module__}.{model.__qualname__}",
)


def test_every_model_of_the_spec_and_the_reports_is_found() -> None:
    assert len(MODELS) > 80


@pytest.mark.parametrize("model", MODELS, ids=lambda model: model.__qualname__)
def test_the_docstrings_are_those_pydantic_reads(model: type) -> None:
    """pydantic's reader finding the class by :mod:`inspect` (its Python >= 3.13 way) reads
    the same attribute docstrings (none for a model made by ``create_model``)."""
    assert attribute_docstrings(model) == extract_docstrings_from_cls(model, use_inspect=True)


SOURCE = '''
from typing import Any

from pydantic import Field


def build(base: Any) -> Any:
    class Inner(base):
        x: int = 0
        """Inside a function."""

    return Inner


def twice(base: Any) -> Any:
    class Twice(base):
        x: int = 0

    class Twice(base):  # noqa: F811
        y: int = 0

    return Twice


class Section(BASE):
    """A section."""

    plain: int
    """A plain field,
       its docstring indented."""
    with_default: float = 1.5
    """With a default."""
    explicit: int = Field(0, description="explicit wins")
    """Not the description."""
    _assigned = 3
    """After an assignment (a private attribute): documents nothing."""
    after_private: int = 0
    later: str = "a"

    """Separated by a blank line: still right after the assignment."""
    undocumented: int = 0

    def method(self) -> None:
        """A method."""

    after_method: int = 0
    """After a method."""

    class Nested(BASE):
        inner: int = 0
        """The nested class's field."""

    nested: Nested | None = None
    """The nested section."""


if True:
    class Guarded(BASE):
        flag: bool = False
        """In an if block."""
'''


def _module(tmp_path: Path, name: str, base: str) -> Any:
    """``SOURCE`` as a module of its own, its models derived from ``base``."""
    path = tmp_path / f"{name}.py"
    header = f"from {base.rpartition('.')[0]} import {base.rpartition('.')[2]} as BASE\n"
    path.write_text(header + textwrap.dedent(SOURCE), encoding="utf-8")
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


class PydanticDocumented(BaseModel):
    """The reference: SpecModel's configuration with pydantic's own
    ``use_attribute_docstrings`` (its walk of the frames)."""

    model_config = ConfigDict(
        extra="forbid", frozen=True, allow_inf_nan=False, use_attribute_docstrings=True
    )


def test_the_descriptions_are_those_of_pydantics_own_reader(tmp_path: Path) -> None:
    """The same source, once on SpecModel and once on pydantic's own reader: the same
    descriptions field by field and the same JSON Schema, nested and guarded classes
    included."""
    ours = _module(tmp_path, "docstrings_ours", "preloadcli.spec.fields.SpecModel")
    theirs = _module(tmp_path, "docstrings_theirs", f"{__name__}.PydanticDocumented")
    try:
        for name in ("Section", "Guarded"):
            mine, reference = getattr(ours, name), getattr(theirs, name)
            described = {k: f.description for k, f in mine.model_fields.items()}
            assert described == {k: f.description for k, f in reference.model_fields.items()}
            assert mine.model_json_schema() == reference.model_json_schema()
        section = ours.Section.model_fields
        assert section["plain"].description == "A plain field,\nits docstring indented."
        assert section["explicit"].description == "explicit wins"
        assert section["later"].description is not None
        assert section["undocumented"].description is None
        assert section["after_private"].description is None
        assert section["after_method"].description == "After a method."
        assert ours.Section.Nested.model_fields["inner"].description == (
            "The nested class's field."
        )
        inner, reference = ours.build(SpecModel), theirs.build(PydanticDocumented)
        assert inner.model_fields["x"].description == "Inside a function."
        assert inner.model_json_schema() == reference.model_json_schema()
        with pytest.raises(TypeError, match="two classes named twice.<locals>.Twice"):
            ours.twice(SpecModel)
    finally:
        del sys.modules["docstrings_ours"], sys.modules["docstrings_theirs"]


def test_the_bundled_docstrings_are_those_of_the_sources() -> None:
    """The bundle holds every module of the models, read as its source reads today (a module
    edited since, its CRC-32 differing, is read again at run time: slower, never stale)."""
    modules = sorted({model.__module__ for model in MODELS})
    bundled = json.loads(BUNDLE.read_text(encoding="utf-8"))
    assert sorted(bundled) == modules, "regenerate: python -m preloadcli.reports.schema"
    today = bundle(modules)
    for module in modules:
        assert bundled[module]["classes"] == today[module]["classes"], (
            f"{module}: the bundled docstrings are stale; regenerate: "
            "python -m preloadcli.reports.schema"
        )


def test_a_source_unlike_the_bundled_one_is_read_again() -> None:
    source = textwrap.dedent(
        '''
        class Section:
            field: int = 0
            """Its meaning."""
        '''
    ).encode()
    read = {"Section": {"field": "Its meaning."}}
    assert source_classes(source) == read
    other = {"Section": {"field": "Another meaning."}}
    assert bundled_classes(source, {"crc32": zlib.crc32(source), "classes": other}) == other
    assert bundled_classes(source, {"crc32": zlib.crc32(source) ^ 1, "classes": other}) == read
    assert bundled_classes(source, None) == read
