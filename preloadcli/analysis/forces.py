"""Per-pose actuator forces and spring torques of a checked design along a path
(the command line's ``check --forces``).

The check itself keeps only the per-pose actuator forces (the fused kernel folds the spring
torques into their range); the torques along the path are recomputed here from the spring
angles by inverse kinematics, a chunk of poses at a time, in bounded memory.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from preloadcli.analysis.model import robot_of
from preloadcli.analysis.verification import CheckResult
from preloadcli.core.robot import FloatArray, kinematics, wrap_angle
from preloadcli.core.statics import spring_torques
from preloadcli.errors import SpecError
from preloadcli.vocabulary import TaskKind

__all__ = ["CHUNK_POSES", "PathForces", "path_forces"]

CHUNK_POSES = 100_000
"""Poses whose kinematics are evaluated at a time."""


@dataclass(frozen=True)
class PathForces:
    """A design's forces and spring torques at every pose of a path.

    Attributes
    ----------
    poses : ndarray, shape (N, 3)
        The path's poses [m, m, rad], in order.
    forces : ndarray, shape (N, 3)
        Per pose and actuator, the effort under the worst admissible wrench [effort_unit].
    case_wrenches : ndarray, shape (C, 3)
        The wrenches of ``wrench.cases`` [N, N, N m].
    case_forces : ndarray, shape (C, N, 3)
        Per case, pose and actuator, the effort under that wrench [effort_unit].
    spring_torques : ndarray, shape (N, 3)
        Per pose and spring, its torque [N m] (Eq. 21): the preload at the home pose less
        ``K_S`` times the spring's turn from there.
    effort_unit : str
        ``"N"`` (prismatic actuators) or ``"N m"`` (revolute ones).
    """

    poses: FloatArray
    forces: FloatArray
    case_wrenches: FloatArray
    case_forces: FloatArray
    spring_torques: FloatArray
    effort_unit: str


def path_forces(result: CheckResult) -> PathForces:
    """The forces and spring torques of a checked design at every pose of its path.

    Parameters
    ----------
    result : CheckResult
        A check of a path task.

    Returns
    -------
    PathForces
        The forces as the check found them; the spring torques with the spring angles taken
        as the check takes them along a path: the first pose's turn from the home pose within
        pi, then continuous along the path (Eq. 21).

    Raises
    ------
    SpecError
        The task is a workspace (its per-pose margins are the check report's margin map).
    """
    if result.task_kind != TaskKind.path:
        raise SpecError(
            "per-pose forces are computed for a path; a workspace's margins at every grid "
            "pose are its margin map"
        )
    spec = result.spec
    robot = robot_of(spec)
    evaluation = result.evaluation
    poses = evaluation.poses
    torques = np.empty((poses.shape[0], np.size(result.stiffness)))  # one column per spring
    previous: FloatArray | None = None
    for start in range(0, poses.shape[0], CHUNK_POSES):
        chunk = poses[start : start + CHUNK_POSES]
        turn = kinematics(robot, chunk).psi - result.psi_home
        first = wrap_angle(turn[:1]) if previous is None else previous
        turn = np.unwrap(np.vstack([first, turn]), axis=0)[1:]
        previous = turn[-1:]
        torques[start : start + chunk.shape[0]] = spring_torques(
            result.stiffness, result.preloads, turn + result.psi_home, result.psi_home
        )
    cases = evaluation.cases
    return PathForces(
        poses=np.asarray(poses),
        forces=evaluation.kept_forces,
        case_wrenches=np.array([case.wrench for case in cases]).reshape(-1, poses.shape[1]),
        case_forces=np.array([case.kept_forces for case in cases]).reshape(-1, *poses.shape),
        spring_torques=torques,
        effort_unit=robot.architecture.effort_unit,
    )
