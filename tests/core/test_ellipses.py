"""Force ellipses and conditioning (Eqs. 16-18, Fig. 6) against independent computations."""

from __future__ import annotations

import numpy as np
import pytest

from preloadcli.core.ellipses import (
    force_ellipses,
    inverse_condition_number,
    manipulability,
    manipulability_ratio,
    smallest_singular_value,
)
from preloadcli.core.robot import kinematics
from tests.conftest import random_robot_and_poses, spring_joints


def _statics_maps(seed: int, count: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``J^T``, ``J^T J_psi_q^T`` and ``J_psi_q`` at random poses of a random robot."""
    geometry, poses = random_robot_and_poses(np.random.default_rng(seed), count)
    kin = kinematics(geometry.robot, poses)
    j = kin.j
    j_psi_q = spring_joints(kin)
    jt = np.swapaxes(j, -1, -2)
    return jt, jt @ np.swapaxes(j_psi_q, -1, -2), j_psi_q


def _fibonacci_sphere(count: int) -> np.ndarray:
    """``count`` nearly uniform unit vectors in R^3, shape (count, 3)."""
    k = np.arange(count) + 0.5
    z = 1.0 - 2.0 * k / count
    azimuth = np.pi * (1.0 + 5**0.5) * k
    radius = np.sqrt(1.0 - z**2)
    return np.column_stack([radius * np.cos(azimuth), radius * np.sin(azimuth), z])


@pytest.mark.parametrize("which", [0, 1], ids=["J^T", "J^T J_psi_q^T"])
def test_planar_ellipse_equals_eigen_decomposition_of_the_quadratic_form(which: int) -> None:
    """Semi-axes^2 are the eigenvalues of F F^T and the axes its eigenvectors (a second method)."""
    maps = _statics_maps(3, 40)[which]
    ellipses = force_ellipses(maps)
    force_rows = maps[:, :2, :]
    eigenvalues, eigenvectors = np.linalg.eigh(force_rows @ np.swapaxes(force_rows, -1, -2))
    np.testing.assert_allclose(ellipses.planar_semi_axes[:, ::-1] ** 2, eigenvalues, rtol=1e-10)
    for k, column in ((0, 1), (1, 0)):  # eigh is ascending: major axis is the last eigenvector
        direction = np.stack(
            [np.cos(ellipses.planar_angles[:, k]), np.sin(ellipses.planar_angles[:, k])], axis=-1
        )
        alignment = np.abs(np.einsum("ni,ni->n", direction, eigenvectors[:, :, column]))
        np.testing.assert_allclose(alignment, 1.0, atol=1e-9)
    assert np.all(ellipses.planar_angles >= -np.pi / 2) and np.all(
        ellipses.planar_angles < np.pi / 2
    )


def test_planar_ellipse_against_sampled_unit_inputs() -> None:
    """The image of sampled unit inputs, projected on (fx, fy), spans the predicted ellipse.

    40 000 inputs on the unit sphere are at most ~0.02 rad from any direction, so the largest
    image norm and the support width are within a relative (0.02)^2 / 2 = 2e-4 of the exact
    semi-axes from below; the tolerance 1e-3 covers it. The major axis angle from the farthest
    sample is within ~0.02 rad / (1 - (b/a)^2) (checked only where the ellipse is elongated).
    """
    maps = _statics_maps(11, 8)[1]
    ellipses = force_ellipses(maps)
    inputs = _fibonacci_sphere(40_000)
    directions = np.linspace(0.0, np.pi, 721)
    unit = np.column_stack([np.cos(directions), np.sin(directions)])
    for n in range(maps.shape[0]):
        points = inputs @ maps[n, :2, :].T  # (samples, 2) forces of unit inputs
        norms = np.linalg.norm(points, axis=-1)
        major, minor = ellipses.planar_semi_axes[n]
        assert norms.max() <= major * (1 + 1e-12)
        assert norms.max() >= major * (1 - 1e-3)
        support = np.max(points @ unit.T, axis=0)  # half-width of the image along each direction
        assert support.min() <= minor * (1 + 1e-3)
        assert support.min() >= minor * (1 - 1e-3)
        if minor < 0.8 * major:
            far = points[np.argmax(norms)]
            angle = np.arctan2(far[1], far[0])
            difference = np.angle(np.exp(2j * (angle - ellipses.planar_angles[n, 0]))) / 2
            assert abs(difference) < 0.1


def test_wrench_ellipsoid_axes_map_unit_inputs_to_semi_axes() -> None:
    """A^T u_k / sigma_k is a unit input that A maps to sigma_k u_k (the ellipsoid's axes)."""
    maps = _statics_maps(5, 30)[0]
    ellipses = force_ellipses(maps)
    for k in range(3):
        axis = ellipses.axes[:, :, k]
        sigma = ellipses.singular_values[:, k]
        inputs = np.einsum("nji,nj->ni", maps, axis) / sigma[:, None]
        np.testing.assert_allclose(np.linalg.norm(inputs, axis=-1), 1.0, rtol=1e-10)
        np.testing.assert_allclose(
            np.einsum("nij,nj->ni", maps, inputs), sigma[:, None] * axis, atol=1e-10 * sigma.max()
        )


def test_manipulability_ratio_is_the_spring_jacobian_determinant() -> None:
    """det(J^T J_psi_q^T) / det(J^T) = det(J_psi_q): Fig. 6(a) is |det J_psi_q| (SI)."""
    jt, spring_map, j_psi_q = _statics_maps(7, 50)
    np.testing.assert_allclose(
        manipulability_ratio(spring_map, jt), np.abs(np.linalg.det(j_psi_q)), rtol=1e-9
    )
    np.testing.assert_allclose(manipulability(jt), np.abs(np.linalg.det(jt)), rtol=1e-9)


def test_conditioning_of_matrices_with_known_singular_values(rng: np.random.Generator) -> None:
    """U diag(s) V^T has inverse condition s_min / s_max, manipulability prod(s)."""
    sigma = np.array([[5.0, 2.0, 0.5], [1.0, 1.0, 1.0], [3.0, 1e-3, 0.0]])
    u, _ = np.linalg.qr(rng.normal(size=(3, 3, 3)))
    v, _ = np.linalg.qr(rng.normal(size=(3, 3, 3)))
    matrices = u @ (sigma[:, :, None] * np.swapaxes(v, -1, -2))
    np.testing.assert_allclose(inverse_condition_number(matrices), [0.1, 1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(manipulability(matrices), [5.0, 1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(smallest_singular_value(matrices), [0.5, 1.0, 0.0], atol=1e-12)
    assert inverse_condition_number(np.zeros((1, 3, 3)))[0] == 0.0
