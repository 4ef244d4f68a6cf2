"""The fused layer: the box quantities traced once into a tape and run compiled (core/tape.py).

Its enclosures (every part of the centred form) must be bit-identical to the numpy interval
layer's, the reference, on the generations the certifier really evaluates for every bundled
spec (every architecture, paths and workspaces, with their branch references), and on random
sub-boxes of them; a model the tape cannot trace must fall back, with its reason recorded.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterator
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from preloadcli.core import box_quantities, compiled_intervals, tape
from preloadcli.core import intervals as iv
from preloadcli.core.boxes import Boxes
from preloadcli.core.enclosure import CentredForm
from preloadcli.core.intervals import Interval
from tests.conftest import SPECS

pytest.importorskip("numba")

#: Every bundled spec but those whose springs are sized by the solve (a check needs their part
#: list): their box quantities are their base specs' (the part's limits bound the torques, which
#: the certifier compares outside the enclosures).
SPEC_FILES = sorted(p for p in SPECS.glob("*.yaml") if "size:" not in p.read_text())
#: The specs whose box quantities are not traced: a timed motion law (its time factors over a
#: box are computed outside the model function).
FALLS_BACK = ("wei-simaan-2010-dynamics",)


class _Enough(Exception):
    """Stops a certification once its first generations are captured."""


@cache
def captured_generations(spec: Path, count: int = 2) -> tuple[Any, ...]:
    """The first ``count`` generations the certifier encloses for the spec's sampled design:
    ``(problem, boxes, assembly, design)`` as the certifier passes them."""
    from preloadcli.analysis import solve
    from preloadcli.analysis.certification import certify_design
    from preloadcli.spec import load_spec

    loaded = load_spec(spec)
    solved = solve(loaded, certify=False)
    captured: list[Any] = []
    original = box_quantities._enclose

    def spy(problem: Any, boxes: Boxes, assembly: Any, design: bool) -> Any:
        copy = dataclasses.replace(
            boxes, lo=boxes.lo.copy(), hi=boxes.hi.copy(), near=np.array(boxes.near)
        )
        captured.append((problem, copy, np.array(assembly), design))
        if len(captured) >= count:
            raise _Enough
        return original(problem, boxes, assembly, design)

    box_quantities._enclose = spy
    try:
        certify_design(loaded, np.asarray(solved.preloads), np.asarray(solved.home_pose))
    except _Enough:
        pass
    finally:
        box_quantities._enclose = original
    return tuple(captured)


@cache
def design_generations(spec: Path, count: int = 2) -> tuple[Any, ...]:
    """The first ``count`` generations the certified solve encloses for its design rows (the
    efforts' affine terms in the assembly angles, ``design=True``)."""
    from preloadcli.analysis import solve
    from preloadcli.spec import load_spec

    captured: list[Any] = []
    original = box_quantities._enclose

    def spy(problem: Any, boxes: Boxes, assembly: Any, design: bool) -> Any:
        if design and len(captured) < count:
            copy = dataclasses.replace(
                boxes, lo=boxes.lo.copy(), hi=boxes.hi.copy(), near=np.array(boxes.near)
            )
            captured.append((problem, copy, None if assembly is None else np.array(assembly)))
        return original(problem, boxes, assembly, design)

    box_quantities._enclose = spy
    try:
        solve(load_spec(spec), certify=True)
    finally:
        box_quantities._enclose = original
    return tuple(captured)


@pytest.fixture
def layer(monkeypatch: pytest.MonkeyPatch) -> Iterator[Callable[[str], None]]:
    """Switch the interval layer (the fused tapes from the first box with ``compiled``)."""
    monkeypatch.setenv(compiled_intervals.FUSED_VARIABLE, "always")
    yield iv.use
    iv.use(None)


def assert_same_form(reference: CentredForm, fused: CentredForm) -> None:
    """Every part of the two forms equal, end for end, NaN in the same places."""
    for field in dataclasses.fields(reference):
        first, second = getattr(reference, field.name), getattr(fused, field.name)
        assert len(first) == len(second), field.name
        for n, (a, b) in enumerate(zip(first, second, strict=True)):
            assert a.shape == b.shape, (field.name, n)
            for end in ("lo", "hi"):
                x, y = getattr(a, end), getattr(b, end)
                same = (x == y) | (np.isnan(x) & np.isnan(y))
                assert same.all(), (field.name, n, end, x[~same][:3], y[~same][:3])


def both_forms(
    layer: Callable[[str], None], problem: Any, boxes: Boxes, assembly: Any, design: bool
) -> tuple[Any, Any, str | None]:
    """The numpy layer's form and layout, the fused layer's, and why the fused one did not run
    (None if it ran)."""
    layer("numpy")
    reference = box_quantities._enclose(problem, boxes, assembly, design)
    layer("compiled")
    ran: list[bool] = []
    run = tape.run

    def counted(*args: Any, **kwargs: Any) -> Any:
        result = run(*args, **kwargs)  # a TraceError: not counted
        ran.append(True)
        return result

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(tape, "run", counted)
        fused = box_quantities._enclose(problem, boxes, assembly, design)
    if problem.tolerances.count or problem.motion is not None:
        return reference, fused, "tolerances or motion: not traced"
    rows = problem.pieces[boxes.group].table[boxes.piece]
    key = box_quantities.fused_key(
        boxes.group, design, boxes.lo.shape[1], (rows, boxes.near, assembly)
    )
    if problem.cache["tapes"][key] is None:
        return reference, fused, problem.cache["tape reasons"][key]
    assert ran == [True], "a tape was traced, and its run fell back to the interval layer"
    return reference, fused, None


def sub_boxes(rng: np.random.Generator, boxes: Boxes) -> Boxes:
    """Random boxes inside the given ones (thin ones among them), the same references."""
    width = boxes.hi - boxes.lo
    u = rng.uniform(size=(2, *width.shape))
    u[:, ::7] = 0.0  # some thin
    lo = boxes.lo + width * u[0] * 0.9
    hi = lo + (boxes.hi - lo) * np.where(u[1] > 0, u[1], 0.0)
    return dataclasses.replace(boxes, lo=lo, hi=np.maximum(hi, lo))


@pytest.mark.parametrize("spec", SPEC_FILES, ids=[p.stem for p in SPEC_FILES])
def test_the_fused_form_is_bit_identical_to_the_numpy_layer_on_every_bundled_spec(
    layer: Callable[[str], None], spec: Path
) -> None:
    """The certifier's first generations of the spec's sampled design and random boxes inside
    them: the fused form's every part equals the numpy layer's (or it fell back, which the
    model's reason in the problem's cache says)."""
    rng = np.random.default_rng(len(spec.stem))
    for problem, boxes, assembly, design in captured_generations(spec):
        for candidate in (boxes, sub_boxes(rng, boxes)):
            (reference, where), (fused, fused_where), reason = both_forms(
                layer, problem, candidate, assembly, design
            )
            assert fused_where == where
            assert_same_form(reference, fused)
            assert reason is None or spec.stem in FALLS_BACK, reason


@pytest.mark.parametrize("name", ["3rrr", "five-bar"])
def test_the_design_rows_are_bit_identical_to_the_numpy_layer(
    layer: Callable[[str], None], name: str
) -> None:
    """The certified solve's design rows (the efforts' affine terms in the assembly angles):
    the fused form equals the numpy layer's, end for end."""
    generations = design_generations(SPECS / f"{name}.yaml")
    assert generations
    for problem, boxes, assembly in generations:
        (reference, where), (fused, fused_where), reason = both_forms(
            layer, problem, boxes, assembly, True
        )
        assert reason is None, reason
        assert fused_where == where
        assert_same_form(reference, fused)


# -- the tape on a function of every operation, and its fallback --------------------------------


def every_operation(data: Any) -> Callable[..., list[Any]]:
    """A model of two parameters using every operation the tape records or defers, with
    per-box data ``(offset (B,), angles (B, 2))`` entering as exact floats."""
    offset, angles = data

    def function(xp: Any, u: Any, v: Any) -> list[Any]:
        w = 1.5 * u - v / 3.0 + offset  # float x Dual, Dual op Dual, exact data
        r = xp.sqrt(xp.square(w) + 0.25) / (2.0 + xp.cos(v))
        angle = xp.arctan2(xp.sin(u) + 0.1, r, near=angles[..., 0])
        free = xp.arctan2(v - 0.2, u + 2.0)
        bent = xp.minimum(xp.absolute(w), xp.maximum(u, 1.0 - v)) ** 2
        return [
            angle,
            free * offset,
            bent - angles[..., 1] * 2.0,
            xp.hypot(u, v),
            -r,
            3.0 + 0.0 * u,
        ]

    return function


def random_boxes(rng: np.random.Generator, count: int) -> list[Interval]:
    lo = rng.uniform(-1.0, 1.0, (count, 2))
    width = rng.uniform(0.0, 0.3, (count, 2)) * (rng.uniform(size=(count, 2)) > 0.1)
    return [Interval(lo[:, j], lo[:, j] + width[:, j]) for j in range(2)]


@pytest.mark.parametrize("seed", range(3))
def test_a_function_of_every_operation_is_bit_identical_to_the_numpy_layer(
    layer: Callable[[str], None], seed: int
) -> None:
    """Random boxes (thin ones, boxes across the branch cut of ``arctan2`` among them): the
    fused form of a function of every traced and deferred operation equals the numpy layer's
    centred form, end for end; one tape serves generations of other sizes."""
    from preloadcli.core.enclosure import centred_form, fused_centred_form, trace_centred

    rng = np.random.default_rng(seed)
    interpreter = compiled_intervals.load_tape()
    traced = None
    for count in (1, 7, 150):
        data = (rng.uniform(-1.0, 1.0, count), rng.uniform(-4.0, 4.0, (count, 2)))
        box = random_boxes(rng, count)
        layer("numpy")
        reference = centred_form(every_operation(data), box)
        layer("compiled")
        traced = traced or trace_centred(every_operation, 2, data)
        assert_same_form(reference, fused_centred_form(traced, box, data, interpreter))


def test_a_model_that_reads_a_value_cannot_be_traced() -> None:
    """Reading an interval's ends, its truth value or a numpy array of it raises TraceError."""
    from preloadcli.core.enclosure import trace_centred
    from preloadcli.core.tape import TraceError

    readers: list[Callable[[Any], Any]] = [
        lambda x: x.value.lo if hasattr(x, "value") else x.lo,
        lambda x: bool(x > 0) if not hasattr(x, "value") else bool(x.value),
        lambda x: np.asarray(getattr(x, "value", x)),
        lambda x: getattr(x, "value", x).mid,
    ]
    for read in readers:

        def make(data: Any, read: Callable[[Any], Any] = read) -> Callable[..., Any]:
            return lambda xp, u: (read(u), u * 2.0)[1]

        with pytest.raises((TraceError, TypeError)):
            trace_centred(make, 1, ())


def test_a_model_that_cannot_be_traced_falls_back_with_its_reason(
    layer: Callable[[str], None], monkeypatch: pytest.MonkeyPatch
) -> None:
    """Box quantities that read a parameter's ends: the enclosure falls back to the interval
    layer (the same form as the numpy layer's) and the reason is in the problem's cache."""
    spec = SPECS / "wei-simaan-2010-path.yaml"
    problem, boxes, assembly, design = captured_generations(spec)[0]
    original = box_quantities.quantities

    def reading(xp: Any, *args: Any, **kwargs: Any) -> Any:
        parameter = args[5][0]
        _ = getattr(parameter, "value", parameter).lo  # a concrete value: not traceable
        return original(xp, *args, **kwargs)

    monkeypatch.setattr(box_quantities, "quantities", reading)
    fresh = dataclasses.replace(problem, cache={})
    (reference, _), (fused, _), reason = both_forms(layer, fresh, boxes, assembly, design)
    assert_same_form(reference, fused)
    assert reason is not None and "TraceError" in reason


def test_an_unknown_fused_setting_is_refused(monkeypatch: pytest.MonkeyPatch) -> None:
    """``PRELOADCLI_FUSED`` other than auto, always or never: a usage error before a command."""
    from preloadcli.analysis.environment import check_environment
    from preloadcli.errors import UsageError

    for value in ("auto", "ALWAYS", " never ", ""):
        monkeypatch.setenv(compiled_intervals.FUSED_VARIABLE, value)
        check_environment()
    monkeypatch.setenv(compiled_intervals.FUSED_VARIABLE, "sometimes")
    with pytest.raises(UsageError, match="PRELOADCLI_FUSED"):
        check_environment()
