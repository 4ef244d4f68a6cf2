"""Compiling the model's pure functions with numba (the optional extra ``[fast]``).

The robot's kinematics is written once, as module-level functions of numbers in the array-API
style (``f(xp, cx, cy, *parameters)``, :mod:`preloadcli.core.architecture`); numpy runs them on
arrays, the interval and dual namespace on enclosures and derivatives. numba compiles the very
same functions for scalars once two things are bound that it cannot take from a caller:

- the namespace ``xp``: numba cannot receive a module from Python, so a compiled caller binds
  the name to :func:`namespace` (numpy's ``sqrt``, ``sin``, ``cos``, ``square``, ``absolute``
  and a compiled :func:`arctan2`) and passes it on, which numba does accept between compiled
  functions;
- the plain Python functions a function calls: numba calls only compiled ones, so
  :func:`compile_pure` compiles each such function of this package first (recursively) and
  gives the copy it compiles a globals dict in which their names are the compiled versions.

Nothing here knows a robot: the check kernel's compiled body
(:mod:`preloadcli.core.compiled_kernel`) is compiled the same way with its ``leg`` bound to an
architecture's leg function.

numba is imported only when something is compiled (``import preloadcli`` stays fast without
it, and works where it is not installed: :func:`available`).
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.util
import math
import signal
import sys
import threading
import types
from collections.abc import Callable, Iterator, Mapping
from functools import cache as memoised
from typing import Any, TypeVar

import numpy as np

#: The package whose plain functions :func:`compile_pure` compiles when called.
PACKAGE = "preloadcli."

#: The LLVM fast-math flags of the compiled :func:`arctan2`: fused multiply-adds only (its
#: divisions stay exact, so that it stays within an ulp of numpy's). The check kernel's body
#: has none: fused multiply-adds would make its numbers differ from the numpy kernel's in the
#: last bits (they did at 70 % of poses), and its reports must be the same to the last digit.
ARCTAN_MATH = frozenset({"contract"})
#: ``pi/2`` and ``pi/4`` as doubles, and what the double ``pi/2`` lacks of the real one.
HALF_PI = 1.5707963267948966
QUARTER_PI = 0.7853981633974483
HALF_PI_LOW = 6.123233995736766e-17
#: Cephes' rational approximation of ``atan(u) = u + u^3 P(u^2) / Q(u^2)`` on ``|u| <= 0.66``
#: (relative error about 1e-16).
ATAN_P = (
    -8.750608600031904122785e-1,
    -1.615753718733365076637e1,
    -7.500855792314704667340e1,
    -1.228866684490136173410e2,
    -6.485021904942025371773e1,
)
ATAN_Q = (
    2.485846490142306297962e1,
    1.650270098316988542046e2,
    4.328810604912902668951e2,
    4.853903996359136964868e2,
    1.945506571482613964425e2,
)


def available() -> bool:
    """Whether numba is installed (the ``[fast]`` extra)."""
    return importlib.util.find_spec("numba") is not None


@memoised
def numba_module() -> types.ModuleType:
    """numba, imported with its array functions' registry (``numba.np.arraymath``) loaded
    without ``scipy.linalg`` where that is safe.

    numba loads that registry at the first compilation or cache load of a process, and it
    imports ``scipy.linalg`` there only to learn whether BLAS is at hand for
    ``np.correlate`` and ``np.convolve`` (``_HAVE_BLAS``): 0.2-0.3 s of the 1e7-pose check, in
    a process that needs nothing else of ``scipy.linalg`` (``benchmarks/whole_check.py
    --stages``). No compiled function of this package calls those two (they would then use
    numba's own inner product: the same results); ``np.dot`` and ``np.linalg`` in a compiled
    function still import ``scipy.linalg`` when they are compiled. The module is kept out of
    ``sys.modules`` only while numba's registry is imported, and only where no other thread
    runs (another thread's ``import scipy.linalg`` would fail in that window: a Dask worker's
    tasks, a progress display), where ``scipy.linalg`` is not imported yet and the registry
    is not loaded yet; elsewhere numba is imported as it is.
    """
    import numba

    with _REGISTRY_LOCK:
        alone = threading.active_count() == 1
        if alone and not {"scipy.linalg", "numba.np.arraymath"} & sys.modules.keys():
            sys.modules["scipy.linalg"] = None  # type: ignore[assignment]  # import: ImportError
            try:
                import numba.np.arraymath  # noqa: F401
            finally:
                if "scipy.linalg" in sys.modules and sys.modules["scipy.linalg"] is None:
                    del sys.modules["scipy.linalg"]
    return numba


#: Held while :func:`numba_module` imports numba's registry (``functools.cache`` is no lock).
_REGISTRY_LOCK = threading.Lock()


@contextlib.contextmanager
def interrupts_deferred() -> Iterator[None]:
    """Ctrl-C (SIGINT) held back until the block ends, then raised as KeyboardInterrupt.

    For loading numba and its cached code: an interrupt inside ``import numba`` or a cache load
    leaves a half-imported module behind, which fails later as an internal error where the
    user asked to stop (exit 130, the partial report). Outside the main thread, or where the
    program installed its own SIGINT handler, the block runs as it is.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.getsignal(signal.SIGINT)
    if previous is not signal.default_int_handler:
        yield
        return
    caught: list[int] = []
    signal.signal(signal.SIGINT, lambda number, _frame: caught.append(number))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
    if caught:
        raise KeyboardInterrupt


def arctan2(y: float, x: float) -> float:
    """``atan2(y, x)`` [rad] of two floats, within about 2 ulp of the correctly rounded value.

    Compiled, it is a few multiplications and three divisions, inlined: several times faster
    than the C library's ``atan2`` numba calls for ``np.arctan2`` on scalars (numpy's own
    vectorised loop is what the numpy kernel uses). Reduction: with ``s, b`` the smaller and
    the larger of ``|x|, |y|``, ``atan(s / b)``, above ``s / b = 0.66`` as
    ``pi/4 + atan((s - b) / (s + b))``, by Cephes' rational approximation; then the quadrant
    from the signs (signed zeros as IEEE's ``atan2``).
    Infinite arguments are not handled (NaN); NaN gives NaN.
    """
    ay = abs(y)
    ax = abs(x)
    steep = ay > ax
    big = ay if steep else ax
    small = ax if steep else ay
    if big == 0.0:
        angle = 0.0
    else:
        base = 0.0
        low = 0.0
        if small > 0.66 * big:  # exact difference (Sterbenz): atan(u) = pi/4 + atan(v)
            u = (small - big) / (small + big)
            base = QUARTER_PI
            low = 0.5 * HALF_PI_LOW
        else:
            u = small / big
        z = u * u
        p = (((ATAN_P[0] * z + ATAN_P[1]) * z + ATAN_P[2]) * z + ATAN_P[3]) * z + ATAN_P[4]
        q = ((((z + ATAN_Q[0]) * z + ATAN_Q[1]) * z + ATAN_Q[2]) * z + ATAN_Q[3]) * z + ATAN_Q[4]
        angle = base + (u * (z * p / q) + u + low)
    if steep:
        angle = (HALF_PI - angle) + HALF_PI_LOW
    if math.copysign(1.0, x) < 0.0:
        angle = (2.0 * HALF_PI - angle) + 2.0 * HALF_PI_LOW
    return -angle if math.copysign(1.0, y) < 0.0 else angle


@memoised
def namespace() -> types.ModuleType:
    """The ``xp`` of compiled code: numpy's scalar functions and the compiled :func:`arctan2`."""
    space = types.ModuleType("preloadcli.core.compiled.xp")
    for name in ("sqrt", "sin", "cos", "square", "absolute"):
        setattr(space, name, getattr(np, name))
    space.arctan2 = compile_pure(arctan2, fastmath=ARCTAN_MATH)  # type: ignore[attr-defined]
    space.pi = float(np.pi)  # type: ignore[attr-defined]
    return space


def _called_functions(function: types.FunctionType) -> dict[str, types.FunctionType]:
    """The plain functions of this package that ``function`` names as globals."""
    found = {}
    for name in function.__code__.co_names:
        value = function.__globals__.get(name)
        if isinstance(value, types.FunctionType) and value.__module__.startswith(PACKAGE):
            found[name] = value
    return found


F = TypeVar("F", bound=Callable[..., Any])

#: Functions numba inlines where they are called (:func:`inlined`).
INLINED: set[Callable[..., Any]] = set()


def inlined(function: F) -> F:
    """Mark a pure function to be inlined (numba's ``inline="always"``) into the compiled
    functions that call it: a step of a hot loop split out for reading, whose arguments
    (tuples, arrays) would otherwise be passed through memory at every call."""
    INLINED.add(function)
    return function


def _names_used(function: types.FunctionType, seen: set[int] | None = None) -> set[str]:
    """The global names ``function`` and the plain functions it calls (recursively) use."""
    seen = set() if seen is None else seen
    seen.add(id(function))
    names = set(function.__code__.co_names)
    for called in _called_functions(function).values():
        if id(called) not in seen:
            names |= _names_used(called, seen)
    return names


def _code_digest(code: types.CodeType, digest: Any) -> None:
    digest.update(code.co_code)
    digest.update(repr(code.co_names).encode())
    for constant in code.co_consts:
        if isinstance(constant, types.CodeType):
            _code_digest(constant, digest)
        else:
            digest.update(repr(constant).encode())


def fingerprint(function: Callable[..., Any], bindings: Mapping[str, Any] | None = None) -> str:
    """A digest of a function's code and of every function it compiles with (recursively),
    including the bound ones: a cache key that changes when any of them is edited."""
    digest = hashlib.sha256()
    seen: set[int] = set()

    def add(current: Callable[..., Any]) -> None:
        if not isinstance(current, types.FunctionType) or id(current) in seen:
            return
        seen.add(id(current))
        digest.update(current.__qualname__.encode())
        digest.update(b"inlined" if current in INLINED else b"called")  # numba's cache: not seen
        _code_digest(current.__code__, digest)
        for called in _called_functions(current).values():
            add(called)

    add(function)
    for name, value in sorted((bindings or {}).items()):
        digest.update(name.encode())
        add(getattr(value, "py_func", value))
    add(arctan2)
    # the callees' names (_bound_suffix): no entry whose callees are named otherwise loads
    digest.update(b"callees named by their bindings")
    # numba's cache does not see the flags
    digest.update(repr(sorted(ARCTAN_MATH)).encode())
    return digest.hexdigest()[:16]


def compile_pure(
    function: Callable[..., Any],
    bindings: Mapping[str, Any] | None = None,
    *,
    suffix: str = "",
    parallel: bool = False,
    cache: bool = False,
    fastmath: frozenset[str] = frozenset(),
) -> Any:
    """numba's compiled version of a pure function, its globals bound (module docstring).

    Parameters
    ----------
    function : callable
        A module-level function of numbers (and arrays) that numba's nopython mode accepts once
        its globals are bound.
    bindings : mapping, optional
        Global names to bind (e.g. ``{"xp": namespace(), "leg": compiled leg function}``);
        every other global plain function of this package it calls is compiled (with those of
        the bindings it names as globals) and bound.
    suffix : str
        Appended to the compiled copy's name: the on-disk cache keys a function by its module
        and name, so each binding of one body needs its own (include :func:`fingerprint`).
    parallel, cache : bool
        numba's ``parallel`` (``prange`` loops on all cores) and ``cache`` (on disk). The
        compiled function releases the GIL (``nogil``): threads of a pool can run it at once.

    fastmath : frozenset of str
        LLVM fast-math flags (e.g. ``{"contract"}``) for ``function`` and the plain functions
        it calls, unless bound: bound functions keep their own (the compiled :func:`arctan2`
        of :func:`namespace` has :data:`ARCTAN_MATH` and stays within an ulp of numpy's).

    Division follows numpy's error model (``x / 0`` is inf or NaN, never an exception), and
    the arithmetic is IEEE's, never reassociated: without ``fastmath`` each operation gives
    numpy's double (to an ulp or two per operation with it).
    """
    bound = dict(bindings or {})
    names = tuple((name, id(value)) for name, value in sorted(bound.items()))
    key = (function, names, suffix, parallel, cache, fastmath)
    if key not in _COMPILED:
        _COMPILED[key] = _compile(function, bound, suffix, parallel, cache, fastmath)
    return _COMPILED[key]


#: Every compiled function of this process, by function, bindings and options.
_COMPILED: dict[tuple[Any, ...], Any] = {}


def compile_cached(function: Callable[..., Any]) -> Any:
    """:func:`compile_pure` of a function without bindings, cached on disk under its
    :func:`fingerprint` (numba's cache checks only the source file's time stamp: the digest
    names the code of the function and of everything it calls)."""
    return compile_pure(function, suffix="_" + fingerprint(function), cache=True)


def compile_ufunc(
    function: Callable[..., Any],
    signature: str,
    bindings: Mapping[str, Any] | None = None,
    *,
    suffix: str = "",
    cache: bool = False,
) -> Any:
    """A numpy ufunc compiled from a pure scalar function (numba's ``vectorize``).

    Parameters
    ----------
    function : callable
        A module-level function of scalars returning a scalar. The plain functions of this
        package it calls are compiled and bound as by :func:`compile_pure` (no fast-math:
        IEEE arithmetic, no fused multiply-adds).
    signature : str
        numba's type signature, e.g. ``"c16(f8, f8)"``: numpy broadcasts the operands and
        allocates the result, and one compiled loop computes it.
    bindings, suffix, cache : as for :func:`compile_pure`.

    Returns
    -------
    numpy.ufunc
        The ufunc itself (not numba's wrapper around it, which costs microseconds a call).
    """
    bound = dict(bindings or {})
    names = tuple((name, id(value)) for name, value in sorted(bound.items()))
    key = (function, names, suffix, signature, cache)
    if key not in _COMPILED:
        numba = numba_module()
        copy = _bound_copy(function, bound, suffix, frozenset())
        made = numba.vectorize([signature], cache=cache, nopython=True)(copy)
        _COMPILED[key] = getattr(made, "ufunc", made)
    return _COMPILED[key]


def _bound_copy(
    function: Callable[..., Any], bindings: dict[str, Any], suffix: str, fastmath: frozenset[str]
) -> types.FunctionType:
    """A copy of ``function`` whose globals are its bindings and its called functions compiled."""
    if not isinstance(function, types.FunctionType):
        raise TypeError(f"compile_pure needs a plain Python function, got {function!r}")
    scope = dict(function.__globals__)
    for name, called in _called_functions(function).items():
        if name not in bindings:  # compiled with the bindings it (or what it calls) names
            names = _names_used(called)
            passed = {key: value for key, value in bindings.items() if key in names}
            # a callee bound to something is named after it too (_bound_suffix)
            suffix_of = _bound_suffix(called, passed)
            scope[name] = compile_pure(called, passed, suffix=suffix_of, fastmath=fastmath)
    scope.update(bindings)
    copy = types.FunctionType(
        function.__code__, scope, function.__name__, function.__defaults__, function.__closure__
    )
    # numba's cache and its symbols do not see the flags: a copy with fast-math is named apart
    flags = "".join(f"_{flag}" for flag in sorted(fastmath))
    copy.__qualname__ = function.__qualname__ + suffix + flags
    copy.__module__ = function.__module__
    copy.__doc__ = function.__doc__
    return copy


def _bound_suffix(function: types.FunctionType, bindings: Mapping[str, Any]) -> str:
    """The suffix of a called function's compiled copy: its :func:`fingerprint` with the
    bindings it uses, or none without bindings.

    numba names a compiled function's symbol after its qualified name, its argument types and
    a counter of the process (``check_chunk`` is the ``v8`` of a process whose first compiled
    function is the check kernel), and links its callees into a cached caller as weak
    (``linkonce_odr``) symbols. Two cache entries written by two processes (xdist workers)
    then hold two ``check_chunk`` bound to different leg functions under one symbol, and a
    process that loads both calls the first one's from the second (numba issue 10486): the
    3-RRR kernel ran the 3-PRR legs on 3-RRR parameters (NaN). A copy named after what it is
    bound to has a symbol of its own; one bound alike is the same code in any process."""
    return "_" + fingerprint(function, bindings) if bindings else ""


def _compile(
    function: Callable[..., Any],
    bindings: dict[str, Any],
    suffix: str,
    parallel: bool,
    cache: bool,
    fastmath: frozenset[str],
) -> Any:
    numba = numba_module()
    copy = _bound_copy(function, bindings, suffix, fastmath)
    return numba.njit(
        copy,
        error_model="numpy",
        parallel=parallel,
        cache=cache,
        nogil=True,
        fastmath=set(fastmath) if fastmath else False,
        inline="always" if function in INLINED else "never",
    )
