"""Rigorous enclosures of a model function over batches of boxes: natural and centred forms.

A model function ``f(xp, *parameters)`` (written with the arithmetic operators and the
functions of :mod:`preloadcli.core.numeric`) is evaluated over boxes of its parameters, each an
:class:`~preloadcli.core.intervals.Interval` of the batch shape ``B`` (boxes lead). It returns one
output or a tuple/list of outputs, each of shape ``B + T`` (trailing axes ``T`` for, e.g., the
three legs).

- The **natural** enclosure evaluates ``f`` on the Intervals: first order, its excess width over
  the true range shrinks like the box width ``w``.
- The **centred** (mean-value) form, for a box ``X`` with a centre ``c`` in it:

  ``f(X) ⊆ F(c) + sum_j G_j(X) (X_j - c_j)``,

  where ``F(c)`` encloses ``f(c)`` (``f`` on thin intervals at ``c``) and ``G_j(X)`` encloses
  ``df/dx_j`` over the whole box (a :class:`~preloadcli.core.dual.Dual` over Intervals). It
  holds by the mean-value theorem along the segment from ``c`` to each ``x`` in ``X``, which
  stays in the convex box; for ``|x|``, min and max by Lebourg's theorem with Clarke's
  gradient. Its excess width shrinks like ``w**2``; it is intersected with the natural
  enclosure (the Dual's value part), which is tighter on large boxes.

The caller checks the domain (``sqrt`` of a negative part, boxes where an angle jumps: see
:func:`~preloadcli.core.transcendental.branch_interior`): where a derivative is unbounded the
centred form is the natural enclosure, and where the two enclosures are disjoint (only possible
when a domain is violated) the result is empty (NaN), which proves nothing.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from preloadcli.core import intervals, numeric, tape
from preloadcli.core.dual import Dual, variables
from preloadcli.core.intervals import FloatArray, Interval, as_interval, stack

#: A model function: ``function(xp, *parameters)`` -> one output or a tuple/list of outputs.
ModelFunction = Callable[..., Any]


@dataclass(frozen=True)
class CentredForm:
    """The parts of a centred (mean-value) form, one entry per output of the function.

    Attributes
    ----------
    enclosure : tuple of Interval
        ``mean_value ∩ natural``, shape ``B + T``.
    mean_value : tuple of Interval
        ``centre + sum_j gradient[..., j] * (box_j - mid_j)``: the mean-value form alone, whose
        excess width shrinks like the square of the box width.
    centre : tuple of Interval
        Enclosure of the function at the boxes' midpoints.
    gradient : tuple of Interval
        Enclosures of the derivatives over each box, shape ``B + T + (k,)``, ``k`` the number
        of parameters: what a branch and bound reads to choose the direction to split.
    natural : tuple of Interval
        The natural interval extension over each box.
    over_box : tuple of Interval
        Enclosures of the derivatives over each box (what a branch and bound reads to choose
        the direction to split): ``gradient`` itself, but for a :func:`combined` form whose
        ``gradient`` may be an affine form's (the derivatives at the centre, which do not show
        where the function curves).
    """

    enclosure: tuple[Interval, ...]
    mean_value: tuple[Interval, ...]
    centre: tuple[Interval, ...]
    gradient: tuple[Interval, ...]
    natural: tuple[Interval, ...]
    over_box: tuple[Interval, ...] = ()

    @property
    def slopes(self) -> tuple[Interval, ...]:
        """The derivative enclosures over the boxes (``over_box``, else ``gradient``)."""
        return self.over_box or self.gradient


def _outputs(result: Any) -> tuple[Any, ...]:
    return tuple(result) if isinstance(result, tuple | list) else (result,)


def _batch_shape(box: Sequence[Interval]) -> tuple[int, ...]:
    if len(box) == 0:
        raise ValueError("a box needs at least one parameter")
    for j, side in enumerate(box):
        if not isinstance(side, Interval):
            raise TypeError(f"box parameter {j} is a {type(side).__name__}, expected an Interval")
        if not np.all(np.isfinite(side.lo) & np.isfinite(side.hi)):
            raise ValueError(f"box parameter {j} has unbounded or empty intervals")
    return np.broadcast_shapes(*(side.shape for side in box))


def natural_enclosure(
    function: ModelFunction, box: Sequence[Interval]
) -> Interval | tuple[Interval, ...]:
    """The natural interval extension of ``function`` over each box.

    Parameters
    ----------
    function : callable
        ``function(xp, *parameters)``, called once with ``xp = preloadcli.core.numeric``.
    box : sequence of Interval
        One Interval per parameter, broadcastable to the batch shape ``B``.

    Returns
    -------
    Interval or tuple of Interval
        Like the function's output: one enclosure, or one per output.
    """
    _batch_shape(box)
    result = function(numeric, *box)
    outputs = tuple(as_interval(out) for out in _outputs(result))
    return outputs if isinstance(result, tuple | list) else outputs[0]


def centred_form(function: ModelFunction, box: Sequence[Interval]) -> CentredForm:
    """The centred (mean-value) form of ``function`` over each box, with its parts.

    Parameters
    ----------
    function : callable
        ``function(xp, *parameters)``, called twice with ``xp = preloadcli.core.numeric``: on
        thin intervals at the midpoints, and on Duals over the boxes (``k = len(box)``
        directions).
    box : sequence of Interval
        One Interval per parameter, broadcastable to the batch shape ``B``; every output must
        have shape ``B + T``.

    Returns
    -------
    CentredForm
        Enclosure, centre value, gradient and natural enclosure per output (module docstring).

    Raises
    ------
    TypeError
        If a box parameter is not an Interval.
    ValueError
        If the box has no parameters, unbounded or empty intervals, or an output's leading
        axes are not the batch shape.
    """
    return _centred(function, box)[0]


def _centred(function: ModelFunction, box: Sequence[Interval]) -> tuple[CentredForm, bool]:
    """The centred form, and whether the function returned a tuple/list of outputs."""
    batch = _batch_shape(box)
    middles = [side.mid for side in box]
    at_centre = _outputs(function(numeric, *(Interval.point(m) for m in middles)))
    result = function(numeric, *variables(list(box)))
    return _assembled(box, middles, batch, at_centre, result)


def _assembled(
    box: Sequence[Interval],
    middles: Sequence[FloatArray],
    batch: tuple[int, ...],
    at_centre: Sequence[Any],
    result: Any,
    batched: bool = False,
) -> tuple[CentredForm, bool]:
    """The centred form from the function's values at the centres and over the boxes.

    ``batched``: outputs of the batch shape computed at once, stacked (elementwise operations
    and sums along the directions: the same doubles as one by one)."""
    over_box = _outputs(result)
    offsets = stack(
        [(side - m).broadcast_to(batch) for side, m in zip(box, middles, strict=True)], axis=-1
    )
    values = [
        _output_parts(j, centre, value, len(box), batch)
        for j, (centre, value) in enumerate(zip(at_centre, over_box, strict=True))
    ]
    if batched and all(v[3] == batch for v in values) and values:
        joined = stack([v[2] for v in values], axis=-2)
        means = stack([v[0].broadcast_to(batch) for v in values], axis=-1) + (
            joined * offsets.reshape(batch + (1, len(box)))
        ).sum(axis=-1)
        bounds = means.intersect(stack([v[1].broadcast_to(batch) for v in values], axis=-1))
        parts = [(bounds[..., j], means[..., j], v[0], v[2], v[1]) for j, v in enumerate(values)]
    else:
        parts = []
        for centre, natural, gradient, shape in values:
            spread = offsets.reshape(batch + (1,) * (len(shape) - len(batch)) + (len(box),))
            mean_value = centre + (gradient * spread).sum(axis=-1)
            enclosure = mean_value.intersect(natural)
            parts.append((enclosure, mean_value, centre, gradient, natural))
    enclosures, mean_values, centres, gradients, naturals = zip(*parts, strict=True)
    form = CentredForm(
        enclosure=tuple(enclosures),
        mean_value=tuple(mean_values),
        centre=tuple(centres),
        gradient=tuple(gradients),
        natural=tuple(naturals),
    )
    return form, isinstance(result, tuple | list)


def _output_parts(
    j: int, centre_value: Any, box_value: Any, k: int, batch: tuple[int, ...]
) -> tuple[Interval, Interval, Interval, tuple[int, ...]]:
    """Output ``j``'s centre value, natural enclosure, gradient (``k`` directions) and shape."""
    centre = as_interval(centre_value)
    if isinstance(box_value, Dual):
        natural, gradient = as_interval(box_value.value), as_interval(box_value.grad)
    else:  # an output that does not depend on the parameters
        natural = as_interval(box_value)
        gradient = Interval.point(np.zeros(natural.shape + (k,)))
    shape = np.broadcast_shapes(natural.shape, centre.shape)
    if len(shape) < len(batch):  # an output without the batch axes: the same for every box
        shape = np.broadcast_shapes(shape, batch)
    try:
        np.broadcast_shapes(shape[: len(batch)], batch)
    except ValueError:
        raise ValueError(
            f"output {j} has shape {shape}: expected the batch shape {batch} "
            "followed by trailing axes"
        ) from None
    return centre, natural, gradient, shape


#: A model function's maker: ``make(data)`` -> ``function(xp, *parameters)`` whose per-box data
#: (arrays with the boxes leading, or None) are ``data``.
ModelMaker = Callable[[Sequence[Any]], ModelFunction]


def trace_centred(make: ModelMaker, parameters: int, data: Sequence[Any]) -> tape.Tape:
    """The tape (:mod:`preloadcli.core.tape`) of the two evaluations of :func:`centred_form`
    (at the boxes' centres, and on Duals over the boxes) of the function ``make(data)``.

    Parameters
    ----------
    make : callable
        ``make(data)`` -> ``function(xp, *parameters)``, called once on traced data.
    parameters : int
        The number of parameters of a box.
    data : sequence of ndarray or None
        Per-box data (the boxes leading), traced as exact inputs; None stays None.

    Raises
    ------
    TraceError
        If the function reads a concrete value of its traced arguments.
    """
    recorder = tape.Recorder()
    sides = [recorder.input((), exact=False) for _ in range(parameters)]
    middles = [recorder.input((), exact=False) for _ in range(parameters)]
    traced = [None if d is None else recorder.input(np.shape(d)[1:], exact=True) for d in data]
    function = make(traced)
    at_centre = list(_outputs(function(tape.SPACE, *middles)))
    result = function(tape.SPACE, *variables(sides))
    return tape.finish(recorder, tape.traced_leaves(recorder, (at_centre, result)))


def fused_centred_form(
    traced: tape.Tape,
    box: Sequence[Interval],
    data: Sequence[Any],
    interpreter: Callable[..., None],
) -> CentredForm:
    """:func:`centred_form` of a traced function (:func:`trace_centred`) over a batch of boxes,
    its two evaluations run by the compiled tape ``interpreter``: bit-identical results.

    Raises
    ------
    TraceError
        If the batch is not one axis of boxes, or a deferred call's result changed its
        structure (the caller evaluates the function on the interval layer).
    TypeError, ValueError
        As :func:`centred_form`.
    """
    batch = _batch_shape(box)
    if len(batch) != 1 or any(side.shape != batch for side in box):
        raise tape.TraceError("a traced form runs on one axis of boxes")
    middles = [side.mid for side in box]
    inputs = [*box, *(Interval.point(m) for m in middles), *(d for d in data if d is not None)]
    at_centre, result = tape.run(traced, inputs, batch[0], interpreter)
    return _assembled(box, middles, batch, tuple(at_centre), result, batched=True)[0]


def centred_enclosure(
    function: ModelFunction, box: Sequence[Interval]
) -> Interval | tuple[Interval, ...]:
    """Rigorous enclosure of ``function`` over each box by the centred (mean-value) form.

    Parameters
    ----------
    function : callable
        ``function(xp, *parameters)`` (see :func:`centred_form`).
    box : sequence of Interval
        One Interval per parameter, broadcastable to the batch shape ``B``.

    Returns
    -------
    Interval or tuple of Interval
        Like the function's output: ``(F(c) + sum_j G_j(X) (X_j - c_j)) ∩ F(X)`` per output,
        shape ``B + T``.

    Examples
    --------
    >>> import numpy as np
    >>> from preloadcli.core.intervals import Interval
    >>> t = Interval(np.array([0.0, 1.0]), np.array([0.01, 1.01]))
    >>> bound = centred_enclosure(lambda xp, t: xp.sqrt(1.0 - xp.square(0.5 * xp.cos(t))), [t])
    >>> bool(np.all(bound.width < 1e-2))
    True
    """
    form, sequence = _centred(function, box)
    return form.enclosure if sequence else form.enclosure[0]


def affine_form(function: ModelFunction, box: Sequence[Interval]) -> CentredForm:
    """The affine form (:mod:`preloadcli.core.affine`) of ``function`` over each box, as the
    parts of a centred form: ``centre`` encloses the form's centre with its remainder
    (``centre +- err``), ``gradient`` is its linear part per unit of each parameter (thin
    intervals: the derivatives at the centre, not over the box), ``enclosure``, ``mean_value``
    and ``natural`` are its range. So ``f(u) in centre + sum_j gradient_j (u_j - mid_j)``
    holds over the box, as for :func:`centred_form`, and a row built from the two parts alone
    gives away only the second-order remainder.

    Raises
    ------
    TypeError, ValueError
        As :func:`centred_form`.
    """
    from preloadcli.core import affine

    batch = _batch_shape(box)
    forms = affine.variables(list(box))
    radii = np.stack(
        [np.broadcast_to(form.coef.hi[..., j], batch) for j, form in enumerate(forms)], axis=-1
    )
    with np.errstate(all="ignore"):  # an unbounded remainder (inf, or inf * 0) is handled below
        result = _outputs(function(numeric, *forms))
    safe = np.where(radii > 0.0, radii, 1.0)
    parts = []
    for value in result:
        if isinstance(value, affine.Affine):
            with np.errstate(all="ignore"):
                span = value.range()
            err = np.where(np.isnan(value.err), np.inf, value.err)
            unbounded = ~(np.isfinite(span.lo) & np.isfinite(span.hi))
            if np.any(unbounded):  # no bound from this form: it must not narrow the other
                span = intervals.where(unbounded, Interval.entire(span.shape), span)
                err = np.where(unbounded, np.inf, err)
            centre = value.centre + Interval(-err, err)
            shape = value.shape
            scale = safe.reshape(batch + (1,) * (len(shape) - len(batch)) + (len(box),))
            gradient = value.coef / Interval.point(np.broadcast_to(scale, value.coef.shape))
        else:
            span = as_interval(value)
            centre = span
            gradient = Interval.point(np.zeros(span.shape + (len(box),)))
        parts.append((span, span, centre, gradient, span))
    return CentredForm(*(tuple(p[i] for p in parts) for i in range(5)))


def combined(first: CentredForm, second: CentredForm, radius: FloatArray) -> CentredForm:
    """Two forms of one function over the same boxes as one: the intersection of their
    enclosures, and per output element the centre and gradient of the form whose linear
    bound ``centre - sum_j mag(gradient_j) r_j`` is the higher (each pair holds on its own;
    a pair is never mixed). ``radius``: the boxes' half-widths, shape ``B + (k,)``."""
    batch = radius.shape[:-1]
    enclosures, means, centres, gradients = [], [], [], []
    for n in range(len(first.enclosure)):
        a_centre, b_centre = first.centre[n], second.centre[n]
        a_grad, b_grad = first.gradient[n], second.gradient[n]
        extra = len(a_grad.shape) - 1 - len(batch)
        r = radius.reshape(batch + (1,) * extra + radius.shape[-1:])
        with np.errstate(invalid="ignore"):
            a_width = np.sum(a_grad.mag * r, axis=-1) + a_centre.rad
            b_width = np.sum(b_grad.mag * r, axis=-1) + b_centre.rad
            take = np.isfinite(b_width) & ~(a_width <= b_width)
        centres.append(intervals.where(take, b_centre, a_centre))
        gradients.append(intervals.where(take[..., None], b_grad, a_grad))
        enclosures.append(first.enclosure[n].intersect(second.enclosure[n]))
        means.append(first.mean_value[n].intersect(second.mean_value[n]))
    return CentredForm(
        tuple(enclosures),
        tuple(means),
        tuple(centres),
        tuple(gradients),
        first.natural,
        first.slopes,
    )
