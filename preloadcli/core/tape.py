"""A model function traced once into a tape of interval operations, run compiled over boxes.

The certifier encloses the same model function (:mod:`preloadcli.core.enclosure`) over
thousands of generations of boxes; on the interval layer each generation costs a thousand
Python-level operations, each a pass over the whole generation. Here the function is run once
on :class:`Symbol` objects, stand-ins for Intervals that compute nothing but record every
operation into a tape (:class:`Recorder`): opcode and operand slots, one instruction per
element (a trailing axis, such as a Dual's derivative directions, is one slot per element).
The tape is then run by one compiled interpreter
(:func:`preloadcli.core.compiled_intervals.load_tape`) that loops over the boxes and, for each,
over the instructions on a small register file, calling the compiled layer's scalar kernels:
the same formulas as the numpy layer, so the results are bit-identical to it.

- **Inputs, not constants.** What varies from box to box enters as a tape input (the box's
  sides, their midpoints, per-box data such as a piece's table row); every other number the
  model meets while traced is a constant of its structure. The trace runs on a batch of one
  box, so a constant array built from a shape (``np.zeros(value.shape)``) broadcasts over any
  generation, and one tape serves every generation of a run.
- **Exact floats.** An input marked exact (per-box float data) stands for a float array: an
  operation between two such operands is the float operation (rounded to nearest, as numpy
  computes it), between one and an interval the interval operation with the float ``[v, v]``.
- **Transcendental operations.** sin, cos, arctan, arctan2 (with its branch reference, and the
  jump of its derivative), ``|x|``, sign, min and max are instructions too: the
  :mod:`preloadcli.core.numeric` functions run on Symbols, and the interval functions they call
  record the operation (:func:`preloadcli.core.transcendental.traced`). Their kernels are the
  numpy layer's formulas, calling the C library's sin, cos, atan and atan2, which are numpy's
  own for float64 where numpy does not vectorise them (checked once per process:
  :func:`~preloadcli.core.compiled_intervals.transcendentals_are_numpys`, each function on its
  own; one that is not stays deferred: with AVX-512, atan and atan2).
- **Deferred operations.** What the compiled interpreter does not port (the min and max of
  Duals, ``stack``: the model's ``xp`` namespace :data:`SPACE` routes them here) is recorded as
  a call of the very same :mod:`preloadcli.core.numeric` function, replayed by numpy over the
  whole generation between two compiled segments of the tape.
- **Never wrong.** A model that reads a concrete value while traced (an interval's ends, a
  truth value, numpy on a traced number) makes tracing raise :class:`TraceError`: its caller
  keeps the interval layer for it. A deferred call whose outputs do not have the structure
  traced raises :class:`TraceError` when run.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, NoReturn

import numpy as np

from preloadcli.core import compiled_intervals, numeric
from preloadcli.core.dual import Dual
from preloadcli.core.intervals import Interval, exact_operand, from_ends

# opcodes of the interpreter (compiled_intervals.run_tape): interval operations on [lo, hi]
# pairs (a float v as [v, v]), then float operations on the lower ends of exact operands
ADD, SUB, MUL, DIV, SQUARE, SQRT, NEG, PRODUCT_RULE = range(8)
FADD, FSUB, FMUL, FDIV, FSQUARE, FSQRT, FNEG = range(8, 15)
SIN, COS, ARCTAN, ABSOLUTE, SIGN, ARCTAN2, ARCTAN2_NEAR, JUMP, MINIMUM, MAXIMUM = range(15, 25)
FSIN, FCOS, FARCTAN, FABSOLUTE, FSIGN, FARCTAN2, FARCTAN2_NEAR, FMINIMUM, FMAXIMUM = range(25, 34)
_INTERVAL_OPS = {"add": ADD, "sub": SUB, "mul": MUL, "div": DIV, "min": MINIMUM, "max": MAXIMUM}
_FLOAT_OPS = {"add": FADD, "sub": FSUB, "mul": FMUL, "div": FDIV, "min": FMINIMUM, "max": FMAXIMUM}
_UNARY = {
    "square": (SQUARE, FSQUARE),
    "sqrt": (SQRT, FSQRT),
    "neg": (NEG, FNEG),
    "sin": (SIN, FSIN),
    "cos": (COS, FCOS),
    "arctan": (ARCTAN, FARCTAN),
    "abs": (ABSOLUTE, FABSOLUTE),
    "sign": (SIGN, FSIGN),
}


class TraceError(RuntimeError):
    """A model function cannot be traced (it reads a concrete value), or a traced call's
    outputs changed their structure: the caller evaluates it on the interval layer."""


def _refuse(*_: Any, **__: Any) -> NoReturn:
    raise TraceError("the model reads a concrete value of a traced interval")


@dataclass
class Deferred:
    """A call of a numeric function recorded on the tape, replayed by numpy over a generation.

    ``template`` rebuilds its arguments (:func:`_flatten`), ``inputs`` are the slot arrays of
    its traced leaves, ``outputs`` the template of its result and ``results`` the slot arrays of
    that result's leaves (each with its exactness: an exact leaf is a float array).
    """

    function: Callable[..., Any]
    template: Any
    inputs: list[tuple[np.ndarray, bool]]
    outputs: Any
    results: list[tuple[np.ndarray, bool]]


@dataclass
class Recorder:
    """The tape being recorded: instructions, constants, deferred calls, in program order.

    Slots ``>= 0`` are values (inputs or results of instructions); constant ``c`` is the slot
    ``-1 - c``. ``events`` holds, in order, instruction rows ``(op, out, a, b, c, d)`` and
    :class:`Deferred` calls.
    """

    events: list[Any] = field(default_factory=list)
    exact: list[bool] = field(default_factory=list)
    constants: list[tuple[float, float]] = field(default_factory=lambda: [(0.0, 0.0)])
    constant_exact: list[bool] = field(default_factory=lambda: [True])
    _known: dict[tuple[str, str, bool], int] = field(default_factory=dict)
    _done: dict[tuple[int, ...], int] = field(default_factory=dict)
    inputs: list[np.ndarray] = field(default_factory=list)

    def slot(self, exact: bool) -> int:
        """A new value slot."""
        self.exact.append(exact)
        return len(self.exact) - 1

    def is_exact(self, slot: int) -> bool:
        """Whether a slot holds an exact float."""
        return self.exact[slot] if slot >= 0 else self.constant_exact[-1 - slot]

    def constant(self, lo: float, hi: float, exact: bool) -> int:
        """The slot of a constant ``[lo, hi]`` (an exact float when ``exact``)."""
        key = (float(lo).hex(), float(hi).hex(), exact)
        if key not in self._known:
            self.constants.append((float(lo), float(hi)))
            self.constant_exact.append(exact)
            self._known[key] = -len(self.constants)
        return self._known[key]

    def input(self, shape: tuple[int, ...], exact: bool) -> Symbol:
        """A tape input of shape ``(1,) + shape`` (one box)."""
        count = int(np.prod(shape, dtype=int))
        ids = np.array([self.slot(exact) for _ in range(count)], dtype=np.int64)
        ids = ids.reshape((1, *shape))
        self.inputs.append(ids)
        return Symbol(self, ids)

    def emit(self, op: int, exact: bool, *operands: int) -> int:
        """One instruction; returns its result's slot (an earlier one's for the same operation
        on the same operands: the kernels are deterministic, so it is the same value)."""
        padded = (list(operands) + [-1, -1, -1])[:4]
        key = (op, *padded)
        if key not in self._done:
            self._done[key] = out = self.slot(exact)
            self.events.append((op, out, *padded))
        return self._done[key]

    def operand(self, value: Any) -> Symbol | None:
        """A value as a Symbol: itself, or a constant (None if it is not a real number)."""
        if isinstance(value, Symbol):
            if value.recorder is not self:
                raise TraceError("two tapes in one operation")
            return value
        operand = exact_operand(value)
        if operand is None:
            return None
        if isinstance(operand, Interval):
            lo, hi, exact = np.asarray(operand.lo), np.asarray(operand.hi), False
        else:
            lo = hi = np.asarray(operand, dtype=np.float64)
            exact = True
        flat = [self.constant(a, b, exact) for a, b in zip(lo.ravel(), hi.ravel(), strict=True)]
        return Symbol(self, np.array(flat, dtype=np.int64).reshape(lo.shape))


def _elementwise(recorder: Recorder, op: Callable[..., int], *operands: Symbol) -> Symbol:
    """``op`` on each element of the broadcast operands (slots), as a Symbol."""
    arrays = [x.ids for x in operands]
    shape = arrays[0].shape
    if any(a.shape != shape for a in arrays):
        arrays = list(np.broadcast_arrays(*arrays))
        shape = arrays[0].shape
    columns = [a.ravel().tolist() for a in arrays]
    out = [op(*slots) for slots in zip(*columns, strict=True)]
    return Symbol(recorder, np.array(out, dtype=np.int64).reshape(shape))


class Symbol(Interval):
    """A traced Interval: an array of tape slots (module docstring); its ends cannot be read.

    Interval operations on it (and module functions of :mod:`preloadcli.core.intervals` that
    hand it over: ``square``, ``sqrt``, ``product_rule``) record instructions; anything that
    reads ``lo``, ``hi`` or a numpy array of it raises :class:`TraceError`.
    """

    __slots__ = ("ids", "recorder")

    ids: np.ndarray
    recorder: Recorder

    def __init__(self, recorder: Recorder, ids: np.ndarray) -> None:
        object.__setattr__(self, "recorder", recorder)
        object.__setattr__(self, "ids", ids)

    lo = property(_refuse)
    hi = property(_refuse)
    __array__ = _refuse
    __iter__ = _refuse

    @property
    def shape(self) -> tuple[int, ...]:
        """Shape of the traced batch (one box leads)."""
        return tuple(self.ids.shape)

    @property
    def ndim(self) -> int:
        """Number of axes."""
        return int(self.ids.ndim)

    @property
    def size(self) -> int:
        """Number of traced intervals."""
        return int(self.ids.size)

    def __len__(self) -> int:
        return len(self.ids)

    def __repr__(self) -> str:
        return f"Symbol(shape={self.shape})"

    def __getitem__(self, key: Any) -> Symbol:
        return Symbol(self.recorder, self.ids[key])

    def reshape(self, *shape: Any) -> Symbol:
        """The same slots in another shape."""
        return Symbol(self.recorder, self.ids.reshape(*shape))

    def broadcast_to(self, shape: tuple[int, ...]) -> Symbol:
        """The slots broadcast to ``shape``."""
        return Symbol(self.recorder, np.broadcast_to(self.ids, shape))

    def _binary(self, name: str, other: object, reflected: bool = False) -> Any:
        value = self.recorder.operand(other)
        if value is None:
            return NotImplemented
        recorder = self.recorder
        first, second = (value, self) if reflected else (self, value)

        def op(a: int, b: int) -> int:
            exact = recorder.is_exact(a) and recorder.is_exact(b)
            code = (_FLOAT_OPS if exact else _INTERVAL_OPS)[name]
            return recorder.emit(code, exact, a, b)

        return _elementwise(recorder, op, first, second)

    def __add__(self, other: object) -> Any:
        return self._binary("add", other)

    def __radd__(self, other: object) -> Any:
        return self._binary("add", other, reflected=True)

    def __sub__(self, other: object) -> Any:
        return self._binary("sub", other)

    def __rsub__(self, other: object) -> Any:
        return self._binary("sub", other, reflected=True)

    def __mul__(self, other: object) -> Any:
        return self._binary("mul", other)

    def __rmul__(self, other: object) -> Any:
        return self._binary("mul", other, reflected=True)

    def __truediv__(self, other: object) -> Any:
        return self._binary("div", other)

    def __rtruediv__(self, other: object) -> Any:
        return self._binary("div", other, reflected=True)

    def extremum(self, name: str, a: Any, b: Any) -> Any:
        """``min`` or ``max`` of ``a`` and ``b``, one of them this Symbol
        (:func:`intervals.minimum`, :func:`intervals.maximum`)."""
        result = self._binary(name, b) if a is self else self._binary(name, a, reflected=True)
        if result is NotImplemented:
            raise TraceError(f"{name} of a traced interval and a {type(b).__name__}")
        return result

    def unary(self, name: str) -> Symbol:
        """``square``, ``sqrt``, ``neg``, ``sin``, ``cos``, ``arctan``, ``abs`` or ``sign``
        (numpy's, of an Interval's ends: :func:`numeric._sign`) of each element."""
        recorder = self.recorder
        interval_op, float_op = _UNARY[name]

        def op(a: int) -> int:
            exact = recorder.is_exact(a)
            return recorder.emit(float_op if exact else interval_op, exact, a)

        return _elementwise(recorder, op, self)

    def __neg__(self) -> Symbol:
        return self.unary("neg")

    def __pos__(self) -> Symbol:
        return self

    def __abs__(self) -> Any:
        return self.unary("abs")

    def arctan2(self, y: Any, x: Any, near: Any = None) -> Symbol:
        """The angle of ``(x, y)``, one of them this Symbol (:func:`transcendental.arctan2`:
        the float rule where both are exact floats); ``near`` must be exact floats."""
        recorder = self.recorder
        operands: list[Symbol] = []
        for value in (y, x) if near is None else (y, x, near):
            operand = recorder.operand(value)
            if operand is None:
                raise TraceError(f"an arctan2 operand is a {type(value).__name__}")
            operands.append(operand)
        if near is not None and not all(recorder.is_exact(int(s)) for s in operands[2].ids.flat):
            raise TraceError("the branch reference of arctan2 is an interval")
        codes = (ARCTAN2, FARCTAN2) if near is None else (ARCTAN2_NEAR, FARCTAN2_NEAR)

        def op(*slots: int) -> int:
            exact = recorder.is_exact(slots[0]) and recorder.is_exact(slots[1])
            return recorder.emit(codes[exact], exact, *slots)

        return _elementwise(recorder, op, *operands)

    def unbounded_at_jumps(self, grad: Any, near: Any) -> Any:
        """``grad`` (trailing axis: directions), the derivative of this arctan2 angle, entire
        where the angle is not strictly inside ``(near - pi, near + pi)`` (``near`` None: 0;
        :func:`numeric.arctan2`); as it is where the angle is exact floats."""
        recorder = self.recorder
        exact = {recorder.is_exact(int(s)) for s in self.ids.flat}
        if exact == {True}:
            return grad
        operands = [recorder.operand(v) for v in (grad, 0.0 if near is None else near)]
        if exact != {False} or any(v is None for v in operands):
            raise TraceError("an arctan2 angle of mixed kinds")
        derivative, reference = operands
        assert derivative is not None and reference is not None

        def op(g: int, angle: int, centre: int) -> int:
            return recorder.emit(JUMP, False, g, angle, centre)

        return _elementwise(recorder, op, derivative, self[..., None], reference[..., None])

    def __pow__(self, exponent: int) -> Any:
        if exponent == 1:
            return self
        if exponent == 2:
            return self.unary("square")
        raise TraceError(f"power {exponent!r} of a traced interval is not on the tape")

    def product_rule(self, da: Any, b: Any, a: Any, db: Any) -> Symbol:
        """``da * b[..., None] + a[..., None] * db`` (:func:`intervals.product_rule`)."""
        recorder = self.recorder
        parts = []
        for part, trailing in ((da, False), (b, True), (a, True), (db, False)):
            value = recorder.operand(part)
            if value is None:
                raise TraceError(f"a product rule's operand is a {type(part).__name__}")
            parts.append(value[..., None] if trailing else value)

        def op(*slots: int) -> int:
            return recorder.emit(PRODUCT_RULE, False, *slots)

        return _elementwise(recorder, op, *parts)

    def intersect(self, other: Any) -> NoReturn:
        """Not on the tape: raises :class:`TraceError`."""
        raise TraceError("intersect is not on the tape")

    def sum(self, axis: int | None = None) -> NoReturn:
        """Not on the tape: raises :class:`TraceError`."""
        raise TraceError("sum is not on the tape")


# -- deferred calls -----------------------------------------------------------------------


def _flatten(value: Any, leaves: list[Any], kinds: Any = (Interval, np.ndarray)) -> Any:
    """A template of ``value`` whose objects of ``kinds`` are numbered leaves (appended to
    ``leaves``); tuples, lists and Duals are followed, other objects kept as they are."""
    if isinstance(value, Dual):
        return ("dual", _flatten(value.value, leaves, kinds), _flatten(value.grad, leaves, kinds))
    if isinstance(value, tuple | list):
        return (type(value).__name__, [_flatten(v, leaves, kinds) for v in value])
    if isinstance(value, dict):
        return ("dict", {k: _flatten(v, leaves, kinds) for k, v in value.items()})
    if isinstance(value, kinds):
        leaves.append(value)
        return ("leaf", len(leaves) - 1)
    return ("object", value)


def _rebuild(template: Any, leaves: Sequence[Any]) -> Any:
    kind = template[0]
    if kind == "dual":
        value, grad = _rebuild(template[1], leaves), _rebuild(template[2], leaves)
        return Dual(value, grad)
    if kind in ("tuple", "list"):
        items = [_rebuild(t, leaves) for t in template[1]]
        return tuple(items) if kind == "tuple" else items
    if kind == "leaf":
        return leaves[template[1]]
    if kind == "dict":
        return {k: _rebuild(t, leaves) for k, t in template[1].items()}
    return template[1]


def _traced_in(value: Any) -> Recorder | None:
    leaves: list[Symbol] = []
    _flatten(value, leaves, Symbol)
    return leaves[0].recorder if leaves else None


def _stand_in(symbol: Symbol, exact: bool) -> Any:
    """A concrete value of a Symbol's shape, to learn the structure of a deferred result."""
    if exact:
        return np.full(symbol.shape, 0.5)
    return from_ends(np.full(symbol.shape, 0.25), np.full(symbol.shape, 0.5))


def defer(function: Callable[..., Any], *args: Any, **kwargs: Any) -> Any:
    """``function(*args, **kwargs)``, recorded as a :class:`Deferred` call where an argument is
    traced (else called at once)."""
    recorder = _traced_in((args, kwargs))
    if recorder is None:
        return function(*args, **kwargs)
    leaves: list[Symbol] = []
    template = _flatten(traced_leaves(recorder, (args, kwargs)), leaves, Symbol)
    inputs, stand_ins = [], []
    for leaf in leaves:
        if leaf.recorder is not recorder:
            raise TraceError("two tapes in one operation")
        exact = all(recorder.is_exact(int(s)) for s in leaf.ids.ravel())
        inputs.append((leaf.ids, exact))
        stand_ins.append(_stand_in(leaf, exact))
    call_args, call_kwargs = _rebuild(template, stand_ins)
    with np.errstate(all="ignore"):
        result = function(*call_args, **call_kwargs)
    results: list[Any] = []
    outputs = _flatten(result, results)
    slots, symbols = [], []
    for leaf in results:
        exact = isinstance(leaf, np.ndarray)
        if exact and leaf.dtype != np.float64:
            raise TraceError(f"a deferred call returned a {leaf.dtype} array")
        shape = np.shape(leaf)
        count = int(np.prod(shape, dtype=int))
        ids = np.array([recorder.slot(exact) for _ in range(count)], dtype=np.int64)
        ids = ids.reshape(shape)
        slots.append((ids, exact))
        symbols.append(Symbol(recorder, ids))
    recorder.events.append(Deferred(function, template, inputs, outputs, slots))
    return _rebuild(outputs, symbols)


def traced_leaves(recorder: Recorder, value: Any) -> Any:
    """``value`` with its constant Intervals and float arrays of one box (leading axis 1) as
    constant Symbols: run, they are broadcast over the boxes like the traced leaves."""
    leaves: list[Any] = []
    template = _flatten(value, leaves)
    symbols = [
        recorder.operand(leaf)
        if not isinstance(leaf, Symbol)
        and (isinstance(leaf, Interval) or leaf.dtype == np.float64)
        and len(leaf.shape) >= 1
        and leaf.shape[0] == 1
        else leaf
        for leaf in leaves
    ]
    return _rebuild(template, symbols)


def _on_tape(function: Callable[..., Any], *library: str) -> Callable[..., Any]:
    """A transcendental function of :mod:`preloadcli.core.numeric`, on the tape where the C
    library's functions it calls (``library``: a Dual's sin needs cos too) are numpy's
    (:func:`compiled_intervals.transcendentals_are_numpys`), else deferred: either way the
    numpy layer's results."""

    def call(*args: Any, **kwargs: Any) -> Any:
        if compiled_intervals.supported() and compiled_intervals.transcendentals_are_numpys(
            *library
        ):
            return function(*args, **kwargs)
        return defer(function, *args, **kwargs)

    return call


class _Space:
    """The ``xp`` of a traced model: :mod:`preloadcli.core.numeric`, on the tape but for what
    it does not port, deferred (:func:`defer`): the min and max of Duals, ``stack``, and sin,
    cos, arctan and arctan2 where the C library's are not numpy's."""

    pi = numeric.pi
    sqrt = staticmethod(numeric.sqrt)
    square = staticmethod(numeric.square)
    hypot = staticmethod(numeric.hypot)
    sin = staticmethod(_on_tape(numeric.sin, "sin", "cos"))
    cos = staticmethod(_on_tape(numeric.cos, "sin", "cos"))
    arctan = staticmethod(_on_tape(numeric.arctan, "arctan"))
    arctan2 = staticmethod(_on_tape(numeric.arctan2, "arctan2"))
    absolute = abs = staticmethod(numeric.absolute)

    @staticmethod
    def minimum(a: Any, b: Any) -> Any:
        if isinstance(a, Dual) or isinstance(b, Dual):
            return defer(numeric.minimum, a, b)
        return numeric.minimum(a, b)

    @staticmethod
    def maximum(a: Any, b: Any) -> Any:
        if isinstance(a, Dual) or isinstance(b, Dual):
            return defer(numeric.maximum, a, b)
        return numeric.maximum(a, b)

    @staticmethod
    def stack(parts: Sequence[Any], axis: int = 0) -> Any:
        return defer(numeric.stack, list(parts), axis=axis)


#: The namespace to pass as ``xp`` to a model function being traced.
SPACE = _Space()


# -- the finished tape ----------------------------------------------------------------------


@dataclass(frozen=True)
class Tape:
    """A recorded model function, its slots mapped to registers of the interpreter.

    Attributes
    ----------
    code : ndarray of int64, shape (n, 6)
        Instructions ``op, out, a, b, c, d`` of registers (an unused operand: register 0).
    constants : ndarray of float64, shape (C, 2)
        The constants' ``[lo, hi]``: registers ``0 ... C - 1``.
    steps : tuple
        ``(start, stop)`` of a compiled segment of ``code``, or a :class:`Deferred` call (its
        slots mapped to registers).
    inputs : tuple of ndarray
        The registers of each input, shape ``(1,) + T``; ``exact_inputs`` whether each was
        traced as an exact float (its values must then be a float array, not an Interval).
    outputs : object
        The template of the function's result (:func:`_flatten`); ``leaves`` its traced leaves:
        registers and whether they are exact floats.
    registers : int
        Registers per box, the constants' included.
    """

    code: np.ndarray
    constants: np.ndarray
    steps: tuple[Any, ...]
    inputs: tuple[np.ndarray, ...]
    outputs: Any
    leaves: tuple[tuple[np.ndarray, bool], ...]
    registers: int
    exact_inputs: tuple[bool, ...] = ()


def _uses(event: Any) -> list[int]:
    if isinstance(event, Deferred):
        return [int(s) for ids, _ in event.inputs for s in ids.ravel() if s >= 0]
    return [s for s in event[2:] if s >= 0]


def _defines(event: Any) -> list[int]:
    if isinstance(event, Deferred):
        return [int(s) for ids, _ in event.results for s in ids.ravel()]
    return [event[1]]


def _live_events(events: list[Any], kept: set[int]) -> list[Any]:
    """The events whose results are used (dead code removed), in order."""
    live = set(kept)
    alive = []
    for event in reversed(events):
        if any(s in live for s in _defines(event)):
            live.update(_uses(event))
            alive.append(event)
    return alive[::-1]


class _Registers:
    """Linear-scan allocation of slots to registers, freed after their last use."""

    def __init__(self, events: list[Any], kept: set[int], base: int) -> None:
        self.base = base
        self.last = {s: i for i, event in enumerate(events) for s in _uses(event)}
        for s in kept:
            self.last[s] = len(events)
        self.of: dict[int, int] = {}
        self.free: list[int] = []
        self.count = 0

    def define(self, slot: int) -> int:
        register = self.free.pop() if self.free else self.count
        self.count = max(self.count, register + 1)
        self.of[slot] = register
        return register

    def release(self, position: int, slots: list[int]) -> None:
        for s in set(slots):
            if self.last.get(s, -1) <= position and s in self.of:
                self.free.append(self.of[s])

    def mapped_new(self, ids: np.ndarray) -> np.ndarray:
        for s in ids.ravel():
            self.define(int(s))
        return self.mapped(ids)

    def register(self, slot: int) -> int:
        """The register of a slot: constant ``c`` is register ``c``, the others follow."""
        return self.base + self.of[slot] if slot >= 0 else -1 - slot

    def mapped(self, ids: np.ndarray) -> np.ndarray:
        return np.vectorize(self.register, otypes=[np.int64])(ids)


def finish(recorder: Recorder, result: Any) -> Tape:
    """The tape of a traced function's ``result`` (registers allocated, dead code removed).

    Raises
    ------
    TraceError
        If the result holds a Symbol of another tape.
    """
    leaves: list[Symbol] = []
    outputs = _flatten(result, leaves, Symbol)
    if any(leaf.recorder is not recorder for leaf in leaves):
        raise TraceError("a result of another tape")
    kept = {int(s) for leaf in leaves for s in leaf.ids.ravel() if s >= 0}
    events = _live_events(recorder.events, kept)
    registers = _Registers(events, kept, len(recorder.constants))
    inputs = []
    for ids in recorder.inputs:
        for s in ids.ravel():
            registers.define(int(s))
        inputs.append(registers.mapped(ids))
    for s in list(registers.of):  # an input never used: its register is free at once
        if s not in registers.last:
            registers.free.append(registers.of[s])
    rows: list[list[int]] = []
    steps: list[Any] = []
    start = 0
    for position, event in enumerate(events):
        if isinstance(event, Deferred):
            if len(rows) > start:
                steps.append((start, len(rows)))
            start = len(rows)
            uses = [(registers.mapped(ids), exact) for ids, exact in event.inputs]
            # results in registers of their own: an input (a view of its register) may be
            # among the results, written one after the other
            defs = [(registers.mapped_new(ids), exact) for ids, exact in event.results]
            registers.release(position, _uses(event) + _defines(event))
            steps.append(Deferred(event.function, event.template, uses, event.outputs, defs))
            continue
        op, out, *operands = event
        mapped = [registers.register(s) for s in operands]
        registers.release(position, _uses(event))
        registers.define(out)
        rows.append([op, registers.register(out), *mapped])
    if len(rows) > start:
        steps.append((start, len(rows)))
    return Tape(
        code=np.array(rows, dtype=np.int64).reshape(-1, 6),
        constants=np.array(recorder.constants, dtype=np.float64).reshape(-1, 2),
        steps=tuple(steps),
        inputs=tuple(inputs),
        outputs=outputs,
        leaves=tuple(
            (registers.mapped(leaf.ids), all(recorder.is_exact(int(s)) for s in leaf.ids.ravel()))
            for leaf in leaves
        ),
        registers=len(recorder.constants) + registers.count,
        exact_inputs=tuple(
            all(recorder.is_exact(int(s)) for s in ids.ravel()) for ids in recorder.inputs
        ),
    )


# -- running a tape ---------------------------------------------------------------------------


def _gather(registers: np.ndarray, ids: np.ndarray, exact: bool) -> Any:
    """The values of registers ``ids`` (shape ``(1,) + T``) over all boxes: ``(B,) + T``."""
    count = registers.shape[2]
    if ids.shape == (1,):  # one value per box: views of its register's rows, read-only
        lo = registers[int(ids[0]), 0]
        lo.flags.writeable = False
        return lo if exact else from_ends(lo, registers[int(ids[0]), 1])
    values = registers[ids.reshape(-1)]  # (n, 2, B)
    shape = (count, *ids.shape[1:]) if ids.ndim else (count,)
    lo = np.ascontiguousarray(values[:, 0].T).reshape(shape)
    if exact:
        return lo
    return from_ends(lo, np.ascontiguousarray(values[:, 1].T).reshape(shape))


def _scatter(registers: np.ndarray, ids: np.ndarray, exact: bool, value: Any) -> None:
    """Write a deferred call's result leaf (or an input) into the registers ``ids``."""
    count = registers.shape[2]
    shape = (count, *ids.shape[1:])
    ends: tuple[Any, Any]
    if exact and isinstance(value, np.ndarray):
        ends = (value, value)
    elif not exact and isinstance(value, Interval):
        ends = (value.lo, value.hi)
    else:
        raise TraceError("a deferred call's result changed its type")
    flat = ids.reshape(-1)
    for k, end in enumerate(ends):
        if np.ndim(end) != len(shape):
            raise TraceError("a deferred call's result changed its shape")
        if ids.shape == (1,):
            registers[int(ids[0]), k] = end
            continue
        try:
            registers[flat, k] = np.broadcast_to(end, shape).reshape(count, -1).T
        except ValueError as error:  # not of the traced shape: the interval layer encloses it
            raise TraceError(f"a value of another shape than traced: {error}") from None


def _replay(call: Deferred, registers: np.ndarray) -> None:
    leaves = [_gather(registers, ids, exact) for ids, exact in call.inputs]
    args, kwargs = _rebuild(call.template, leaves)
    with np.errstate(all="ignore"):
        result = call.function(*args, **kwargs)
    values: list[Any] = []
    _flatten(result, values)
    if len(values) != len(call.results):
        raise TraceError("a deferred call's result changed its structure")
    for (ids, exact), value in zip(call.results, values, strict=True):
        _scatter(registers, ids, exact, value)


def run(tape: Tape, inputs: Sequence[Any], count: int, interpreter: Callable[..., None]) -> Any:
    """The traced function's result over ``count`` boxes.

    Parameters
    ----------
    tape : Tape
        The recorded function (:func:`finish`).
    inputs : sequence
        Per input of the tape, its values over the boxes, shape ``(B,) + T``: an Interval, or a
        float array for an exact input (as its Interval ``[v, v]``).
    count : int
        The number of boxes ``B``.
    interpreter : callable
        The compiled interpreter (:func:`preloadcli.core.compiled_intervals.load_tape`).

    Returns
    -------
    object
        Like the traced function's result: Intervals (float arrays for exact leaves) of the
        batch shape ``(B,)`` followed by their trailing axes, in the same tuples, lists and
        Duals.

    Raises
    ------
    TraceError
        If a deferred call's result does not have the structure it had when traced, or an input
        is an Interval where an exact float was traced (or the other way round).
    """
    registers = np.empty((tape.registers, 2, count))
    registers[: len(tape.constants)] = tape.constants[:, :, None]
    for ids, exact, value in zip(tape.inputs, tape.exact_inputs, inputs, strict=True):
        if exact == isinstance(value, Interval):  # an Interval where a float was traced: its
            raise TraceError("an input is not of the kind traced")  # lower end alone is unsound
        _scatter(registers, ids, exact, value)
    for step in tape.steps:
        if isinstance(step, Deferred):
            _replay(step, registers)
        else:
            interpreter(tape.code, step[0], step[1], registers)
    leaves = [_gather(registers, ids, exact) for ids, exact in tape.leaves]
    return _rebuild(tape.outputs, leaves)
