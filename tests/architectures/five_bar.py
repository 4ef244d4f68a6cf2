"""The five-bar's test fixtures: random robots and end-effector positions it reaches well."""

from __future__ import annotations

import numpy as np

from preloadcli.core.architecture import Robot
from preloadcli.core.architectures import FIVE_BAR, FiveBarLeg
from preloadcli.core.robot import kinematics


def random_five_bar(
    rng: np.random.Generator, location: str, modes: tuple[int, int], count: int
) -> tuple[Robot, np.ndarray]:
    """A random asymmetric five-bar (working modes given) and ``count`` end-effector positions
    ``(count, 2)`` where both halves reach with margin and ``J`` is well conditioned."""
    while True:
        half = rng.uniform(0.02, 0.1)  # half the distance between the motors
        tilt = rng.uniform(-0.3, 0.3)
        bases = half * np.array([[-np.cos(tilt), -np.sin(tilt)], [np.cos(tilt), np.sin(tilt)]])
        bases = bases + rng.uniform(-0.01, 0.01, 2)
        legs = tuple(
            FiveBarLeg(
                base_x=float(bases[i, 0]),
                base_y=float(bases[i, 1]),
                proximal=float(rng.uniform(1.0, 2.5) * half),
                distal=float(rng.uniform(1.5, 3.0) * half),
                working_mode=modes[i],
            )
            for i in range(2)
        )
        robot = Robot(FIVE_BAR, legs, location)
        reach = min(leg.proximal + leg.distal for leg in legs)
        centre = rng.uniform(0.3, 0.8) * reach
        points = np.column_stack(
            [
                rng.uniform(-0.3, 0.3, 8 * count) * reach,
                centre + rng.uniform(-0.2, 0.2, 8 * count) * reach,
            ]
        )
        kin = kinematics(robot, points)
        lengths = np.array([[leg.proximal, leg.distal] for leg in legs])
        margin = np.min(kin.reach, axis=-1) > 0.05
        transmission = np.min(np.abs(kin.transmission), axis=-1) > 0.1 * np.min(np.prod(lengths, 1))
        usable = margin & transmission
        j = np.where(usable[:, None, None], kin.j, np.eye(2))
        ok = usable & (np.linalg.cond(j) < 50.0)
        if np.count_nonzero(ok) >= count:
            return robot, points[ok][:count]


def random_robot(
    rng: np.random.Generator, count: int, location: str = "elbow"
) -> tuple[Robot, np.ndarray]:
    """A random five-bar with random working modes (the generic tests' entry)."""
    modes = tuple(int(m) for m in rng.choice([-1, 1], size=2))
    return random_five_bar(rng, location, modes, count)  # type: ignore[arg-type]
