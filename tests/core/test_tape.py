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

from preloadcli.core import box_quantities
from preloadcli.core import intervals as iv
from preloadcli.core.boxes import Boxes
from preloadcli.core.enclosure import CentredForm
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


@pytest.fixture
def layer(monkeypatch: pytest.MonkeyPatch) -> Iterator[Callable[[str], None]]:
    """Switch the interval layer (the fused tapes from the first box with ``compiled``)."""
    monkeypatch.setenv(box_quantities.FUSED_VARIABLE, "always")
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
    fused = box_quantities._enclose(problem, boxes, assembly, design)
    if problem.tolerances.count or problem.motion is not None:
        return reference, fused, "tolerances or motion: not traced"
    rows = problem.pieces[boxes.group].table[boxes.piece]
    key = box_quantities.fused_key(
        boxes.group, design, boxes.lo.shape[1], (rows, boxes.near, assembly)
    )
    if problem.cache["tapes"][key] is None:
        return reference, fused, problem.cache["tape reasons"][key]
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
