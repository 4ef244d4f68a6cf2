"""A straightforward per-pose reference implementation, written for clarity, not speed.

One pose at a time, with plain 3 x 3 numpy linear algebra: the inverse kinematics and
Jacobians of design/conventions.md, the closed-form worst case of the check, and the paper's
per-pose stationary points (np.roots of the secular polynomial). The benchmark compares the
package's batched code with this, in the same run.
"""

from __future__ import annotations

import numpy as np


def robot_frames(base_radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Side midpoints and slider directions of the three legs."""
    vertices = [
        base_radius * np.array([np.cos(np.radians(90 + 120 * k)), np.sin(np.radians(90 + 120 * k))])
        for k in range(3)
    ]
    centres, directions = [], []
    for i in range(3):
        start, end = vertices[i], vertices[(i + 1) % 3]
        centres.append((start + end) / 2)
        directions.append((end - start) / np.linalg.norm(end - start))
    return np.array(centres), np.array(directions)


def pose_model(
    pose: np.ndarray, base_radius: float, platform_radius: float, leg: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Spring angles, J and J_psi_q at one pose (working mode -1 for every leg)."""
    centres, directions = robot_frames(base_radius)
    x, y, theta = pose
    psi = np.zeros(3)
    j = np.zeros((3, 3))
    g = np.zeros((3, 3))
    direct = np.zeros(3)
    for i in range(3):
        alpha = np.radians([150.0, 270.0, 30.0][i])
        pm = platform_radius * np.array([np.cos(theta + alpha), np.sin(theta + alpha)])
        d = np.array([x, y]) + pm - centres[i]
        u = directions[i]
        n = np.array([-u[1], u[0]])
        q = d @ u - np.sqrt(leg**2 - (d @ n) ** 2)
        e = (q * u - d) / leg
        psi[i] = np.arctan2(e[1], e[0]) - np.radians(120.0 * i) - theta
        j[i] = np.array([e[0], e[1], pm[0] * e[1] - pm[1] * e[0]]) / (e @ u)
        ne = np.array([-e[1], e[0]])
        g[i] = np.array([ne[0], ne[1], ne @ np.array([-pm[1], pm[0]]) + leg]) / leg
        direct[i] = ne @ u / leg
    j_psi_q = np.diag(direct) - g @ np.linalg.inv(j)
    return psi, j, j_psi_q


def check_poses(
    poses: np.ndarray,
    geometry: tuple[float, float, float],
    psi_home: np.ndarray,
    stiffness: np.ndarray,
    preloads: np.ndarray,
    bound: float,
) -> np.ndarray:
    """Worst-case actuator forces over the ball ``||w|| <= bound`` at every pose, (N, 3)."""
    forces = np.zeros((len(poses), 3))
    for index, pose in enumerate(poses):  # the per-pose loop this file exists to show
        psi, j, j_psi_q = pose_model(pose, *geometry)
        relative = np.angle(np.exp(1j * (psi - psi_home)))
        tau_s = preloads - stiffness * relative
        rows = np.linalg.inv(j).T
        forces[index] = -(j_psi_q.T @ tau_s) - bound * np.linalg.norm(rows, axis=1)
    return forces


def paper_requirements(
    poses: np.ndarray,
    geometry: tuple[float, float, float],
    stiffness: np.ndarray,
    epsilon: float,
    bound: float,
) -> np.ndarray:
    """The paper's per-pose requirement dzeta (the stationary point of largest total), (N, 3)."""
    m = bound**2
    out = np.zeros((len(poses), 3))
    for index, pose in enumerate(poses):
        _, j, j_psi_q = pose_model(pose, *geometry)
        jpsi_inv_t = np.linalg.inv(j_psi_q.T)
        a = jpsi_inv_t @ np.full(3, epsilon) / stiffness
        b = -(jpsi_inv_t @ np.linalg.inv(j.T)) / stiffness[:, None]
        h_mat = b.T @ np.diag(stiffness) @ b
        grad = b.T @ (stiffness * a)
        h, v = np.linalg.eigh(h_mat)
        c = v.T @ grad
        squares = [np.poly1d([1.0, 2 * h[k], h[k] ** 2]) for k in range(3)]  # (mu + h_k)^2
        total = -m * squares[0] * squares[1] * squares[2]  # the secular equation times them
        for k in range(3):
            others = squares[(k + 1) % 3] * squares[(k + 2) % 3]
            total = total + c[k] ** 2 * others
        best, best_total = None, -np.inf
        for mu in np.roots(total.coeffs):
            if abs(mu.imag) > 1e-6 * (1 + abs(mu)):
                continue
            w = -v @ (c / (h + mu.real))
            dzeta = a + b @ w
            if dzeta.sum() > best_total:
                best, best_total = dzeta, dzeta.sum()
        out[index] = best if best is not None else np.nan
    return out


def mesh_grid_poses(radius: float, resolution: float, theta: float = 0.0) -> np.ndarray:
    """The poses of a disk's grid as ``workspace_grid`` made them before issue 16: the whole
    mesh of the bounding box, masked, then the poses (N, 3) (the memory baseline)."""
    n = int(np.floor(radius / resolution * (1.0 + 1e-12)))
    offsets = np.arange(-n, n + 1) * resolution
    dx, dy = (a.ravel() for a in np.meshgrid(offsets, offsets))
    keep = np.hypot(dx, dy) <= radius * (1.0 + 1e-12)
    xy = np.column_stack((dx[keep], dy[keep]))
    poses = np.empty((xy.shape[0], 3))
    poses[:, :2] = np.tile(xy, (1, 1))
    poses[:, 2] = np.repeat(np.array([theta]), xy.shape[0])
    return poses
