"""The compiled check kernel (numba, issue 16) equals the numpy kernel bit for bit.

Both evaluate the architectures' one definition of their legs; these tests compare every field
of their results, for every architecture and spring location, workspaces and paths, every kind
of wrench set, cases, strokes and the first invalid poses. Where the C library's ``sin`` and
``cos`` (which the compiled kernel calls) are not numpy's (``library_matches``), they compare
to 1e-12 relative instead (issue 24: "identical reports with and without [fast]"). Skipped
where numba is not installed (it is in the ``test`` extra, so the default test run compiles
and compares).
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest

from preloadcli.core import compiled, compiled_intervals, compiled_kernel
from preloadcli.core.architectures.prr import symmetric_robot
from preloadcli.core.kernel import check_kernel
from preloadcli.core.reductions import KernelResult
from preloadcli.core.robot import Robot, kinematics
from preloadcli.core.wrench import WrenchSet
from tests.conftest import (
    CORE_ARCHITECTURES,
    PAPER_ROBOT,
    SPRING_PLACES,
    circle_poses,
    random_general_robot,
)

pytest.importorskip("numba")

THRESHOLD = 1.0 + 1e-9
RELATIVE = 1e-12
#: Whether the compiled kernel's sin and cos are numpy's here: then every number is the same.
BIT_FOR_BIT = compiled_intervals.transcendentals_are_numpys("sin", "cos")


def _same(numba_value: object, numpy_value: object) -> None:
    """Equal bit for bit (:data:`BIT_FOR_BIT`; else to 1e-12 relative of the array's largest
    magnitude), NaN where NaN."""
    if numpy_value is None or numba_value is None:
        assert numba_value is None and numpy_value is None
        return
    a = np.asarray(numba_value, dtype=np.float64)
    b = np.asarray(numpy_value, dtype=np.float64)
    assert a.shape == b.shape
    if BIT_FOR_BIT:  # the same doubles (signed zeros too); NaN where NaN, of either sign
        nan = np.isnan(b)
        assert np.array_equal(np.isnan(a), nan)
        differ = np.count_nonzero(a[~nan].view(np.int64) != b[~nan].view(np.int64))
        assert differ == 0, f"{differ} of {a.size} numbers differ"
        return
    finite = np.isfinite(b)
    assert np.array_equal(np.isfinite(a), finite)
    assert np.array_equal(a[~finite], b[~finite], equal_nan=True)
    scale = float(np.max(np.abs(b[finite]))) if finite.any() else 1.0
    np.testing.assert_allclose(a[finite], b[finite], rtol=RELATIVE, atol=RELATIVE * scale)


def _same_results(fast: KernelResult, reference: KernelResult) -> None:
    _same(fast.worst_force, reference.worst_force)
    _same(fast.case_forces, reference.case_forces)
    _same(fast.det, reference.det)
    _same(fast.set_scale, reference.set_scale)
    assert len(fast.case_scales) == len(reference.case_scales)
    for mine, theirs in zip(fast.case_scales, reference.case_scales, strict=True):
        _same(mine, theirs)
    _same(fast.spring_torque_min, reference.spring_torque_min)
    _same(fast.spring_torque_max, reference.spring_torque_max)
    assert fast.first_unreachable == reference.first_unreachable
    assert fast.first_out_of_stroke == reference.first_out_of_stroke
    assert fast.first_singular == reference.first_singular
    _same(fast.first_singular_condition, reference.first_singular_condition)


def _both(*args: object, **options: object) -> tuple[KernelResult, KernelResult]:
    fast = check_kernel(*args, **options, backend="numba")  # type: ignore[arg-type]
    reference = check_kernel(*args, **options, backend="numpy")  # type: ignore[arg-type]
    return fast, reference


def _both_in_a_ball(
    robot: Robot,
    poses: np.ndarray,
    preloads: np.ndarray,
    *,
    home_pose: np.ndarray | None = None,
    stiffness: np.ndarray | None = None,
    **options: object,
) -> tuple[KernelResult, KernelResult]:
    """:func:`_both` under the unit norm ball and no cases, springs of unit stiffness (or
    ``stiffness``) at home at ``home_pose`` (default: the first pose), their angles the first
    pose's."""
    home = kinematics(robot, poses[:1]).psi[0]
    return _both(
        robot,
        poses,
        poses[0] if home_pose is None else home_pose,
        home,
        np.ones(3) if stiffness is None else stiffness,
        preloads,
        WrenchSet.norm_ball(1.0),
        np.zeros((0, 3)),
        **options,
    )


#: The places the compiled kernel compiles: 3 DOF, a spring per leg (the others run numpy's).
COMPILED_PLACES = [
    (name, location)
    for name, location in SPRING_PLACES
    if CORE_ARCHITECTURES[name].dof == 3 and location not in CORE_ARCHITECTURES[name].spring_maps
]


@pytest.mark.parametrize(
    ("architecture", "location"),
    [place for place in SPRING_PLACES if place not in COMPILED_PLACES],
)
def test_the_compiled_kernel_declines_what_it_does_not_compile(
    architecture: str, location: str
) -> None:
    """A robot the compiled body is not written for (2 DOF, or springs shared between legs)
    runs numpy's kernel under "auto" and is refused, with a reason, when numba is asked for."""
    rng = np.random.default_rng(7)
    robot, poses = random_general_robot(rng, architecture, 50, location)
    home = kinematics(robot, poses[:1]).psi[0]
    args = (
        robot,
        poses,
        poses[0],
        home,
        rng.uniform(0.2, 3.0, robot.spring_count),
        rng.uniform(-1.0, 2.0, robot.spring_count),
        WrenchSet.norm_ball(1.0, dimension=robot.dof),
        np.zeros((0, robot.dof)),
    )
    with pytest.raises(ValueError, match="compiled kernel runs 3-DOF robots with a spring per"):
        check_kernel(*args, threshold=THRESHOLD, ordered=False, backend="numba")
    auto = check_kernel(*args, threshold=THRESHOLD, ordered=False, backend="auto", chunk=8)
    reference = check_kernel(*args, threshold=THRESHOLD, ordered=False, backend="numpy")
    np.testing.assert_array_equal(auto.worst_force, reference.worst_force)


@pytest.mark.parametrize(("architecture", "location"), COMPILED_PLACES)
@pytest.mark.parametrize("ordered", [False, True])
def test_compiled_kernel_equals_numpy_for_every_architecture(
    architecture: str, location: str, ordered: bool
) -> None:
    rng = np.random.default_rng(7)
    robot, poses = random_general_robot(rng, architecture, 400, location)
    if ordered:  # a path: continuous-ish, rotating, so that angles unwrap across chunks
        poses = poses[np.argsort(poses[:, 0])]
    home = kinematics(robot, poses[:1]).psi[0]
    ball = WrenchSet.norm_ball(rng.uniform(0.1, 3.0), offset=rng.normal(size=3) * 0.2)
    fast, reference = _both(
        robot,
        poses,
        poses[0],
        home,
        rng.uniform(0.2, 3.0, 3),
        rng.uniform(-1.0, 2.0, 3),
        ball,
        rng.normal(size=(2, 3)),
        threshold=THRESHOLD,
        ordered=ordered,
        chunk=48,
    )
    _same_results(fast, reference)
    assert np.all(np.isfinite(fast.worst_force))


@pytest.mark.parametrize(
    "wrench_set",
    [
        WrenchSet.norm_ball(1.7),
        WrenchSet("force_moment", np.array([2.0, 0.5]), np.array([0.3, -0.2, 0.05])),
        WrenchSet("box", np.array([1.0, 2.0, 0.3])),
        WrenchSet("ellipsoid", np.array([1.5, 0.5, 0.4]), np.array([0.0, 0.1, 0.0])),
    ],
    ids=lambda w: w.kind,
)
def test_compiled_kernel_equals_numpy_for_every_wrench_set(wrench_set: WrenchSet) -> None:
    poses = circle_poses(0.012, 300)
    poses[:, 2] = np.linspace(-0.1, 0.1, 300)
    home = kinematics(PAPER_ROBOT, poses[:1]).psi[0]
    preloads = np.array([0.6048, 0.8102, 0.9913])  # Table 2 [N m]
    cases = np.array([[0.0, 0.0, 1.73], [1.0, -1.0, 0.0], [0.0, 0.0, 0.0]])
    fast, reference = _both(
        PAPER_ROBOT,
        poses,
        poses[0],
        home,
        np.ones(3),
        preloads,
        wrench_set,
        cases,
        threshold=THRESHOLD,
        ordered=False,
        chunk=64,
    )
    _same_results(fast, reference)
    assert fast.case_scales[2] == math.inf  # no growth under the zero wrench


def test_compiled_kernel_reports_the_same_first_invalid_poses() -> None:
    """Out of stroke in several legs and chunks, unreachable and singular poses, a negative
    set bound: the first of each as the numpy kernel's chunks find them."""
    rng = np.random.default_rng(3)
    poses = np.column_stack([rng.uniform(-0.03, 0.03, (500, 2)), rng.uniform(-0.2, 0.2, 500)])
    poses[:3] = [[0.0, 0.0, 0.0], [0.005, 0.0, 0.0], [0.001, 0.001, 0.0]]
    home = kinematics(PAPER_ROBOT, poses[:1]).psi[0]
    for chunk in (8, 64, 4096):
        fast, reference = _both(
            PAPER_ROBOT,
            poses,
            poses[0],
            home,
            np.ones(3),
            np.array([-3.0, 0.5, 0.2]),
            WrenchSet.norm_ball(1.0),
            np.array([[0.0, 0.0, 1.0]]),
            threshold=THRESHOLD,
            ordered=False,
            strokes=((-0.0459, 0.1), (-0.05, 0.02), None),
            condition_limit=50.0,
            chunk=chunk,
        )
        _same_results(fast, reference)
        assert reference.first_unreachable >= 0
        assert reference.first_out_of_stroke[0] >= 0
        assert reference.first_singular >= 0
    reachable = circle_poses(0.01, 50)
    fast, reference = _both(
        PAPER_ROBOT,
        reachable,
        reachable[0],
        home,
        np.ones(3),
        np.array([-3.0, 0.5, 0.2]),
        WrenchSet.norm_ball(1.0),
        np.array([[0.0, 0.0, 1.0]]),
        threshold=THRESHOLD,
        ordered=False,
        chunk=8,
    )
    _same_results(fast, reference)
    assert reference.set_scale is None and reference.case_scales == [None]


def test_a_path_through_unreachable_poses_is_unwrapped_as_numpy_does() -> None:
    """Poses out of reach in the middle of a path: ``np.unwrap`` makes every later spring angle
    NaN (a NaN step's correction is NaN), in that chunk and the ones after it; so must the
    compiled kernel's unwrapping (a ``>= pi`` test is false for NaN and carried on)."""
    poses = circle_poses(0.012, 300)
    poses[100:110, 0] = 10.0  # far out of every leg's reach
    for chunk in (7, 48, 4096):
        fast, reference = _both_in_a_ball(
            PAPER_ROBOT,
            poses,
            np.array([0.6048, 0.8102, 0.9913]),
            threshold=THRESHOLD,
            ordered=True,
            chunk=chunk,
        )
        _same_results(fast, reference)
        assert reference.first_unreachable == 100
        assert reference.worst_force is not None
        assert np.isnan(reference.worst_force[150]).all()  # after the gap: NaN in numpy too


def test_a_condition_limit_whose_square_overflows_still_finds_a_singular_pose() -> None:
    """A pose where det J is 0 (of a symmetric 3-PRR; its condition number inf there) and a
    limit above 1.3e154, whose square is inf: the compiled kernel's test of the squared
    condition number must still call the pose singular, as numpy's ``inf <= limit`` does."""
    robot = symmetric_robot(base_radius=0.1, platform_radius=0.03, leg_length=0.05)
    poses = np.array(
        [[0.0, 0.0, 0.0], [0.008495100294463277, 0.019219587004826896, -0.7953576375829734]]
    )
    for limit in (1e200, np.inf, 50.0):
        fast, reference = _both_in_a_ball(
            robot,
            poses,
            np.array([0.6, 0.8, 0.99]),
            threshold=THRESHOLD,
            ordered=False,
            condition_limit=limit,
        )
        _same_results(fast, reference)
        assert reference.det is not None
        if reference.det[1] == 0.0 and np.isfinite(limit):
            assert reference.first_singular == 1


def test_a_zero_spring_torque_has_one_sign_with_either_kernel() -> None:
    """Springs of no stiffness and preload -0.0: the torques are +0.0 and -0.0 across the poses,
    and which a minimum keeps is its reduction's order; both kernels report +0.0."""
    poses = circle_poses(0.012, 64)
    poses[:, 2] = np.linspace(-0.1, 0.1, 64)
    fast, reference = _both_in_a_ball(
        PAPER_ROBOT,
        poses,
        np.array([-0.0, -0.0, -0.0]),
        home_pose=np.zeros(3),
        stiffness=np.zeros(3),
        threshold=1.0,
        ordered=False,
    )
    _same_results(fast, reference)
    for torques in (reference.spring_torque_min, reference.spring_torque_max):
        assert not np.signbit(torques).any()


def test_compiled_kernel_works_for_a_working_mode_and_a_workspace_of_threads() -> None:
    """Other working modes, a single orientation (the numpy kernel's threads and scalar theta)
    and a size that is no multiple of the chunk or of the compiled calls."""
    robot = symmetric_robot(0.1, 0.03, 0.05, working_mode=(-1, 1, -1))
    poses = np.column_stack([np.random.default_rng(1).uniform(-0.004, 0.004, (5003, 2)),
                             np.full(5003, 0.02)])  # fmt: skip
    home = kinematics(robot, poses[:1]).psi[0]
    calls: list[tuple[int, int]] = []
    arguments = (robot, poses, poses[0], home, np.ones(3), np.ones(3), WrenchSet.norm_ball(1.0))
    options = {"threshold": THRESHOLD, "ordered": False, "chunk": 16}
    fast = check_kernel(
        *arguments,
        np.zeros((0, 3)),
        **options,  # type: ignore[arg-type]
        backend="numba",
        progress=lambda done, total: calls.append((done, total)),
    )
    reference = check_kernel(
        *arguments,
        np.zeros((0, 3)),
        **options,  # type: ignore[arg-type]
        threads=2,
        backend="numpy",
    )
    _same_results(fast, reference)
    assert calls[-1] == (5003, 5003)
    assert [done for done, _ in calls] == sorted(done for done, _ in calls)


def test_the_compiled_arctan2_is_within_one_ulp_of_numpy() -> None:
    rng = np.random.default_rng(0)
    y = rng.normal(size=20_000) * 10.0 ** rng.uniform(-6, 6, 20_000)
    x = rng.normal(size=20_000) * 10.0 ** rng.uniform(-6, 6, 20_000)
    x[:2000] = y[:2000] * rng.uniform(0.5, 2.0, 2000)  # around the reduction's switch
    y[:8] = [0.0, -0.0, 0.0, -0.0, 1.0, -1.0, 2.0, -2.0]
    x[:8] = [0.0, 0.0, -0.0, -0.0, 0.0, -0.0, -2.0, -2.0]
    compiled_atan2 = compiled.namespace().arctan2  # as the kernel compiles it (ARCTAN_MATH)
    values = np.array([compiled_atan2(a, b) for a, b in zip(y, x, strict=True)])
    expected = np.arctan2(y, x)
    assert np.array_equal(np.signbit(values), np.signbit(expected))
    assert np.all(np.abs(values - expected) <= np.spacing(np.abs(expected)))
    # the compiled function is the Python one (the fused multiply-adds apart: within an ulp)
    plain = np.array([compiled.arctan2(a, b) for a, b in zip(y, x, strict=True)])
    assert np.all(np.abs(plain - expected) <= np.spacing(np.abs(expected)))
    assert np.all(np.abs(values - plain) <= np.spacing(np.abs(plain)))
    assert np.mean(values == plain) > 0.5


def test_auto_loads_the_compiled_kernel_only_where_it_pays(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(compiled_kernel, "_LOADED", {})
    assert not compiled_kernel.compiled_pays(PAPER_ROBOT, compiled_kernel.BREAK_EVEN - 1)
    assert compiled_kernel.compiled_pays(PAPER_ROBOT, compiled_kernel.BREAK_EVEN)
    # loaded or not, a small task runs on numpy: a report never depends on the process's past
    monkeypatch.setattr(compiled_kernel, "_LOADED", {("3-PRR", "platform"): object()})
    assert not compiled_kernel.compiled_pays(PAPER_ROBOT, 1)
    monkeypatch.setattr(compiled, "available", lambda: False)
    assert not compiled_kernel.compiled_pays(PAPER_ROBOT, 10**9)


def test_an_unknown_backend_is_refused() -> None:
    poses = circle_poses(0.01, 4)
    with pytest.raises(ValueError, match="backend"):
        check_kernel(
            PAPER_ROBOT,
            poses,
            poses[0],
            np.zeros(3),
            np.ones(3),
            np.ones(3),
            WrenchSet.norm_ball(1.0),
            np.zeros((0, 3)),
            threshold=THRESHOLD,
            ordered=False,
            backend="fortran",  # type: ignore[arg-type]
        )


def test_callees_bound_to_different_legs_are_named_apart() -> None:
    """numba names a compiled function's symbol after its qualified name, argument types and a
    counter of the process, and links a cached caller's callees as weak symbols: two cache
    entries whose ``check_chunk`` is bound to different leg functions must not share a name, or
    a process that loads both runs the first one's legs in the second (numba issue 10486)."""
    names = {}
    for architecture, location in COMPILED_PLACES:
        function = CORE_ARCHITECTURES[architecture].leg_functions[location]
        bindings = {
            "leg": compiled.compile_pure(function),
            "xp": compiled.namespace(),
        }
        copy = compiled._bound_copy(compiled_kernel.check_chunks, bindings, "", frozenset())
        names[architecture, location] = copy.__globals__["check_chunk"].py_func.__qualname__
    assert len(set(names.values())) == len(names), names
    assert all(name.startswith("check_chunk_") for name in names.values())


_LOAD_CHILD = """
import json, sys
import numpy as np
from preloadcli.core.kernel import check_kernel
from preloadcli.core.robot import Robot, kinematics
from preloadcli.core.wrench import WrenchSet
from tests.conftest import random_general_robot

worst = {}
for place in json.loads(sys.argv[1]):
    rng = np.random.default_rng(7)
    robot, poses = random_general_robot(rng, place[0], 100, place[1])
    args = (
        robot, poses, poses[0], kinematics(robot, poses[:1]).psi[0], rng.uniform(0.2, 3.0, 3),
        rng.uniform(-1.0, 2.0, 3), WrenchSet.norm_ball(1.0), np.zeros((0, 3)),
    )
    results = [
        check_kernel(*args, threshold=1.0 + 1e-9, ordered=False, backend=backend, chunk=48)
        for backend in ("numba", "numpy")
    ]
    worst["-".join(place)] = [r.worst_force.tolist() for r in results]
print(json.dumps(worst))
"""


@pytest.mark.slow
def test_kernels_cached_by_two_processes_load_together_in_a_third(tmp_path: Path) -> None:
    """Two fresh processes compile the 3-PRR and the 3-RRR kernel into one on-disk cache (each
    its first compiled function, as two xdist workers do: their callees get the same process
    counters); a third loads both and each still equals numpy's kernel."""
    import json
    import subprocess
    import sys

    places = [("3-PRR", "platform"), ("3-RRR", "platform")]
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    root = Path(__file__).parents[2]

    def run(chosen: list[tuple[str, str]]) -> dict[str, list[list[list[float]]]]:
        done = subprocess.run(
            [sys.executable, "-c", _LOAD_CHILD, json.dumps(chosen)],
            env=env, cwd=root, capture_output=True, text=True, check=True,
        )  # fmt: skip
        return json.loads(done.stdout)

    for place in places:  # each compiled and cached by a process of its own
        run([place])
    for name, (fast, reference) in run(places).items():  # loaded together
        np.testing.assert_allclose(fast, reference, rtol=1e-9, atol=1e-9, err_msg=name)
