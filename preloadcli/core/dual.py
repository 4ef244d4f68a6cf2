"""Forward-mode automatic differentiation, vectorised over batches and directions.

A :class:`Dual` carries a value of shape ``S`` and its derivatives along ``k`` directions in one
trailing axis, ``grad`` of shape ``S + (k,)``. Components are float arrays (exact Jacobians,
tests) or :class:`~preloadcli.core.intervals.Interval` (derivative enclosures over a box, for
mean-value forms); mixing them in one expression is allowed: an Interval anywhere makes the
result's value and gradient Intervals. Anything that is not a Dual (a float, an array, an
Interval) is a constant, with zero derivative.

The arithmetic operators are here; the elementary functions (``sqrt``, ``sin``, ...) and their
chain rules are in :mod:`preloadcli.core.numeric`. Duals do not nest (no second derivatives).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, NoReturn, TypeAlias

import numpy as np
from numpy.typing import ArrayLike

from preloadcli.core.intervals import FloatArray, Interval, Real, exact_operand, product_rule

#: A Dual's component: a float array or an Interval.
Component: TypeAlias = FloatArray | Interval


def _component(value: object) -> Component | None:
    """A constant operand as a component (float array or Interval); None if not a number."""
    if isinstance(value, Dual):
        return None
    constant = exact_operand(value)
    if constant is None or isinstance(constant, Interval | np.ndarray):
        return constant
    return np.asarray(constant)


def _same_directions(a: Dual, b: Dual) -> None:
    if a.directions != b.directions:
        raise ValueError(
            f"Duals with {a.directions} and {b.directions} derivative directions do not combine"
        )


def trailing(component: Component) -> Component:
    """``component[..., None]``: a value made to broadcast against a gradient."""
    return component[..., None]


def _broadcast(component: Component, shape: tuple[int, ...]) -> Component:
    if component.shape == shape:
        return component
    if isinstance(component, Interval):
        return component.broadcast_to(shape)
    return np.broadcast_to(component, shape)


def _enclose(grad: Any) -> Interval:
    """A float gradient as thin intervals; an infinite derivative becomes unbounded."""
    grad = np.asarray(grad, dtype=np.float64)
    infinite = np.isinf(grad)
    if not infinite.any():
        return Interval.point(grad)
    return Interval(np.where(infinite, -np.inf, grad), np.where(infinite, np.inf, grad))


def _make(value: Any, grad: Any) -> Dual:
    """A Dual from computed components, without checks (an Interval value makes grad one)."""
    if isinstance(value, Interval):
        if not isinstance(grad, Interval):
            grad = _enclose(grad)
    elif not isinstance(value, np.ndarray):
        value = np.asarray(value)
    result = object.__new__(Dual)
    object.__setattr__(result, "value", value)
    object.__setattr__(result, "grad", grad)
    return result


class Dual:
    """A value with its derivatives along ``k`` directions, immutable.

    Parameters
    ----------
    value : array_like or Interval
        Shape ``S``.
    grad : array_like or Interval
        Shape ``S + (k,)``: ``grad[..., j]`` is the derivative of ``value`` along direction j.
        Made an Interval when ``value`` is one (a float gradient of an enclosed value would
        round to nearest).

    Notes
    -----
    The components are not copied: a Dual is immutable (its attributes cannot be rebound), and
    the arrays it is given should not be changed afterwards.

    Raises
    ------
    ValueError
        If ``grad`` is not of shape ``value.shape + (k,)``.

    Examples
    --------
    >>> import numpy as np
    >>> x, y = variables([np.array([1.0, 2.0]), np.array([3.0, 4.0])])
    >>> (x * y).grad.tolist()
    [[3.0, 1.0], [4.0, 2.0]]
    """

    __slots__ = ("value", "grad")
    __array_ufunc__ = None

    value: Component
    grad: Component

    def __init__(self, value: ArrayLike | Interval, grad: ArrayLike | Interval) -> None:
        val = value if isinstance(value, Interval) else np.asarray(value, dtype=np.float64)
        der = grad if isinstance(grad, Interval) else np.asarray(grad, dtype=np.float64)
        if der.ndim != val.ndim + 1 or der.shape[:-1] != val.shape:
            raise ValueError(
                f"Dual gradient has shape {der.shape}: expected the value's shape {val.shape} "
                "plus one trailing axis of directions"
            )
        made = _make(val, der)
        object.__setattr__(self, "value", made.value)
        object.__setattr__(self, "grad", made.grad)

    def __setattr__(self, name: str, value: object) -> NoReturn:
        raise AttributeError("Dual is immutable")

    @classmethod
    def variable(cls, value: ArrayLike | Interval, index: int, directions: int) -> Dual:
        """Direction ``index`` of ``directions``: gradient one there, zero elsewhere.

        Raises
        ------
        ValueError
            If ``index`` is not in ``range(directions)``.
        """
        if not 0 <= index < directions:
            raise ValueError(f"variable index {index} is not in range({directions})")
        val = value if isinstance(value, Interval) else np.array(value, dtype=np.float64)
        seed = np.zeros(val.shape + (directions,))
        seed[..., index] = 1.0
        return _make(val, seed)

    @property
    def shape(self) -> tuple[int, ...]:
        """Shape of the value."""
        return self.value.shape

    @property
    def ndim(self) -> int:
        """Number of axes of the value."""
        return len(self.value.shape)

    @property
    def directions(self) -> int:
        """Number of derivative directions ``k``."""
        return self.grad.shape[-1]

    def __getitem__(self, key: Any) -> Dual:
        keys = key if isinstance(key, tuple) else (key,)
        grad_key = keys + (slice(None),) if any(k is Ellipsis for k in keys) else keys
        return _make(self.value[key], self.grad[grad_key])

    def __repr__(self) -> str:
        return f"Dual(value={self.value!r}, grad={self.grad!r})"

    def __bool__(self) -> NoReturn:
        raise TypeError("the truth value of a Dual is ambiguous; compare .value")

    # -- arithmetic -------------------------------------------------------------------------

    def __pos__(self) -> Dual:
        return self

    def __neg__(self) -> Dual:
        return _make(-self.value, -self.grad)

    def __add__(self, other: object) -> Dual:
        if isinstance(other, Dual):
            _same_directions(self, other)
            return _make(self.value + other.value, self.grad + other.grad)
        constant = _component(other)
        if constant is None:
            return NotImplemented
        value = self.value + constant
        return _make(value, _broadcast(self.grad, value.shape + (self.directions,)))

    __radd__ = __add__

    def __sub__(self, other: object) -> Dual:
        if isinstance(other, Dual):
            _same_directions(self, other)
            return _make(self.value - other.value, self.grad - other.grad)
        constant = _component(other)
        if constant is None:
            return NotImplemented
        value = self.value - constant
        return _make(value, _broadcast(self.grad, value.shape + (self.directions,)))

    def __rsub__(self, other: object) -> Dual:
        constant = _component(other)
        if constant is None:
            return NotImplemented
        value = constant - self.value
        return _make(value, _broadcast(-self.grad, value.shape + (self.directions,)))

    def __mul__(self, other: object) -> Dual:
        if isinstance(other, Dual):
            _same_directions(self, other)
            grad = product_rule(self.grad, other.value, self.value, other.grad)
            return _make(self.value * other.value, grad)
        constant = _component(other)
        if constant is None:
            return NotImplemented
        return _make(self.value * constant, self.grad * trailing(constant))

    __rmul__ = __mul__

    def __truediv__(self, other: object) -> Dual:
        if isinstance(other, Dual):
            _same_directions(self, other)
            quotient = self.value / other.value
            grad = (self.grad - trailing(quotient) * other.grad) / trailing(other.value)
            return _make(quotient, grad)
        constant = _component(other)
        if constant is None:
            return NotImplemented
        return _make(self.value / constant, self.grad / trailing(constant))

    def __rtruediv__(self, other: object) -> Dual:
        constant = _component(other)
        if constant is None:
            return NotImplemented
        quotient = constant / self.value
        return _make(quotient, -trailing(quotient / self.value) * self.grad)

    def __pow__(self, exponent: int) -> Dual:
        """Integer powers: ``d(x**n) = n x**(n-1) dx``."""
        if not isinstance(exponent, int | np.integer) or isinstance(exponent, bool):
            return NotImplemented
        n = int(exponent)
        if n == 0:
            return _make(self.value**0, self.grad * 0.0)
        if n == 1:
            return self
        return _make(self.value**n, trailing(n * self.value ** (n - 1)) * self.grad)


def variables(values: Sequence[ArrayLike | Interval]) -> tuple[Dual, ...]:
    """``k = len(values)`` independent variables: the j-th has gradient ``e_j``.

    Examples
    --------
    >>> x, y = variables([1.0, 2.0])
    >>> (x * y).grad.tolist()
    [2.0, 1.0]
    """
    return tuple(Dual.variable(value, j, len(values)) for j, value in enumerate(values))


def value_of(x: Dual | Component | Real) -> Any:
    """The value of a Dual, or ``x`` itself for a constant."""
    return x.value if isinstance(x, Dual) else x


def narrowed(x: Any, directions: int) -> Any:
    """A Dual restricted to its first ``directions`` derivative directions (a number as is).

    For a computation that depends on only some of the variables: carrying the others' zero
    derivatives through it would only cost time. :func:`widened` puts them back.
    """
    if not isinstance(x, Dual):
        return x
    return _make(x.value, x.grad[..., :directions])


def widened(x: Any, directions: int) -> Any:
    """A Dual padded with zero derivatives up to ``directions`` directions (a number as is)."""
    if not isinstance(x, Dual) or x.directions == directions:
        return x
    grad = x.grad
    pad = np.zeros(grad.shape[:-1] + (directions - grad.shape[-1],))
    if isinstance(grad, Interval):
        from preloadcli.core.intervals import concatenate

        return _make(x.value, concatenate([grad, Interval.point(pad)], axis=-1))
    return _make(x.value, np.concatenate([grad, pad], axis=-1))
