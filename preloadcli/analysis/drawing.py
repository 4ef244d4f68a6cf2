"""What a figure of the robot shows, computed here so that the plots draw without kinematics."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from preloadcli.analysis.model import robot_of, strokes_of
from preloadcli.core.robot import FloatArray, kinematics
from preloadcli.spec import Spec


@dataclass(frozen=True)
class RobotDrawing:
    """The robot at one pose, as points in the base frame [m].

    Attributes
    ----------
    architecture : str
        Its name (a key of :data:`preloadcli.core.architectures.ARCHITECTURES`).
    legs : tuple of ndarray, each shape (P, 2)
        Each leg's links as a polyline from the base to the platform joint.
    actuators : ndarray, shape (3, 2)
        Where each leg's actuated joint is drawn (the slider, the motor, the middle of the
        prismatic leg).
    actuator_name : str
        What the legend calls it.
    platform : ndarray, shape (3, 2)
        The platform joints.
    rails : ndarray, shape (3, 2, 2) or None
        Each actuator's guide as a segment (a 3-PRR's slider rails), if it has one.
    base_outline : ndarray, shape (K, 2)
        A closed outline of the base (the paper's triangle for its robot, else the polygon of
        the legs' base points).
    size : float
        A length that sizes the robot [m].
    springs : ndarray, shape (3, 2)
        Where each spring (or flexure) is: the passive joint of ``springs.location``.
    spring_location : str
        ``"platform"``, ``"elbow"`` or ``"base"``.
    """

    architecture: str
    legs: tuple[FloatArray, ...]
    actuators: FloatArray
    actuator_name: str
    platform: FloatArray
    rails: FloatArray | None
    base_outline: FloatArray
    size: float
    springs: FloatArray
    spring_location: str


def robot_drawing(spec: Spec, pose: FloatArray) -> RobotDrawing:
    """The robot of ``spec`` at ``pose`` [m, m, rad] (``[x, y]`` [m] without orientation) for
    drawing."""
    robot = robot_of(spec)
    pose = np.asarray(pose, dtype=np.float64).reshape(1, robot.dof)
    kin = kinematics(robot, pose)
    joints = kin.joints[0]
    legs = tuple(
        robot.architecture.leg_points(joints[i : i + 1, 0], joints[i : i + 1, 1], leg)[0]
        for i, leg in enumerate(robot.legs)
    )
    architecture = robot.architecture
    name = architecture.name
    bases = np.array([[float(leg.base_x), float(leg.base_y)] for leg in robot.legs])
    actuators = np.array([architecture.actuator_point(points) for points in legs])
    strokes = strokes_of(spec)
    segments = [
        architecture.rail(leg, strokes[i], float(kin.q[0, i])) for i, leg in enumerate(robot.legs)
    ]
    rails = None if any(segment is None for segment in segments) else np.array(segments)
    outline = bases
    if architecture.shorthand is not None and spec.robot.legs is None:  # its base's outline
        outline = architecture.shorthand.base_outline(dict(spec.robot))
    location = spec.springs.location
    # each leg's polyline runs base -> (elbow ->) platform joint
    spring_point = {"platform": -1, "elbow": 1, "base": 0, "distal": -1}[location]
    # one spring per leg, or fewer between the legs (a spring between two legs' last links: at
    # the end effector, where its legs meet)
    springs = np.array([points[spring_point] for points in legs])[: robot.spring_count]
    return RobotDrawing(
        architecture=name,
        legs=legs,
        actuators=actuators,
        actuator_name=robot.architecture.actuator_name,
        platform=joints,
        rails=rails,
        base_outline=outline,
        size=robot.size(),
        springs=springs,
        spring_location=location,
    )
