"""Reading a spec: YAML file -> validated :class:`~preloadcli.spec.models.Spec`.

Every problem becomes one :class:`~preloadcli.errors.SpecError` whose message has one line per
problem, each starting with the spec's name, then the dotted field and a short message::

    specs/x.yaml: robot.leg_length: must be > 0, got -0.05 m (line 5)

YAML is read with a restricted ``yaml.SafeLoader``: no Python tags, no duplicate keys, a mapping
at the top, at most 100 aliases, nesting at most 50 deep, at most a million nodes once aliases are
expanded, and files up to 10 MB. Unlike plain YAML 1.1, ``1e-3`` is read as a number.
"""

from __future__ import annotations

import difflib
import re
import types
import typing
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, Tag, ValidationError
from pydantic_core import ErrorDetails

from ..errors import SpecError
from .models import Spec

__all__ = [
    "MAX_ALIASES",
    "MAX_DEPTH",
    "MAX_FILE_BYTES",
    "MAX_NODES",
    "LoadedSpec",
    "format_validation_error",
    "load_spec",
    "spec_from_dict",
    "spec_to_si_dict",
]

MAX_FILE_BYTES = 10 * 1024 * 1024
"""Largest spec file read [bytes]."""
MAX_ALIASES = 100
"""Most YAML aliases (``*name``) in a spec."""
MAX_DEPTH = 50
"""Deepest nesting of YAML collections in a spec, aliases expanded."""
MAX_NODES = 1_000_000
"""Most YAML nodes in a spec once aliases are expanded."""


@dataclass(frozen=True)
class LoadedSpec:
    """A validated spec and where it came from.

    Attributes
    ----------
    spec : Spec
        The validated spec, in SI units.
    path : Path
        The spec file (or the ``source`` name given to :func:`spec_from_dict`).
    base_dir : Path
        The folder that file paths in the spec (``task.path.csv``) are relative to.
    """

    spec: Spec
    path: Path
    base_dir: Path


# --- YAML ---------------------------------------------------------------------------------------


class _LimitError(yaml.MarkedYAMLError):
    """A spec document is too large, too deep or has too many aliases."""


class _SpecLoader(yaml.SafeLoader):
    """SafeLoader refusing duplicate keys, alias bombs and deep nesting; ``1e-3`` is a float."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._alias_count = 0
        self._depth = 0

    def compose_node(self, parent: yaml.Node | None, index: int) -> yaml.Node | None:
        mark = self.peek_event().start_mark
        if self.check_event(yaml.AliasEvent):
            self._alias_count += 1
            if self._alias_count > MAX_ALIASES:
                raise _LimitError(
                    None, None, f"more than {MAX_ALIASES} YAML aliases; refused", mark
                )
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                raise _LimitError(
                    None, None, f"nested deeper than {MAX_DEPTH} levels; refused", mark
                )
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        first_line: dict[tuple[str, str], int] = {}
        for key_node, _ in node.value:
            if not isinstance(key_node, yaml.ScalarNode) or key_node.tag.endswith(":merge"):
                continue
            key = (key_node.tag, key_node.value)
            if key in first_line:
                raise yaml.constructor.ConstructorError(
                    "while constructing a mapping",
                    node.start_mark,
                    f'duplicate key "{key_node.value}" (first given on line {first_line[key]})',
                    key_node.start_mark,
                )
            first_line[key] = key_node.start_mark.line + 1
        return super().construct_mapping(node, deep=deep)


# YAML 1.1 reads 1e-3 and 1.5e3 as strings; YAML 1.2 and users read them as numbers.
_SpecLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?[0-9][0-9_]*(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def _children(node: yaml.Node) -> list[yaml.Node]:
    if isinstance(node, yaml.MappingNode):
        return [item for pair in node.value for item in pair]
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    return []


def _check_expansion(root: yaml.Node) -> None:
    """Refuse recursive aliases, and documents too big or too deep once aliases are expanded."""
    size: dict[int, int] = {}
    depth: dict[int, int] = {}
    visiting: set[int] = set()
    stack: list[tuple[yaml.Node, bool]] = [(root, False)]
    while stack:
        node, finished = stack.pop()
        key = id(node)
        if finished:
            visiting.discard(key)
            kids = _children(node)
            size[key] = 1 + sum(size[id(kid)] for kid in kids)
            depth[key] = 1 + max((depth[id(kid)] for kid in kids), default=0)
            if size[key] > MAX_NODES:
                raise _LimitError(
                    None,
                    None,
                    f"expands to more than {MAX_NODES} YAML nodes; refused",
                    node.start_mark,
                )
            if depth[key] > MAX_DEPTH:
                raise _LimitError(
                    None,
                    None,
                    f"nested deeper than {MAX_DEPTH} levels; refused",
                    node.start_mark,
                )
            continue
        if key in size:
            continue
        visiting.add(key)
        stack.append((node, True))
        for kid in _children(node):
            if id(kid) in visiting:
                raise _LimitError(None, None, "recursive YAML alias; refused", kid.start_mark)
            if id(kid) not in size:
                stack.append((kid, False))


def _yaml_message(source: str, error: yaml.YAMLError) -> str:
    if not isinstance(error, yaml.MarkedYAMLError):
        return f"{source}: invalid YAML: {error}"
    mark = error.problem_mark or error.context_mark
    where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
    problem = error.problem or "invalid YAML"
    if isinstance(error, yaml.constructor.ConstructorError) and "could not determine" in problem:
        problem += " (tags such as !!python/object are not allowed in a spec)"
    if isinstance(error, _LimitError | yaml.constructor.ConstructorError):
        return f"{source}: {where}{problem}"
    context = f" ({error.context})" if error.context else ""
    return f"{source}: {where}invalid YAML: {problem}{context}"


def _read_yaml(path: Path) -> tuple[Any, yaml.Node | None]:
    """The document of a spec file and its YAML node tree (for line numbers)."""
    source = str(path)
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise SpecError(
                f"{source}: file is {size / 1e6:.1f} MB, larger than the limit of "
                f"{MAX_FILE_BYTES / 1e6:.1f} MB for a spec"
            )
        raw = path.read_bytes()
    except FileNotFoundError:
        raise SpecError(f"{source}: no such file") from None
    except IsADirectoryError:
        raise SpecError(f"{source}: is a folder, not a spec file") from None
    except OSError as error:
        raise SpecError(f"{source}: cannot read: {error.strerror or error}") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        line = raw.count(b"\n", 0, error.start) + 1
        raise SpecError(
            f"{source}: line {line}: not UTF-8 text (byte 0x{raw[error.start]:02x})"
        ) from None
    try:
        loader = _SpecLoader(text)  # its reader refuses control characters already
    except yaml.reader.ReaderError as error:
        line = text.count("\n", 0, error.position) + 1
        character = error.character if isinstance(error.character, int) else ord(error.character)
        raise SpecError(
            f"{source}: line {line}: invalid YAML: character #x{character:04x} is not allowed "
            "(control characters cannot appear in a spec)"
        ) from None
    try:
        node = loader.get_single_node()
        if node is None:
            return None, None
        _check_expansion(node)
        data = loader.construct_document(node)
    except yaml.YAMLError as error:
        raise SpecError(_yaml_message(source, error)) from None
    finally:
        loader.dispose()
    return data, node


# --- validation errors --------------------------------------------------------------------------


def _unwrap(annotation: Any) -> Any:
    """Strip ``Annotated`` and ``| None`` from a type annotation."""
    while True:
        if typing.get_origin(annotation) is typing.Annotated:
            annotation = typing.get_args(annotation)[0]
            continue
        if typing.get_origin(annotation) in (typing.Union, types.UnionType):
            members = [a for a in typing.get_args(annotation) if a is not type(None)]
            if len(members) == 1:
                annotation = members[0]
                continue
        return annotation


def _union_member(annotation: Any, tag: str) -> Any:
    """The member of a tagged union with pydantic ``Tag(tag)``, or None."""
    if typing.get_origin(annotation) not in (typing.Union, types.UnionType):
        return None
    for member in typing.get_args(annotation):
        if typing.get_origin(member) is typing.Annotated:
            if any(isinstance(m, Tag) and m.tag == tag for m in member.__metadata__):
                return member
    return None


@dataclass(frozen=True)
class _Location:
    dotted: str  # "wrench.cases[1][2]"
    keys: tuple[str | int, ...]  # the location in the document (no union tags)
    annotation: Any  # type expected there, unwrapped; None if unknown


def _locate(loc: tuple[str | int, ...]) -> _Location:
    """Follow a pydantic error location through the Spec model."""
    annotation: Any = Spec
    keys: list[str | int] = []
    for segment in loc:
        annotation = _unwrap(annotation)
        if isinstance(segment, str):
            member = _union_member(annotation, segment)
            if member is not None:
                annotation = member
                continue
            keys.append(segment)
            fields = (
                annotation.model_fields
                if isinstance(annotation, type) and issubclass(annotation, BaseModel)
                else {}
            )
            annotation = fields[segment].annotation if segment in fields else None
        else:
            keys.append(segment)
            args = typing.get_args(annotation) if typing.get_origin(annotation) is tuple else ()
            if len(args) == 2 and args[1] is Ellipsis:
                annotation = args[0]
            elif 0 <= segment < len(args):
                annotation = args[segment]
            else:
                annotation = None
    dotted = ""
    for key in keys:
        dotted += f"[{key}]" if isinstance(key, int) else (f".{key}" if dotted else str(key))
    return _Location(dotted, tuple(keys), _unwrap(annotation))


def _describe(value: object) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, str):
        text = _printable(value)
        return f'"{text}"' if len(text) <= 60 else f'"{text[:57]}..."'
    if isinstance(value, dict):
        return "a mapping"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _printable(text: str) -> str:
    """``text`` with control characters escaped (``\\r``), so a message stays on its line."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else c.encode("unicode_escape").decode() for c in text)


_MAX_MESSAGE = 300
"""Longest message of one field error [characters]; the value quoted in it is cut."""


def _length(value: object) -> str:
    return str(len(value)) if isinstance(value, list | tuple) else _describe(value)


def _fixed_length(annotation: Any) -> int | None:
    if typing.get_origin(annotation) is not tuple:
        return None
    args = typing.get_args(annotation)
    return None if len(args) == 2 and args[1] is Ellipsis else len(args)


def _message(error: ErrorDetails, where: _Location) -> str:
    """A short message for one pydantic error."""
    kind = error["type"]
    ctx = error.get("ctx", {})
    value = error.get("input")
    if kind == "missing":
        return "missing (required)"
    if kind == "extra_forbidden":
        parent = _locate(tuple(error["loc"][:-1])).annotation
        allowed: list[str] = []
        if isinstance(parent, type) and issubclass(parent, BaseModel):
            allowed = list(parent.model_fields)
        message = f"unknown key (allowed: {', '.join(allowed)})"
        close = difflib.get_close_matches(str(error["loc"][-1]), allowed, n=1)
        return f"{message}; did you mean {close[0]}?" if close else message
    if kind in ("value_error", "assertion_error"):
        cause = ctx.get("error")
        if cause is not None:
            return str(cause)
        return re.sub(r"^(Value error|Assertion failed), ", "", error["msg"])
    if kind in ("int_type", "int_parsing", "int_from_float"):
        return f"must be an integer, got {_describe(value)}"
    if kind in ("float_type", "float_parsing"):
        return f"must be a number, got {_describe(value)}"
    if kind == "finite_number":
        return f"must be finite, got {_describe(value)}"
    if kind in ("bool_type", "bool_parsing"):
        return f"must be true or false, got {_describe(value)}"
    if kind == "string_type":
        return f"must be a string, got {_describe(value)}"
    if kind in ("literal_error", "enum"):
        return f"must be {ctx.get('expected')}, got {_describe(value)}"
    bounds = {
        "greater_than": (">", "gt"),
        "greater_than_equal": (">=", "ge"),
        "less_than": ("<", "lt"),
        "less_than_equal": ("<=", "le"),
    }
    if kind in bounds:
        relation, name = bounds[kind]
        return f"must be {relation} {ctx.get(name)}, got {_describe(value)}"
    if kind in ("too_short", "too_long"):
        exact = _fixed_length(where.annotation)
        actual = ctx.get("actual_length")
        if exact is not None:
            return f"must have exactly {exact} items, got {actual}"
        if kind == "too_short":
            return f"must have at least {ctx.get('min_length')} items, got {actual}"
        return f"must have at most {ctx.get('max_length')} items, got {actual}"
    if kind in ("tuple_type", "list_type", "iterable_type"):
        exact = _fixed_length(where.annotation)
        items = f" of {exact} items" if exact is not None else ""
        return f"must be a list{items}, got {_describe(value)}"
    if kind in ("model_type", "model_attributes_type", "dict_type"):
        return f"must be a mapping, got {_describe(value)}"
    return str(error["msg"])


def _line(node: yaml.Node | None, keys: tuple[str | int, ...]) -> int | None:
    """Line (1-based) of the entry at ``keys``, or of the deepest entry along them that exists.

    A mapping entry is on its key's line (where a missing key would have to be added).
    """
    if node is None:
        return None
    line = node.start_mark.line + 1
    for key in keys:
        child: yaml.Node | None = None
        if isinstance(node, yaml.MappingNode):
            for key_node, value_node in node.value:
                if isinstance(key_node, yaml.ScalarNode) and key_node.value == str(key):
                    line = key_node.start_mark.line + 1
                    child = value_node
                    break
        elif isinstance(node, yaml.SequenceNode) and isinstance(key, int):
            if 0 <= key < len(node.value):
                child = node.value[key]
                line = child.start_mark.line + 1
        if child is None:
            break
        node = child
    return line


def _misspelt_missing(errors: list[ErrorDetails]) -> set[tuple[str | int, ...]]:
    """Locations of missing fields that an unknown key beside them is a close misspelling of."""
    missing = {tuple(e["loc"]) for e in errors if e["type"] == "missing" and e["loc"]}
    covered: set[tuple[str | int, ...]] = set()
    for details in errors:
        loc = tuple(details["loc"])
        if details["type"] != "extra_forbidden" or not loc or not isinstance(loc[-1], str):
            continue
        siblings = [str(m[-1]) for m in missing if m[:-1] == loc[:-1]]
        for match in difflib.get_close_matches(loc[-1], siblings, n=1):
            covered.add(loc[:-1] + (match,))
    return covered


def format_validation_error(
    error: ValidationError, source: str, node: yaml.Node | None = None
) -> str:
    """One line per error: ``source: dotted.location: message`` (and the line, if known).

    Parameters
    ----------
    error : pydantic.ValidationError
        Raised by validating a :class:`Spec`.
    source : str
        Name of the spec, e.g. its file name.
    node : yaml.Node, optional
        The document's YAML node tree, for line numbers.

    Returns
    -------
    str
        The message, lines separated by ``\\n``.
    """
    lines: list[str] = []
    errors = error.errors(include_url=False)
    misspelt = _misspelt_missing(errors)
    for details in errors:
        loc = tuple(details["loc"])
        if details["type"] == "missing" and loc in misspelt:
            continue  # the unknown-key line of its misspelling says it (with the suggestion)
        where = _locate(loc)
        message = _printable(_message(details, where))
        if len(message) > _MAX_MESSAGE:
            message = message[: _MAX_MESSAGE - 3] + "..."
        if details["type"] == "missing" and loc and isinstance(loc[-1], int):
            # pydantic reports a short fixed-length list as missing items; report the list
            parent = _locate(loc[:-1])
            exact = _fixed_length(parent.annotation)
            if exact is not None:
                where = parent
                message = f"must have exactly {exact} items, got {_length(details.get('input'))}"
        line = _line(node, where.keys)
        suffix = f" (line {line})" if line is not None else ""
        dotted = _printable(where.dotted) or "(top level)"
        line_text = f"{source}: {dotted}: {message}{suffix}"
        if line_text not in lines:
            lines.append(line_text)
    return "\n".join(lines)


def _validate(
    data: object, source: str, path: Path, base_dir: Path, node: yaml.Node | None = None
) -> LoadedSpec:
    if data is None:
        raise SpecError(f"{source}: the spec is empty; expected a mapping of keys such as robot")
    if not isinstance(data, dict):
        raise SpecError(f"{source}: the spec must be a mapping of keys, got {_describe(data)}")
    try:
        spec = Spec.model_validate(data)
    except ValidationError as error:
        raise SpecError(format_validation_error(error, source, node)) from None
    return LoadedSpec(spec=spec, path=path, base_dir=base_dir)


# --- public -------------------------------------------------------------------------------------


def load_spec(path: str | Path) -> LoadedSpec:
    """Read and validate a YAML spec file.

    Parameters
    ----------
    path : str or Path
        The spec file. Files it names (``task.path.csv``) are relative to its folder.

    Returns
    -------
    LoadedSpec
        The spec in SI units, its path and the folder for relative file paths.

    Raises
    ------
    SpecError
        If the file is missing, unreadable, not UTF-8, over 10 MB, not valid YAML (the message
        gives the line and column), uses tags, duplicate keys or too many aliases, or does not
        validate (one line per problem, naming the dotted field).
    """
    path = Path(path)
    data, node = _read_yaml(path)
    return _validate(data, str(path), path, path.parent, node)


def spec_from_dict(
    data: dict[str, Any], source: str = "<spec>", base_dir: Path | None = None
) -> LoadedSpec:
    """Validate a spec given as a Python mapping (the Python API).

    Parameters
    ----------
    data : dict
        The spec, as it would be read from YAML.
    source : str
        Name of the spec in error messages.
    base_dir : Path, optional
        Folder that relative file paths in the spec are relative to; default the current folder.

    Returns
    -------
    LoadedSpec
        The spec in SI units; ``path`` is ``Path(source)``.

    Raises
    ------
    SpecError
        If the spec does not validate (one line per problem).
    """
    folder = Path.cwd() if base_dir is None else Path(base_dir)
    return _validate(data, source, Path(source), folder)


def spec_to_si_dict(spec: Spec) -> dict[str, Any]:
    """The spec as understood: plain JSON-able data, every quantity a number in SI units.

    Parameters
    ----------
    spec : Spec
        A validated spec.

    Returns
    -------
    dict
        ``spec.model_dump(mode="json")``: lengths [m], angles [rad], forces [N], moments [N m],
        stiffnesses [N m/rad] and [N/m]; tuples become lists.
    """
    return spec.model_dump(mode="json")
