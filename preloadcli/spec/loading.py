"""Reading a spec: YAML file (or standard input) -> validated :class:`~preloadcli.spec.models.Spec`.

Every problem becomes one :class:`~preloadcli.errors.SpecError` whose message has one line per
problem, each starting with the spec's name, then the dotted field and a short message::

    specs/x.yaml: robot.leg_length: must be > 0, got -0.05 m (line 5)

The messages come from pydantic's own ``errors()``: its error types get a message from a table
(:mod:`preloadcli.spec.messages`), the spec's validators raise ValueError or custom error types
with the final message (unknown keys, lists of the wrong length; see :mod:`preloadcli.spec.models`).

A spec is a regular file of at most :data:`~preloadcli.spec.files.MAX_SPEC_BYTES` (1 MiB), or
standard input (``-``) to the same limit. YAML is read with a restricted ``yaml.SafeLoader``: no
Python tags, no duplicate keys, a mapping at the top, at most 100 aliases, nesting at most 50
deep, at most a million nodes once aliases are expanded, integers of at most 4300 digits.
Unlike plain YAML 1.1, ``1e-3`` is read as a number.
"""

from __future__ import annotations

import re
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from ..errors import SpecError
from .files import MAX_SPEC_BYTES, STDIN, read_input
from .messages import MAX_MESSAGE, error_message
from .models import TAGGED_UNIONS, Spec
from .plausibility import plausibility_warnings
from .text import describe, dotted, printable

__all__ = [
    "MAX_ALIASES",
    "MAX_DEPTH",
    "MAX_NODES",
    "STDIN_NAME",
    "LoadedSpec",
    "error_message",
    "format_validation_error",
    "load_spec",
    "source_name",
    "spec_from_dict",
    "spec_to_si_dict",
]

MAX_ALIASES = 100
"""Most YAML aliases (``*name``) in a spec."""
MAX_DEPTH = 50
"""Deepest nesting of YAML collections in a spec, aliases expanded."""
MAX_NODES = 1_000_000
"""Most YAML nodes in a spec once aliases are expanded."""
STDIN_NAME = "<stdin>"
"""How messages name a spec read from standard input."""


@dataclass(frozen=True)
class LoadedSpec:
    """A validated spec and where it came from.

    Attributes
    ----------
    spec : Spec
        The validated spec, in SI units.
    path : Path
        The spec file (``<stdin>``, or the ``source`` name given to :func:`spec_from_dict`).
    base_dir : Path
        The folder that file paths in the spec (``task.path.csv``) are relative to, and that
        they must stay inside unless ``task.path.allow_outside``.
    warnings : tuple of str
        Implausible proportions and bare numbers that look like unit slips, one line each
        (``source: robot.leg_length: ...``; see :mod:`preloadcli.spec.plausibility`); not
        errors.
    """

    spec: Spec
    path: Path
    base_dir: Path
    warnings: tuple[str, ...] = field(default=())


def source_name(path: str | Path) -> str:
    """How messages name a spec given as ``path``: ``<stdin>`` for ``-``, else the path."""
    return STDIN_NAME if str(path) == STDIN else str(path)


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

    def construct_object(self, node: yaml.Node, deep: bool = False) -> Any:
        try:
            return super().construct_object(node, deep=deep)
        except yaml.YAMLError:
            raise
        except (ValueError, TypeError, AttributeError, OverflowError):  # e.g. !!timestamp x
            raise yaml.constructor.ConstructorError(
                None, None, f"the value does not fit its tag {node.tag}", node.start_mark
            ) from None

    def construct_yaml_int(self, node: yaml.ScalarNode) -> int:
        try:
            return int(super().construct_yaml_int(node))
        except ValueError:
            if sum(c.isdigit() for c in str(node.value)) <= sys.get_int_max_str_digits():
                raise  # not an integer at all: construct_object says so
            raise _LimitError(  # beyond Python's limit of digits for int(str)
                None,
                None,
                f"an integer of more than {sys.get_int_max_str_digits()} digits; refused",
                node.start_mark,
            ) from None


_SpecLoader.add_constructor("tag:yaml.org,2002:int", _SpecLoader.construct_yaml_int)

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


def _read_yaml(path: Path, source: str) -> tuple[Any, yaml.Node | None]:
    """The document of a spec file (or of standard input) and its YAML node tree."""
    raw = read_input(path, MAX_SPEC_BYTES, "a spec", source)
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        line = raw.count(b"\n", 0, error.start) + 1
        raise SpecError(
            f"{source}: line {line}: not UTF-8 text (byte 0x{raw[error.start]:02x})", source
        ) from None
    try:
        loader = _SpecLoader(text)  # its reader refuses control characters already
    except yaml.reader.ReaderError as error:
        line = text.count("\n", 0, error.position) + 1
        character = error.character if isinstance(error.character, int) else ord(error.character)
        raise SpecError(
            f"{source}: line {line}: invalid YAML: character #x{character:04x} is not allowed "
            "(control characters cannot appear in a spec)",
            source,
        ) from None
    try:
        node = loader.get_single_node()
        if node is None:
            return None, None
        _check_expansion(node)
        data = loader.construct_document(node)
    except yaml.YAMLError as error:
        raise SpecError(_yaml_message(source, error), source) from None
    finally:
        loader.dispose()
    return data, node


# --- validation errors --------------------------------------------------------------------------


def _document_keys(loc: tuple[str | int, ...]) -> tuple[str | int, ...]:
    """The location in the document: pydantic's location without the tags of tagged unions."""
    return tuple(
        segment
        for previous, segment in zip((None, *loc), loc, strict=False)
        if not (isinstance(previous, str) and segment in TAGGED_UNIONS.get(previous, ()))
    )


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


def format_validation_error(
    error: ValidationError, source: str, node: yaml.Node | None = None
) -> str:
    r"""One line per error: ``source: dotted.location: message`` (and the line, if known).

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
        The message, lines separated by ``\n``.
    """
    lines: list[str] = []
    for details in error.errors(include_url=False):
        keys = _document_keys(tuple(details["loc"]))
        message = printable(error_message(details))
        if len(message) > MAX_MESSAGE:
            message = message[: MAX_MESSAGE - 3] + "..."
        line = _line(node, keys)
        suffix = f" (line {line})" if line is not None else ""
        text = f"{source}: {dotted(keys) or '(top level)'}: {message}{suffix}"
        if text not in lines:
            lines.append(text)
    return "\n".join(lines)


def _validate(
    data: object,
    source: str,
    path: Path,
    base_dir: Path,
    node: yaml.Node | None = None,
    allow_outside: bool = False,
) -> LoadedSpec:
    if data is None:
        raise SpecError(
            f"{source}: the spec is empty; expected a mapping of keys such as robot", source
        )
    if not isinstance(data, dict):
        raise SpecError(
            f"{source}: the spec must be a mapping of keys, got {describe(data)}", source
        )
    try:
        spec = Spec.model_validate(data)
    except ValidationError as error:
        raise SpecError(format_validation_error(error, source, node), source) from None
    path_task = spec.task.path
    if allow_outside and path_task is not None and path_task.csv is not None:
        path_task = path_task.model_copy(update={"allow_outside": True})
        spec = spec.model_copy(update={"task": spec.task.model_copy(update={"path": path_task})})
    warnings = plausibility_warnings(spec, data, source)
    return LoadedSpec(spec=spec, path=path, base_dir=base_dir, warnings=warnings)


# --- public -------------------------------------------------------------------------------------


def load_spec(path: str | Path, *, allow_outside: bool = False) -> LoadedSpec:
    """Read and validate a YAML spec file, or a spec on standard input (``-``).

    Parameters
    ----------
    path : str or Path
        The spec file, or ``-`` for standard input. Files it names (``task.path.csv``) are
        relative to its folder (to the current folder for standard input).
    allow_outside : bool
        Allow ``task.path.csv`` outside that folder, as ``task.path.allow_outside: true`` does
        (the spec as understood then says so).

    Returns
    -------
    LoadedSpec
        The spec in SI units, its path, the folder for relative file paths, and warnings.

    Raises
    ------
    SpecError
        If the file is missing, not a regular file (a folder, FIFO or device), over 1 MiB,
        unreadable, not UTF-8, not valid YAML (the message gives the line and column), uses
        tags, duplicate keys, too many aliases or too long integers, or does not validate (one
        line per problem, naming the dotted field).
    """
    source = source_name(path)
    if str(path) == STDIN:
        data, node = _read_yaml(Path(STDIN), source)
        return _validate(data, source, Path(source), Path.cwd(), node, allow_outside)
    path = Path(path)
    data, node = _read_yaml(path, source)
    return _validate(data, source, path, path.parent, node, allow_outside)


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
        Folder that relative file paths in the spec are relative to (and must stay inside);
        default the current folder.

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
        stiffnesses [N m/rad] and [N/m]; tuples become lists. A CSV path has no
        ``orientation`` or ``samples`` (its rows are the poses; the spec refuses them there), so
        that the data validates again as a spec (the designs of a sweep are built from it).
    """
    data = spec.model_dump(mode="json")
    path = (data.get("task") or {}).get("path")
    if path is not None and path.get("csv") is not None:
        for key in ("orientation", "samples"):
            path.pop(key, None)
    return data
