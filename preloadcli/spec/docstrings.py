"""Attribute docstrings as the descriptions of a model's fields, each module's source read once.

A spec section or a report part documents a field by a string under it::

    class Springs(SpecModel):
        stiffness: Stiffness
        \"\"\"Torsional stiffness of each spring [N m/rad].\"\"\"

and that string is the field's description in the JSON Schema. pydantic's own
``use_attribute_docstrings`` does the same, but on Python < 3.13 it finds each class's source by
walking the interpreter's frames and calling :func:`inspect.getmodule` on each: about 0.35 s of
every start-up for the hundred models of the spec and the reports (issue 24). Here each module is
parsed once (:func:`ast.parse`, a few milliseconds) and every class of it is found by its
qualified name. The rule is pydantic's (``pydantic._internal._docs_extraction``): a string
statement right after an annotated assignment documents that name, cleaned as
:func:`inspect.cleandoc` cleans a docstring, and an explicit ``Field(description=...)`` wins.

A model using this sets ``defer_build=True`` and calls :func:`describe_fields` from its
``__pydantic_init_subclass__`` (after pydantic collected the fields, before any schema is built;
the schema is built at its first use).
"""

from __future__ import annotations

import ast
import inspect
import sys
from functools import cache
from typing import Any

__all__ = ["attribute_docstrings", "describe_fields"]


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


@cache
def _module_classes(module: str) -> dict[str, dict[str, str] | None]:
    """Every class of a module's source by its qualified name (``Outer.Inner``): its attribute
    docstrings, or None where two classes share that name. Classes inside functions are left
    out (their qualified names hold ``<locals>``). Empty where the module has no source file."""
    path = getattr(sys.modules.get(module), "__file__", None)
    if path is None or not path.endswith(".py"):
        return {}
    with open(path, encoding="utf-8") as file:
        tree = ast.parse(file.read(), filename=path)
    classes: dict[str, dict[str, str] | None] = {}

    def visit(statements: list[Any], prefix: str) -> None:
        for statement in statements:
            if isinstance(statement, ast.ClassDef):
                name = prefix + statement.name
                classes[name] = None if name in classes else _documented(statement)
                visit(statement.body, name + ".")
            elif not isinstance(statement, ast.FunctionDef | ast.AsyncFunctionDef):
                for block in _BLOCKS:  # if, for, while, with, try: their statements
                    visit(getattr(statement, block, []), prefix)

    visit(tree.body, "")
    return classes


def attribute_docstrings(cls: type) -> dict[str, str]:
    """The attribute docstrings of ``cls``'s own body, by attribute name.

    Empty for a class without source (a model made by :func:`pydantic.create_model`, whose
    fields carry their descriptions). TypeError where the class is defined inside a function
    or its module defines two classes of its qualified name (give its fields
    ``Field(description=...)`` instead).
    """
    if "<locals>" in cls.__qualname__:
        raise TypeError(f"{cls.__qualname__}: a documented model must be defined at module level")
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
