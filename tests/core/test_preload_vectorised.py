"""The vectorised stationary points against the previous implementation and extended precision.

The reference (tests/core/preload_reference.py) is the implementation the vectorised one
replaced: companion matrices of the degree-6 secular polynomial, eigenvalues per pose, Newton
polish. Both are backward stable, so they can agree only as far as each pose's problem is well
conditioned: their stationary points are compared to 1e-10 where ``cond(H) < 1e5`` (``H`` of
Eq. 23 restricted to the wrench), and everywhere against the same formulas evaluated in extended
precision (``numpy.longdouble``, a 64-bit mantissa), which the new code must match at least as
closely as the reference does.
"""

from __future__ import annotations

import numpy as np
import pytest

from preloadcli.core.architecture import Robot
from preloadcli.core.preload import kkt_requirements, stationary_points
from preloadcli.core.robot import kinematics
from tests.conftest import PAPER_ROBOT, random_robot_and_poses, spring_joints
from tests.core.preload_reference import (
    reference_kkt_requirements,
    reference_stationary_points,
)

#: Agreement demanded between the two implementations on well-conditioned poses [-], relative
#: to ``max(1, sqrt(m))`` (the wrenches lie on the sphere of radius sqrt(m)).
AGREEMENT = 1e-10
#: ``cond(H)`` below which both implementations' rounding errors stay under 1e-11 (measured on
#: 20 random robots: at most 2.3e-11 below 1e5, up to 5e-9 between 1e5 and 1e6).
WELL_CONDITIONED = 1e5


def _model(robot: Robot, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    kin = kinematics(robot, poses)
    return kin.j, spring_joints(kin)


def _points(points: object, pose: int) -> np.ndarray:
    """The distinct valid stationary wrenches of one pose, ``(P, 3)``."""
    wrench = points.wrench[pose][points.valid[pose]]  # type: ignore[attr-defined]
    distinct: list[np.ndarray] = []
    for w in wrench:  # at most 12 candidates
        if all(np.linalg.norm(w - other) > 1e-6 for other in distinct):
            distinct.append(w)
    return np.array(distinct).reshape(-1, 3)


def _distance(a: np.ndarray, b: np.ndarray) -> float:
    """Hausdorff distance of two point sets (inf when exactly one is empty)."""
    if len(a) == 0 and len(b) == 0:
        return 0.0
    if len(a) == 0 or len(b) == 0:
        return np.inf
    gaps = np.linalg.norm(a[:, None, :] - b[None, :, :], axis=-1)
    return float(max(gaps.min(axis=1).max(), gaps.min(axis=0).max()))


def _condition(j: np.ndarray, j_psi_q: np.ndarray, stiffness: np.ndarray) -> np.ndarray:
    """``cond(H)`` per pose, ``H = B^T K B`` with ``B = -K^-1 J_psi_q^-T J^-T`` (Eq. 22)."""
    b = -np.linalg.solve(np.swapaxes(j_psi_q, -1, -2), np.linalg.inv(np.swapaxes(j, -1, -2)))
    b = b / stiffness[:, None]
    h = np.linalg.eigvalsh(np.einsum("nki,k,nkj->nij", b, stiffness, b))
    return h[:, 2] / h[:, 0]


def _case(seed: int, hard: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, float]:
    rng = np.random.default_rng(seed)
    geometry, poses = random_robot_and_poses(rng, 200)
    j, j_psi_q = _model(geometry.robot, poses)
    stiffness = rng.uniform(0.2, 3.0, 3)
    bound = float(rng.uniform(0.3, 3.0))
    epsilon = 0.0 if hard else float(rng.uniform(0.1, 2.0))
    return j, j_psi_q, stiffness, epsilon, bound


@pytest.mark.parametrize("hard", [False, True], ids=["epsilon>0", "epsilon=0 hard case"])
@pytest.mark.parametrize("seed", range(6))
def test_stationary_points_equal_the_reference_where_well_conditioned(
    seed: int, hard: bool
) -> None:
    """Random robots and poses: the same stationary points to 1e-10 and the same counts; the
    paper's selected requirement equal to 1e-10 rad wherever the pose is well conditioned."""
    j, j_psi_q, stiffness, epsilon, bound = _case(seed, hard)
    ours = stationary_points(j, j_psi_q, stiffness, epsilon, bound)
    theirs = reference_stationary_points(j, j_psi_q, stiffness, epsilon, bound)
    ours_kkt = kkt_requirements(j, j_psi_q, stiffness, epsilon, bound)
    theirs_kkt = reference_kkt_requirements(j, j_psi_q, stiffness, epsilon, bound)
    conditioned = _condition(j, j_psi_q, stiffness) < WELL_CONDITIONED
    assert np.count_nonzero(conditioned) >= 50  # the comparison covers many poses
    np.testing.assert_array_equal(ours_kkt.stationary_points, theirs_kkt.stationary_points)
    for pose in np.flatnonzero(conditioned):
        gap = _distance(_points(ours, pose), _points(theirs, pose))
        assert gap <= AGREEMENT * max(1.0, bound), (pose, gap)
    np.testing.assert_allclose(
        ours_kkt.dzeta[conditioned], theirs_kkt.dzeta[conditioned], rtol=0, atol=AGREEMENT
    )


@pytest.mark.skipif(
    np.finfo(np.longdouble).eps > 1e-18, reason="numpy.longdouble is not wider than float64 here"
)
@pytest.mark.parametrize("seed", [1, 5, 9, 16])
def test_at_least_as_accurate_as_the_reference_in_extended_precision(seed: int) -> None:
    """Every pose, ill-conditioned ones included (cond(H) up to 1e9 in these robots): the
    stationary points are at least as close to an extended-precision evaluation as the
    reference's are (up to 1e-10), and within 1e-7 of it."""
    for hard in (False, True):
        j, j_psi_q, stiffness, epsilon, bound = _case(seed, hard)
        ours = stationary_points(j, j_psi_q, stiffness, epsilon, bound)
        theirs = reference_stationary_points(j, j_psi_q, stiffness, epsilon, bound)
        wide = stationary_points(
            j.astype(np.longdouble), j_psi_q.astype(np.longdouble), stiffness, epsilon, bound
        )
        assert wide.wrench.dtype == np.longdouble
        for pose in range(len(j)):
            truth = np.asarray(_points(wide, pose), dtype=np.float64)
            our_error = _distance(truth, _points(ours, pose))
            their_error = _distance(truth, _points(theirs, pose))
            assert our_error <= max(their_error, AGREEMENT), (pose, our_error, their_error)
            assert our_error <= 1e-7 * max(1.0, bound)


def _near_degenerate(gap: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """``J = I`` and ``J_psi_q = U diag(s) W^T``: then ``H = W diag(1 / s^2) W^T`` has the
    eigenvalues ``1``, ``1 / (1 + gap)^2`` (a pair ``gap`` apart) and ``1/4``."""
    rng = np.random.default_rng(seed)
    u, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    w, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    j_psi_q = u @ np.diag([1.0, 1.0 + gap, 2.0]) @ w.T
    return np.eye(3)[None], j_psi_q[None]


@pytest.mark.parametrize(
    ("gap", "epsilon"),
    [(1e-3, 0.7), (1e-5, 0.7), (1e-7, 0.7), (1e-12, 0.7), (1e-3, 0.0), (1e-5, 0.0)],
)
def test_near_degenerate_eigenvalues_equal_the_reference(gap: float, epsilon: float) -> None:
    """A pair of eigenvalues of H ``gap`` apart. With epsilon > 0 the points do not depend on
    the pair's eigenvectors; with epsilon = 0 (every point in the hard case) they are those
    eigenvectors, determined to ``1e-16 / gap``, so only gaps down to 1e-5 are compared."""
    for seed in range(5):
        j, j_psi_q = _near_degenerate(gap, seed)
        ours = stationary_points(j, j_psi_q, np.ones(3), epsilon, 1.5)
        theirs = reference_stationary_points(j, j_psi_q, np.ones(3), epsilon, 1.5)
        assert len(_points(ours, 0)) == len(_points(theirs, 0))
        assert _distance(_points(ours, 0), _points(theirs, 0)) <= AGREEMENT * 1.5


def _largest_total_on_the_circle(
    j: np.ndarray, j_psi_q: np.ndarray, epsilon: float, bound: float
) -> float:
    """The largest ``sum_i dzeta_i`` over the stationary points of a pose whose H has a
    repeated eigenvalue with ``c`` orthogonal to its plane, built independently (LAPACK's
    eigh, K = 1): the circle ``w = y_s v_s + r (cos t v_p + sin t v_q)`` (``p, q`` the pair, ``s``
    the single eigenvalue) with ``y_s = -c_s / (h_s - h_p)`` and ``r^2 = m - y_s^2``, sampled
    densely, and the two regular points on the single axis, ``w = +/- sqrt(m) v_s``."""
    b = -np.linalg.solve(j_psi_q[0].T, np.linalg.inv(j[0].T))
    a = np.linalg.solve(j_psi_q[0].T, np.full(3, epsilon))
    h, v = np.linalg.eigh(b.T @ b)
    c = v.T @ (b.T @ a)
    p, q, single = (0, 1, 2) if h[1] - h[0] < h[2] - h[1] else (1, 2, 0)
    assert abs(h[q] - h[p]) <= 1e-12 * h[2]
    assert max(abs(c[p]), abs(c[q])) <= 1e-12 * h[2]
    y = -c[single] / (h[single] - h[p])
    radius = np.sqrt(bound**2 - y**2)
    t = np.linspace(0.0, 2 * np.pi, 200_001)[:, None]
    circle = y * v[:, single] + radius * (np.cos(t) * v[:, p] + np.sin(t) * v[:, q])
    points = np.vstack([circle, bound * v[:, single], -bound * v[:, single]])
    return float(np.max(np.sum(a) + points @ b.sum(axis=0)))


REPEATED = [
    pytest.param("centre", 0.0, id="paper robot at its centre, epsilon=0"),
    pytest.param("centre", 1.0, id="paper robot at its centre, epsilon=1"),
    *[pytest.param(seed, 0.0, id=f"repeated eigenvalue {seed}, epsilon=0") for seed in range(4)],
]


@pytest.mark.parametrize(("case", "epsilon"), REPEATED)
def test_repeated_eigenvalue_takes_the_largest_requirement_on_the_circle(
    case: object, epsilon: float
) -> None:
    """H with a repeated eigenvalue and the hard case there (the centre pose of the paper's
    symmetric robot; ``J = I`` with ``J_psi_q = U diag(1, 1, 2) W^T``): the stationary points
    form a circle. The selected point has the circle's largest total requirement (built
    independently), never less than the reference's rounding-dependent pick, and it is a
    stationary point on the sphere."""
    if case == "centre":
        j, j_psi_q = _model(PAPER_ROBOT, np.zeros((1, 3)))
    else:
        j, j_psi_q = _near_degenerate(0.0, int(case))  # type: ignore[call-overload]
    bound = np.sqrt(3.0)
    ours = kkt_requirements(j, j_psi_q, np.ones(3), epsilon, bound)
    theirs = reference_kkt_requirements(j, j_psi_q, np.ones(3), epsilon, bound)
    total = float(np.sum(ours.dzeta[0]))
    assert total >= float(np.sum(theirs.dzeta[0])) - 1e-12
    largest = _largest_total_on_the_circle(j, j_psi_q, epsilon, bound)
    assert total == pytest.approx(largest, abs=1e-9)
    np.testing.assert_allclose(np.linalg.norm(ours.wrench[0]), bound, rtol=1e-12)
    b = -np.linalg.solve(j_psi_q[0].T, np.linalg.inv(j[0].T))
    a = np.linalg.solve(j_psi_q[0].T, np.full(3, epsilon))
    gradient = b.T @ (a + b @ ours.wrench[0])  # of F (Eq. 23, K = 1)
    tangential = gradient - (gradient @ ours.wrench[0]) * ours.wrench[0] / bound**2
    assert np.linalg.norm(tangential) <= 1e-10 * (1.0 + np.linalg.norm(gradient))
    np.testing.assert_allclose(ours.dzeta[0], a + b @ ours.wrench[0], atol=1e-12)


def test_a_singular_pose_gives_nan_without_spoiling_the_others() -> None:
    """A singular J_psi_q (NaN inverse) in one pose of a chunk: that pose has no stationary
    point, the others are unchanged."""
    j, j_psi_q = _model(PAPER_ROBOT, np.array([[0.01, 0.0, 0.0], [0.0, 0.01, 0.02]]))
    alone = kkt_requirements(j, j_psi_q, np.ones(3), 1.0, np.sqrt(3.0))
    spoiled = j_psi_q.copy()
    spoiled[0] = 0.0
    mixed = kkt_requirements(j, spoiled, np.ones(3), 1.0, np.sqrt(3.0))
    assert np.all(np.isnan(mixed.dzeta[0]))
    np.testing.assert_array_equal(mixed.dzeta[1], alone.dzeta[1])
