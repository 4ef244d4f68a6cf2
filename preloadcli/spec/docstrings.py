"""Attribute docstrings as the descriptions of a model's fields, each module's source read once.

A spec section or a report part documents a field by a string under it::

    class Springs(SpecModel):
        stiffness: Stiffness
        \"\"\"Torsional stiffness of each spring [N m/rad].\"\"\"

and that string is the field's description in the JSON Schema. pydantic's own
``use_attribute_docstrings`` does the same, but on Python < 3.13 it finds each class's source by
walking the interpreter's frames and calling :func:`inspect.getmodule` on each: about 0.35 s of
every start-up for the hundred models of the spec and the reports (issue 24). Here each module is
read once and every class of it found by its qualified name; the docstrings read are bundled
with the package (:data:`BUNDLE`), so that a module whose source is the one bundled is not
parsed at all (parsing the nine modules of models takes about 60 ms). The rule is pydantic's
(``pydantic._internal._docs_extraction``): a string statement right after an annotated
assignment documents that name, cleaned as :func:`inspect.cleandoc` cleans a docstring, and an
explicit ``Field(description=...)`` wins.

A model using this sets ``defer_build=True`` and calls :func:`describe_fields` from its
``__pydantic_init_subclass__`` (after pydantic collected the fields, before any schema is built;
the schema is built at its first use).
"""

from __future__ import annotations

import ast
import inspect
import json
import sys
import zlib
from collections.abc import Iterable
from functools import cache
from pathlib import Path
from typing import Any

__all__ = [
    "BUNDLE",
    "BUNDLE_FILE",
    "attribute_docstrings",
    "bundle",
    "bundled_classes",
    "describe_fields",
    "source_classes",
]


def _documented(node: ast.ClassDef) -> dict[str, str]:
    """The attribute docstrings of a class body, as pydantic's ``DocstringVisitor`` reads them:
    a string statement documents the name of the last annotated assignment if that assignment
    is the statement right before it."""
    found: dict[str, str] = {}
    target: str | None = None
    previous: ast.stmt | None = None
    for statement in node.body:
        if isinstance(statement, ast.AnnAssign):
            if isinstance(statement.target, ast.Name):
                target = statement.target.id
        elif (
            isinstance(statement, ast.Expr)
            and isinstance(statement.value, ast.Constant)
            and isinstance(statement.value.value, str)
            and isinstance(previous, ast.AnnAssign)
        ):
            if target:
                found[target] = inspect.cleandoc(statement.value.value)
            target = None
        previous = statement
    return found


#: The statement lists of a compound statement (an ``except`` clause has a ``body`` too).
_BLOCKS = ("body", "orelse", "finalbody", "handlers")

#: The attribute docstrings of the documented models' modules, read from their sources and
#: bundled with the package (``python -m preloadcli.reports.schema`` writes it beside the
#: schemas): by module, the CRC-32 of the source it was read from and its classes (as
#: :func:`source_classes` gives them). A module whose source differs from that is read again.
BUNDLE = Path(__file__).with_name("docstrings.json")
#: The bundle's place in the repository (for :mod:`preloadcli.reports.schema`).
BUNDLE_FILE = Path("preloadcli", "spec", BUNDLE.name)

Classes = dict[str, dict[str, str] | None]

#: The modules read so far (by :func:`attribute_docstrings`): those the bundle holds.
_READ: set[str] = set()


def source_classes(source: bytes, path: str = "<source>") -> Classes:
    """Every class of a module's source by its qualified name (``Outer.Inner``,
    ``function.<locals>.Local``): its attribute docstrings, or None where two classes share that
    name."""
    classes: Classes = {}

    def visit(statements: list[Any], prefix: str) -> None:
        for statement in statements:
            if isinstance(statement, ast.ClassDef):
                name = prefix + statement.name
                classes[name] = None if name in classes else _documented(statement)
                visit(statement.body, name + ".")
            elif isinstance(statement, ast.FunctionDef | ast.AsyncFunctionDef):
                visit(statement.body, f"{prefix}{statement.name}.<locals>.")
            else:
                for block in _BLOCKS:  # if, for, while, with, try: their statements
                    visit(getattr(statement, block, []), prefix)

    visit(ast.parse(source, filename=path).body, "")
    return classes


def bundled_classes(source: bytes, entry: Any, path: str = "<source>") -> Classes:
    """A module's classes (:func:`source_classes`): the bundle's ``entry`` where it was read
    from this very source (its CRC-32), else read from the source now."""
    if isinstance(entry, dict) and entry.get("crc32") == zlib.crc32(source):
        classes: Classes = entry["classes"]
        return classes
    return source_classes(source, path)


def _source(module: str) -> tuple[bytes, str] | None:
    """A module's source and its file, or None where it has no source file."""
    path = getattr(sys.modules.get(module), "__file__", None)
    if path is None or not path.endswith(".py"):
        return None
    with open(path, "rb") as file:
        return file.read(), path


@cache
def _bundle() -> dict[str, Any]:
    """The bundle by module; empty where it cannot be read."""
    try:
        found = json.loads(BUNDLE.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    return found if isinstance(found, dict) else {}


@cache
def _module_classes(module: str) -> Classes:
    """A module's classes (:func:`bundled_classes`); empty where it has no source file."""
    found = _source(module)
    if found is None:
        return {}
    _READ.add(module)
    return bundled_classes(found[0], _bundle().get(module), found[1])


def bundle(modules: Iterable[str] | None = None) -> dict[str, Any]:
    """The bundle (:data:`BUNDLE`) of ``modules`` (by default every module read so far), each
    read from its source now."""
    entries: dict[str, Any] = {}
    for module in sorted(_READ if modules is None else modules):
        found = _source(module)
        if found is not None:
            source, path = found
            entries[module] = {"crc32": zlib.crc32(source), "classes": source_classes(source, path)}
    return entries


def attribute_docstrings(cls: type) -> dict[str, str]:
    """The attribute docstrings of ``cls``'s own body, by attribute name.

    Empty for a class without source (a model made by :func:`pydantic.create_model`, whose
    fields carry their descriptions). TypeError where its module defines two classes of its
    qualified name (give its fields ``Field(description=...)`` instead).
    """
    classes = _module_classes(cls.__module__)
    if cls.__qualname__ not in classes:
        return {}
    found = classes[cls.__qualname__]
    if found is None:
        raise TypeError(f"{cls.__module__} defines two classes named {cls.__qualname__}")
    return found


def describe_fields(model: Any) -> None:
    """Give each field of a pydantic model that has no description its attribute docstring
    (before the model's schema is built: the model defers its build)."""
    documented = attribute_docstrings(model)
    for name, field in model.__pydantic_fields__.items():
        if field.description is None and name in documented:
            field.description = documented[name]
