"""Rows of a design over whole boxes, and the proof a cover of them gives.

:func:`design_rows` turns the enclosures of a box (:func:`~preloadcli.core.box_quantities.enclose`)
into linear constraints ``a T <= b`` on the preloads that hold over the whole box and a trust
region of assembly angles; :class:`Cover` holds a cover of the task by such boxes and proves,
for a design, the boxes whose rows it meets (:meth:`Cover.proven_by_rows`). The optimisation on
the rows (the certified design) is :mod:`preloadcli.solvers.certified`'s.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from preloadcli.core.box_quantities import enclose, overestimate, split_shares
from preloadcli.core.boxes import Boxes
from preloadcli.core.certifier_problem import Problem, torque_bounds
from preloadcli.core.certifier_settings import SETTINGS
from preloadcli.core.enclosure import CentredForm
from preloadcli.core.intervals import Interval, stack
from preloadcli.core.robot import FloatArray


@dataclass(frozen=True)
class DesignRows:
    """Linear constraints ``a T <= b`` on the preloads ``T = K zeta0`` that hold over whole
    boxes, for every ``zeta0`` within ``rho`` of ``zeta0_ref`` (a trust region).

    Attributes
    ----------
    a : ndarray, shape (M, s)
        Rows [-] (``s`` springs).
    b : ndarray, shape (M,)
        Right-hand sides [N or N m].
    box : ndarray of int, shape (M,)
        The box of each row (index into the batch).
    actuator : ndarray of int, shape (M,)
        The actuator (``0 .. n-1``) of each row, or the spring ``k`` (``n + k``: its upper torque
        limit, ``n + s + k``: its lower), with ``n`` actuators and ``s`` springs (3 and 3 on
        the paper's robot).
    loss : ndarray, shape (M,)
        What the row gives away to hold over its whole box [N or N m]: its right side is the
        centre's value less this.
    excess : ndarray, shape (M,)
        Of that, what is overestimation (the rest is the effort's true variation over the box):
        what splitting the box can win back.
    """

    a: FloatArray
    b: FloatArray
    box: np.ndarray
    actuator: np.ndarray
    loss: FloatArray
    excess: FloatArray


def effort_row(
    value: Interval,
    spread: FloatArray,
    a_mid: FloatArray,
    a_rad: FloatArray,
    a_spread: FloatArray,
    reference: FloatArray,
    rho: FloatArray,
) -> FloatArray:
    """The right side ``b`` of an effort's row ``mid(A(c)) . z <= b - threshold``
    (:func:`design_rows`): a lower bound of ``f(u; z) + mid(A(c)) . z`` over the box and every
    ``|z - z_ref| <= rho``.

    ``value``, ``spread``: the centre enclosure of ``F = f(u; z_ref)`` and ``sum_j r_j
    mag(d_j F)``; ``a_mid``, ``a_rad`` ``(B, 3)``: the coefficients' centre enclosure;
    ``a_spread`` ``(B, 3)``: ``sum_j r_j mag(d_j A_k)``; ``reference``: ``z_ref`` [rad].
    """
    return value.lo - spread + a_mid @ reference - a_rad @ rho - a_spread @ rho


def design_rows(
    problem: Problem, boxes: Boxes, reference: FloatArray, rho: FloatArray
) -> tuple[DesignRows, np.ndarray, FloatArray]:
    """Rigorous linear constraints of a design over each box (and whether the box is usable).

    For actuator ``i`` over a box with centre ``c`` and half-widths ``r_j``, with
    ``f_i(u; z) = -A_i(u) . z + B_i(u)`` (:class:`~preloadcli.core.effort.EffortTerms`),
    ``F_i(u) = f_i(u; z_ref)`` and ``|z - z_ref| <= rho``: ``f_i(u; z) = F_i(u) - A_i(u) .
    (z - z_ref)``, each of ``F_i`` and ``A_i`` bounded by its own centre and gradient
    (:func:`effort_row`):

        f_i(u; z) >= lo(F_i(c)) - sum_j r_j mag(d_j F_i) - mid(A_i(c)) . (z - z_ref)
                     - rad(A_i(c)) . rho - sum_j r_j mag(d_j A_i) . rho

    where ``d_j F_i`` (the derivative at the reference design: tight, it keeps the cancellation
    between the springs' and the wrench's variation) and ``d_j A_i`` are the derivatives over the
    box (a centred form) or at its centre with the remainder in the centre (an affine form,
    :func:`~preloadcli.core.enclosure.combined`): each output's pair holds on its own, so the row
    holds whichever form each output took. Requiring the right side to be ``>= threshold`` is
    one linear row in ``T = K z`` per (box, actuator, case). Spring torque
    limits give rows the same way. A box where a leg may not reach, ``det J`` may vanish or
    an enclosure is unbounded (a box too large for the mean-value form) gives no rows at all:
    it must be split before a design is accepted.
    """
    count = len(boxes)
    assembly = np.broadcast_to(reference, (count, problem.robot.spring_count))
    form, layout = enclose(problem, boxes, assembly, design=True)
    enclosed = _Enclosed(form, layout, 0.5 * (boxes.hi - boxes.lo))
    reach = stack(list(form.enclosure[layout["reach"]]), axis=-1)
    det = form.enclosure[layout["det"]][0]
    usable = np.all(reach.lo > 0.0, axis=-1) & ((det.lo > 0.0) | (det.hi < 0.0))
    rows = _RowList(count)
    _effort_rows(problem, enclosed, reference, rho, rows)
    _torque_rows(problem, enclosed, reference, rho, rows)
    a = np.concatenate(rows.a)
    b = np.concatenate(rows.b)
    box = np.concatenate([np.arange(count)] * len(rows.b))
    actuator = np.concatenate([np.full(count, i) for i in rows.actuator])
    loss = np.concatenate(rows.loss)
    over = np.concatenate(rows.excess)
    finite = np.isfinite(b) & np.all(np.isfinite(a), axis=-1)
    usable &= np.bincount(box[~finite], minlength=count) == 0  # a box must give every row
    keep = usable[box]
    b = b - SETTINGS.row_rounding * (1.0 + np.abs(b))  # the row's own arithmetic's rounding
    kept = DesignRows(a[keep], b[keep], box[keep], actuator[keep], loss[keep], over[keep])
    return kept, usable, split_shares(form, layout, enclosed.radius, 0)


@dataclass(frozen=True)
class _Enclosed:
    """A batch's enclosures (:func:`~preloadcli.core.box_quantities.enclose`) and half-widths
    ``r`` ``(B, D)``, read by output name."""

    form: CentredForm
    layout: dict[str, slice]
    radius: FloatArray

    def centre(self, name: str) -> list[Interval]:
        """The outputs' enclosures at the boxes' centres."""
        return list(self.form.centre[self.layout[name]])

    def spread(self, name: str) -> list[FloatArray]:
        """Per output, ``sum_j r_j mag(gradient_j)``."""
        return [np.sum(g.mag * self.radius, axis=-1) for g in self.form.gradient[self.layout[name]]]

    def excess(self, name: str) -> list[FloatArray]:
        """Per output, what of its spread is overestimation (:func:`overestimate`)."""
        gradients = self.form.gradient[self.layout[name]]
        return [np.sum(overestimate(g) * self.radius, axis=-1) for g in gradients]


@dataclass
class _RowList:
    """Rows collected per kind, each an array over the batch's ``count`` boxes."""

    count: int
    a: list[FloatArray] = field(default_factory=list)
    b: list[FloatArray] = field(default_factory=list)
    actuator: list[int] = field(default_factory=list)
    loss: list[FloatArray] = field(default_factory=list)
    excess: list[FloatArray] = field(default_factory=list)

    def add(
        self, a: FloatArray, b: FloatArray, actuator: int, loss: FloatArray, excess: FloatArray
    ) -> None:
        """One row per box: ``a T <= b`` of ``actuator`` (:attr:`DesignRows.actuator`)."""
        self.a.append(a)
        self.b.append(b)
        self.actuator.append(actuator)
        self.loss.append(loss)
        self.excess.append(excess)


def _effort_rows(
    problem: Problem, enclosed: _Enclosed, reference: FloatArray, rho: FloatArray, rows: _RowList
) -> None:
    """The rows of every actuator's worst-case effort and every listed case's
    (:func:`design_rows`)."""
    count = rows.count
    n, s = problem.robot.dof, problem.robot.spring_count
    coefficients = enclosed.centre("coefficients")  # [i * s + k]
    magnitude = np.stack(enclosed.spread("coefficients"), axis=-1).reshape(
        count, n, s
    )  # sum_j r_j mag(d_j A_ik)

    def add(value: Interval, derivative: FloatArray, over: FloatArray, i: int) -> None:
        """The row of actuator ``i`` from ``F_i``'s centre ``value`` and spread."""
        a_mid = np.stack([coefficients[i * s + k].mid for k in range(s)], -1)  # (B, s)
        a_rad = np.stack([coefficients[i * s + k].rad for k in range(s)], -1)
        row = effort_row(value, derivative, a_mid, a_rad, magnitude[:, i, :], reference, rho)
        # what the row gives away below the centre's value; of it, what splitting wins back
        # (the derivatives' overestimation, and an affine form's remainder, in its centre's
        # radius, which shrinks with the square of the width)
        given = a_rad @ rho + magnitude[:, i, :] @ rho
        loss = given + derivative + 2.0 * value.rad
        rows.add(
            a_mid / problem.stiffness,
            row - problem.threshold,
            i,
            loss,
            given + over + 2.0 * value.rad,
        )

    worst = enclosed.centre("worst")
    worst_spread, worst_excess = enclosed.spread("worst"), enclosed.excess("worst")
    for i in range(n):
        add(worst[i], worst_spread[i], worst_excess[i], i)
    if problem.cases.size:
        cases = enclosed.centre("cases")
        case_spread, case_excess = enclosed.spread("cases"), enclosed.excess("cases")
        for c in range(len(problem.cases)):
            for i in range(n):
                j = c * n + i
                add(cases[j], case_spread[j], case_excess[j], i)


def _torque_rows(
    problem: Problem, enclosed: _Enclosed, reference: FloatArray, rho: FloatArray, rows: _RowList
) -> None:
    """The rows of the spring torque limits (:func:`design_rows`): ``tau_k(u; z) = t_k(u) +
    rate_k(u) (z_k - z_ref_k)``, ``t_k = tau_k(u; z_ref)``, each of ``t_k`` and ``rate_k``
    bounded by its own centre and gradient."""
    low, high = torque_bounds(problem)
    if low is None and high is None:
        return
    stiffness = problem.stiffness
    rates = enclosed.centre("torque_rates")
    torques = enclosed.centre("torque")
    torque_spread, torque_excess = enclosed.spread("torque"), enclosed.excess("torque")
    rate_grad = enclosed.spread("torque_rates")
    n, s = problem.robot.dof, problem.robot.spring_count
    for k in range(s):
        unit = np.zeros((rows.count, s))
        unit[:, k] = rates[k].mid / stiffness[k]
        shift = rates[k].mid * reference[k]  # mid(rate) z_ref
        given = rates[k].rad * rho[k] + rate_grad[k] * rho[k]
        loss = given + torque_spread[k]
        lost = loss + 2.0 * torques[k].rad
        over = given + torque_excess[k] + 2.0 * torques[k].rad
        if high is not None:  # tau_k <= high_k
            rows.add(unit, high[k] - torques[k].hi + shift - loss, n + k, lost, over)
        if low is not None:  # tau_k >= low_k
            rows.add(-unit, torques[k].lo - shift - low[k] - loss, n + s + k, lost, over)


@dataclass(frozen=True)
class Cover:
    """A certified design's final boxes of one piece kind with the rows each gave
    (:func:`design_rows`) and the trust region ``[low, high]`` of assembly angles [rad] over
    which those rows hold."""

    boxes: Boxes
    rows: DesignRows
    low: FloatArray
    high: FloatArray
    usable: np.ndarray

    def proven_by_rows(
        self, problem: Problem, assembly: FloatArray
    ) -> tuple[np.ndarray, FloatArray] | None:
        """Which boxes the rows prove for the design ``assembly`` [rad], and each box's
        certified lower bound of each actuator's effort [N or N m].

        A box is proven when it gave rows (every leg reaches, ``det J`` keeps its sign, every
        enclosure bounded), the design lies in the trust region its rows hold for, and the
        design meets every one of its rows: each row is a rigorous lower bound of one effort
        (or spring torque limit) over the whole box (:func:`design_rows`), so
        ``effort >= threshold + b - a T``. None when the problem has stroke limits (which
        the rows do not hold).
        """
        if any(stroke is not None for stroke in problem.strokes):
            return None
        count = len(self.boxes)
        preloads = problem.stiffness * assembly
        inside = np.all((self.low <= assembly) & (assembly <= self.high), axis=-1)
        rows = self.rows
        slack = rows.b - rows.a @ preloads
        failed = np.bincount(rows.box[slack < 0.0], minlength=count) > 0
        proven = self.usable & inside & ~failed
        bound = np.full((count, problem.robot.dof), np.inf)
        effort = rows.actuator < problem.robot.dof
        np.minimum.at(
            bound,
            (rows.box[effort], rows.actuator[effort]),
            problem.threshold + slack[effort],
        )
        bound = np.where(proven[:, None], bound, -np.inf)
        return proven, bound
