"""What a box of the certifier is judged by: the quantities over it, enclosed or at points.

:func:`quantities` evaluates, at the parameters of a box (task, then tolerances), every number
the verdict needs (the worst-case efforts, the listed cases', ``det J``, the legs' reach, the
spring torques, the actuator coordinates; for a certified design also the efforts' affine terms
in the assembly angles), on any evaluator: :func:`enclose` gives rigorous enclosures of them
over whole boxes (:mod:`preloadcli.core.enclosure`), :func:`evaluate_points` their ordinary
floating-point values. :func:`split_shares` says which parameter of a box causes most of their
widths (the one to split).
"""

from __future__ import annotations

import dataclasses
import sys
import time
from typing import Any

import numpy as np

from preloadcli.core import compiled, compiled_intervals, intervals, jets, numeric
from preloadcli.core.architecture import ActuatorMaps, Robot
from preloadcli.core.boxes import Boxes
from preloadcli.core.certifier_problem import Problem, resident_bytes
from preloadcli.core.certifier_settings import SETTINGS
from preloadcli.core.dual import Dual, narrowed, widened
from preloadcli.core.dynamics import worst_loads
from preloadcli.core.effort import aligned_legs, angle_changes, effort_terms, model_at
from preloadcli.core.enclosure import (
    CentredForm,
    ModelMaker,
    affine_form,
    centred_form,
    combined,
    fused_centred_form,
    trace_centred,
)
from preloadcli.core.intervals import Interval, from_ends
from preloadcli.core.pieces import CUBIC_DURATION, Pieces
from preloadcli.core.pieces import pose as piece_pose
from preloadcli.core.robot import FloatArray, wrap_angle
from preloadcli.core.tape import TraceError


def quantities(
    xp: Any,
    problem: Problem,
    pieces: Pieces,
    rows: FloatArray,
    near: FloatArray | None,
    assembly: FloatArray,
    params: tuple[Any, ...],
    design: bool = False,
    timed: tuple[Any, Any] | None = None,
) -> dict[str, list[Any]]:
    """Everything a box is judged by, at parameters ``params`` (task, then tolerances).

    Keys: ``worst`` (3), ``cases`` (3 C) and ``torque`` (3) at the assembly angles ``zeta0``
    [rad]; ``det`` (1), ``reach`` (3), ``q`` (3); with ``design`` also the affine terms in
    ``zeta0`` (:class:`~preloadcli.core.effort.EffortTerms`): ``offsets`` (3),
    ``case_offsets`` (3 C), ``torque_offsets`` (3), ``coefficients`` (9, ``[i * 3 + k]``) and
    ``torque_rates`` (3). A robot with mass (``problem.motion``): its worst motion load is
    taken off every effort (:func:`~preloadcli.core.dynamics.worst_loads`; ``timed``, a timed
    path's ``(v^2, a)``, encloses the time law over the box or is its values at points).
    """
    d = pieces.dimensions
    directions = params[0].directions if isinstance(params[0], Dual) else 0
    springs_only = not problem.tolerances.geometry
    task = params[:d]
    if springs_only and directions > d:  # the kinematics depend on the task's parameters only
        task = tuple(narrowed(p, d) for p in task)
    x, y, theta = piece_pose(xp, pieces, rows, task)
    robot, factors, angle_errors = problem.tolerances.apply(problem.robot, params[d:])
    home = problem.home_pose
    model = model_at(xp, robot, x, y, theta)
    loads = (
        None
        if problem.motion is None
        else _motion_loads(problem, pieces, rows, robot, model, (x, y, theta), task, timed)
    )
    start = _home_model(xp, problem, robot, rigorous=not isinstance(x, np.ndarray | float))
    if model.spring_rows is not None and near is not None and not problem.ordered:
        near = _within_pi(model.spring_rows, near)
    dpsi = angle_changes(
        xp, model.states, start.states, theta - float(home[2]), near, model.spring_rows
    )
    if springs_only and directions > d:
        model, dpsi = _widened(model, directions), tuple(widened(v, directions) for v in dpsi)
    springs, actuators = problem.robot.spring_count, problem.robot.dof
    rates = tuple(float(problem.stiffness[k]) * factors[k] for k in range(springs))
    terms = effort_terms(xp, model, dpsi, rates, angle_errors, problem.wrench_set, problem.cases)
    if loads is not None:
        if springs_only and directions > d:
            loads = [widened(v, directions) for v in loads]
        terms = dataclasses.replace(
            terms,
            offsets=tuple(o - w for o, w in zip(terms.offsets, loads, strict=True)),
            case_offsets=tuple(
                tuple(o - w for o, w in zip(case, loads, strict=True))
                for case in terms.case_offsets
            ),
        )
    out: dict[str, list[Any]] = {
        "det": [model.maps.det],
        "reach": [state.reach for state in model.states],
        "q": [state.q for state in model.states],
    }
    if assembly is not None:
        z = [assembly[..., k] for k in range(springs)]
        push = [
            sum(terms.coefficients[i][k] * z[k] for k in range(springs)) for i in range(actuators)
        ]
        out["worst"] = [terms.offsets[i] - push[i] for i in range(actuators)]
        out["cases"] = [case[i] - push[i] for case in terms.case_offsets for i in range(actuators)]
        out["torque"] = [terms.rates[k] * z[k] + terms.torque_offsets[k] for k in range(springs)]
    if design:
        out["offsets"] = list(terms.offsets)
        out["case_offsets"] = [case[i] for case in terms.case_offsets for i in range(actuators)]
        out["torque_offsets"] = list(terms.torque_offsets)
        out["coefficients"] = [
            terms.coefficients[i][k] for i in range(actuators) for k in range(springs)
        ]
        out["torque_rates"] = list(terms.rates)
    return out


def _within_pi(spring_rows: tuple[tuple[int, ...], ...], near: FloatArray) -> FloatArray:
    """A workspace's branch references for springs between legs: the legs' are each within pi
    of home, so their combination may lie 2 pi off; moved so that each spring's change is
    within pi of home, as the sampled check takes it (:func:`~preloadcli.core.effort.wrapped`)."""
    rows = np.array(spring_rows, dtype=np.float64)
    return aligned_legs(near, spring_rows, wrap_angle(np.asarray(near) @ rows.T))


def _motion_loads(
    problem: Problem,
    pieces: Pieces,
    rows: FloatArray,
    robot: Robot,
    model: Any,
    pose: tuple[Any, Any, Any],
    task: tuple[Any, ...],
    timed: tuple[Any, Any] | None,
) -> list[Any]:
    """The worst motion load per actuator at the task parameters ``task`` (any evaluator), with
    the robot's kinematics ``model`` at their ``pose``."""
    motion = problem.motion
    assert motion is not None
    # derivatives of the piece's map by u, scaled: a timed law's path by its length (s = u L:
    # dx/ds, d2x/ds2), a timed CSV path's cubic by its duration (t = t0 + u dt: xd, xdd)
    scale: Any = None
    if motion.law is not None:
        scale = motion.length
    elif pieces.kind == "cubic":
        scale = rows[:, CUBIC_DURATION]
    path = None
    if scale is not None:
        moving = piece_pose(jets, pieces, rows, (jets.Jet(task[0], 1.0, 0.0),))
        path = (
            tuple(p.first / scale for p in moving),
            tuple(p.second / (scale * scale) for p in moving),
        )
    return worst_loads(
        motion,
        robot,
        pose,
        model.maps.rows,
        path,
        timed,
    )


def _widened(model: Any, directions: int) -> Any:
    """The kinematics' numbers padded with zero derivatives up to ``directions``."""
    maps = model.maps
    states = tuple(
        dataclasses.replace(
            state,
            **{
                name: widened(getattr(state, name), directions)
                for name in ("q", "reach", "spring_x", "spring_y")
            },
        )
        for state in model.states
    )
    wider = ActuatorMaps(
        rows=tuple(tuple(widened(v, directions) for v in row) for row in maps.rows),
        springs=tuple(tuple(widened(v, directions) for v in row) for row in maps.springs),
        det=widened(maps.det, directions),
    )
    return dataclasses.replace(model, states=states, maps=wider)


def _home_model(xp: Any, problem: Problem, robot: Robot, rigorous: bool) -> Any:
    """The robot at the home pose: once per problem for the nominal geometry (as thin intervals
    where the evaluation is rigorous), per call where the geometry is toleranced."""
    home = problem.home_pose
    if problem.tolerances.geometry:  # the home pose's kinematics depend on the tolerances
        return model_at(xp, robot, float(home[0]), float(home[1]), float(home[2]))
    key = "interval" if rigorous else "float"
    cache = problem.cache
    if key not in cache:
        pose: tuple[Any, ...] = (
            tuple(Interval.point(np.asarray(float(v))) for v in home)
            if rigorous
            else tuple(float(v) for v in home)
        )
        cache[key] = model_at(xp, robot, *pose)
    return cache[key]


_ORDER = (
    "worst",
    "cases",
    "det",
    "reach",
    "torque",
    "q",
    "offsets",
    "case_offsets",
    "torque_offsets",
    "coefficients",
    "torque_rates",
)


def _flatten(values: dict[str, list[Any]]) -> tuple[list[Any], dict[str, slice]]:
    flat: list[Any] = []
    layout: dict[str, slice] = {}
    for key in _ORDER:
        if key in values:
            layout[key] = slice(len(flat), len(flat) + len(values[key]))
            flat.extend(values[key])
    return flat, layout


def enclose(
    problem: Problem, boxes: Boxes, assembly: FloatArray, design: bool = False
) -> tuple[CentredForm, dict[str, slice]]:
    """Centred-form enclosures of the box quantities (:func:`quantities`) over ``boxes``.

    Once the enclosures of this process have taken :data:`SETTINGS.compile_after` seconds (at
    once if numba is already loaded, or ``PRELOADCLI_INTERVALS=compiled``), the interval layer's
    compiled operations are engaged (:func:`preloadcli.core.intervals.accelerate`): their results
    are bit-identical, and loading them costs about as much (0.9 s idle).
    """
    if intervals.implementation() == "numpy":
        _engage_compiled()
    started = time.perf_counter()
    try:
        return _enclose(problem, boxes, assembly, design)
    finally:
        _ENGAGE.seconds += time.perf_counter() - started


@dataclasses.dataclass
class _Engagement:
    """The seconds the enclosures of this process have taken so far, and what loading the
    compiled interval layer added to the process's resident memory [bytes]."""

    seconds: float = 0.0
    loaded_bytes: int = 0


def library_bytes() -> int:
    """What loading the compiled interval layer added to this process's resident memory
    [bytes]: numba's and LLVM's code and data (about 120 MB), not a run's working memory (the
    certifier's memory budget leaves it out)."""
    return _ENGAGE.loaded_bytes


_ENGAGE = _Engagement()


def _engage_compiled() -> None:
    setting = intervals.implementation_setting()
    if setting == "numpy":
        return
    if setting == "compiled" or _numba_loaded() or _ENGAGE.seconds >= SETTINGS.compile_after:
        before = resident_bytes()
        with compiled.interrupts_deferred():  # never Ctrl-C inside numba's import
            engaged = intervals.accelerate()
        if engaged:
            if compiled_intervals.fused_setting() != "never":  # the tapes' interpreter with it
                compiled_intervals.load_tape()
            _ENGAGE.loaded_bytes += max(0, resident_bytes() - before)


def _numba_loaded() -> bool:
    """Whether this process has imported numba already (the compiled layer then costs only
    its cached kernels)."""
    return "numba" in sys.modules


def _enclose(
    problem: Problem, boxes: Boxes, assembly: FloatArray, design: bool
) -> tuple[CentredForm, dict[str, slice]]:
    pieces = problem.pieces[boxes.group]
    rows = pieces.table[boxes.piece]
    layout: dict[str, slice] = {}
    motion = problem.motion
    timed = None
    if motion is not None and motion.law is not None:
        timed = motion.factor_ranges(boxes.lo[:, 0], boxes.hi[:, 0])
    box = [Interval(boxes.lo[:, j], boxes.hi[:, j]) for j in range(boxes.lo.shape[1])]
    data = (rows, boxes.near, assembly)
    if not problem.tolerances.count and timed is None:
        fused = _fused_form(problem, boxes.group, design, box, data, layout)
        if fused is not None:
            return fused, layout
    function = _model(problem, pieces, design, timed, layout, len(boxes))(data)
    form = centred_form(function, box)
    if problem.tolerances.count:
        # Many small parameters: the centred form's derivatives, enclosed over the whole
        # tolerance box, carry the dependency effect of every one of them (on the 3-RRR's 21
        # tolerances the rows gave away three times the efforts' true variation); an affine
        # form's linear part is the derivative at the centre and its excess second order.
        # Without tolerances the centred form is as tight on the few task parameters, at
        # half the cost.
        form = combined(form, affine_form(function, box), 0.5 * (boxes.hi - boxes.lo))
    return form, layout


def _model(
    problem: Problem,
    pieces: Pieces,
    design: bool,
    timed: tuple[Any, Any] | None,
    layout: dict[str, slice],
    count: int,
) -> ModelMaker:
    """The box quantities as a model function of the box parameters, given the per-box data
    ``(rows, near, assembly)`` (:func:`quantities`) of ``count`` boxes; ``layout`` receives
    where each quantity lies among the outputs."""

    def make(data: Any) -> Any:
        rows, near, assembly = data

        def function(xp: Any, *params: Any) -> list[Any]:
            values = quantities(xp, problem, pieces, rows, near, assembly, params, design, timed)
            flat, where = _flatten(values)
            layout.update(where)
            shape = (count,)
            return [v if _shape_of(v) == shape else v + np.zeros(shape) for v in flat]

        return function

    return make


def _shape_of(value: Any) -> tuple[int, ...]:
    inner = getattr(value, "value", value)
    return tuple(inner.shape) if isinstance(inner, Interval) else np.shape(inner)


def _fused_form(
    problem: Problem,
    group: int,
    design: bool,
    box: list[Interval],
    data: tuple[Any, ...],
    layout: dict[str, slice],
) -> CentredForm | None:
    """The centred form by the compiled tape of the box quantities (:mod:`preloadcli.core.tape`),
    traced once per problem, group and shape of the data, or None where it does not run: the
    fused layer is not engaged (:func:`fused_engaged`), or the model cannot be traced (the
    reason in ``problem.cache["tape reasons"]``, under :func:`fused_key`'s key)."""
    if not fused_engaged(problem, len(box[0])):
        return None
    key = fused_key(group, design, len(box), data)
    tapes = problem.cache.setdefault("tapes", {})
    if key not in tapes:
        traced_layout: dict[str, slice] = {}
        make = _model(problem, problem.pieces[group], design, None, traced_layout, 1)
        try:
            tapes[key] = (trace_centred(make, len(box), data), traced_layout)
        except (TraceError, TypeError, ValueError, AttributeError, IndexError) as error:
            tapes[key] = None
            reasons = problem.cache.setdefault("tape reasons", {})
            reasons[key] = f"{type(error).__name__}: {error}"
    if tapes[key] is None:
        return None
    traced, traced_layout = tapes[key]
    try:
        form = fused_centred_form(traced, box, data, _interpreter())
    except TraceError:
        return None
    layout.update(traced_layout)
    return form


def _interpreter() -> Any:
    """The compiled tape interpreter (loaded with the compiled layer, or here where the layer
    was engaged by ``intervals.use``); what loading it adds to the process's memory (numba's
    code) counted with the compiled layer's (:func:`library_bytes`), not as a run's."""
    if compiled_intervals.load_tape.cache_info().currsize:
        return compiled_intervals.load_tape()
    before = resident_bytes()
    interpreter = compiled_intervals.load_tape()
    _ENGAGE.loaded_bytes += max(0, resident_bytes() - before)
    return interpreter


def fused_key(group: int, design: bool, parameters: int, data: tuple[Any, ...]) -> tuple[Any, ...]:
    """The key of a traced tape in ``problem.cache``: what determines the model's structure."""
    shapes = tuple(None if d is None else np.shape(d)[1:] for d in data)
    return ("tape", group, design, parameters, shapes)


def fused_engaged(problem: Problem, count: int) -> bool:
    """Whether the enclosures of ``count`` more boxes of ``problem`` run as a compiled tape.

    Only with the compiled interval layer engaged (:func:`preloadcli.core.intervals.implementation`)
    and as ``PRELOADCLI_FUSED`` says: ``never``; ``always``; ``auto`` (the default) once the
    problem's enclosures have taken ``SETTINGS.fused_after`` boxes, so that a short run does
    not pay for the trace (about 0.3 s on the idle 2-core machine).

    Raises
    ------
    ValueError
        If ``PRELOADCLI_FUSED`` is set to anything else.
    """
    setting = compiled_intervals.fused_setting()
    seen = problem.cache.get("enclosed boxes", 0)
    problem.cache["enclosed boxes"] = seen + count
    if intervals.implementation() != "compiled" or setting == "never":
        return False
    return setting == "always" or seen >= SETTINGS.fused_after


def evaluate_points(
    problem: Problem,
    group: int,
    piece: np.ndarray,
    points: FloatArray,
    near: FloatArray | None,
    assembly: FloatArray,
) -> dict[str, FloatArray]:
    """The box quantities by ordinary floating point at points ``(B, d + t)``."""
    pieces = problem.pieces[group]
    rows = pieces.table[piece]
    params = tuple(points[:, j] for j in range(points.shape[1]))
    motion = problem.motion
    timed = None
    if motion is not None and motion.law is not None:
        timed = motion.factors(points[:, 0])
    with np.errstate(all="ignore"):
        values = quantities(numeric, problem, pieces, rows, near, assembly, params, False, timed)
    count = points.shape[0]
    return {
        key: np.stack(
            [np.broadcast_to(np.asarray(v, dtype=np.float64), (count,)) for v in vals], -1
        )
        if vals
        else np.zeros((count, 0))
        for key, vals in values.items()
    }


def overestimate(gradient: Interval) -> FloatArray:
    """How much ``mag`` of a derivative enclosure exceeds the derivative at the box's centre
    could be: ``mag - |mid|`` (the part of a mean-value form's spread that splitting removes;
    the rest is the function's true variation). Unbounded: infinite."""
    with np.errstate(invalid="ignore"):
        over = gradient.mag - np.abs(gradient.mid)
    return np.where(np.isfinite(over), np.maximum(over, 0.0), np.inf)


def split_shares(
    form: CentredForm,
    layout: dict[str, slice],
    radius: FloatArray,
    task: int,
    rows: np.ndarray | None = None,
) -> FloatArray:
    """Per box and parameter, the largest share of an enclosure's width it causes: the whole
    spread ``|gradient| r`` for the first ``task`` parameters (splitting them also closes in on
    where a function is least), the overestimation alone (:func:`overestimate`) for the others
    (splitting a parameter a function depends on linearly gains nothing). ``rows``, a mask of
    the form's boxes, selects those of ``radius`` (None: all); the outputs are taken at once."""
    gradients = [g for name in _SPLIT_BY if name in layout for g in form.slopes[layout[name]]]
    if not gradients:
        return np.where(radius > 0, 0.0, -1.0)
    shape = (len(radius) if rows is None else len(rows), radius.shape[-1])
    lo = np.stack([np.broadcast_to(g.lo, shape) for g in gradients])
    hi = np.stack([np.broadcast_to(g.hi, shape) for g in gradients])
    gradient = from_ends(lo, hi) if rows is None else from_ends(lo[:, rows], hi[:, rows])
    magnitude = np.where(np.isfinite(gradient.mag), gradient.mag, 1e300)
    over = np.minimum(overestimate(gradient), 1e300)
    weight = np.concatenate([magnitude[..., :task], over[..., task:]], axis=-1)
    widths = weight * radius
    widest = widths[..., 0]
    for j in range(1, widths.shape[-1]):  # a few parameters: faster than a reduction along them
        widest = np.maximum(widest, widths[..., j])
    share = np.maximum(np.max(widths / np.maximum(widest, 1e-300)[..., None], axis=0), 0.0)
    return np.where(radius > 0, share, -1.0)


#: The quantities whose enclosures choose the parameter to split (:func:`split_shares`).
_SPLIT_BY = ("worst", "cases", "det", "reach")
