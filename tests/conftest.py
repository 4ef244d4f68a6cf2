"""Shared fixtures: the paper's robot and random reachable robots and poses."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from preloadcli.core.robot import Geometry, reach

ROOT = Path(__file__).resolve().parent.parent
SPECS = ROOT / "specs"

#: Sec. 6.2 of the paper: base radius 100 mm, platform radius 30 mm, leg 50 mm.
PAPER_GEOMETRY = Geometry(base_radius=0.1, platform_radius=0.03, leg_length=0.05)


def circle_poses(radius: float, samples: int = 360) -> np.ndarray:
    """The paper's circle: centred at the origin, from (radius, 0), counter-clockwise [m]."""
    angles = 2 * np.pi * np.arange(samples) / samples
    return np.stack([radius * np.cos(angles), radius * np.sin(angles), 0 * angles], axis=-1)


def random_robot_and_poses(rng: np.random.Generator, count: int) -> tuple[Geometry, np.ndarray]:
    """A random 3-PRR geometry (random working modes) and ``count`` poses every leg reaches."""
    while True:
        base = rng.uniform(0.08, 0.3)
        platform = rng.uniform(0.1, 0.4) * base
        gap = base / 2 - platform  # platform joint to slider line at the centre pose
        leg = gap * rng.uniform(1.3, 3.0)
        modes = tuple(int(s) for s in rng.choice([-1, 1], size=3))
        geometry = Geometry(base, platform, leg, modes)  # type: ignore[arg-type]
        spread = 0.3 * gap
        poses = np.column_stack(
            [
                rng.uniform(-spread, spread, 4 * count),
                rng.uniform(-spread, spread, 4 * count),
                rng.uniform(-0.3, 0.3, 4 * count),
            ]
        )
        ok = np.all(reach(geometry, poses).discriminant > 0.05 * leg**2, axis=-1)
        if np.count_nonzero(ok) >= count:
            return geometry, poses[ok][:count]


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20101)


def random_spec_base(rng: np.random.Generator) -> tuple[dict[str, object], np.ndarray, float]:
    """The robot, springs and actuators of a random spec (SI numbers), a reachable pose of it,
    and the gap ``base_radius / 2 - platform_radius`` that sizes a task around that pose."""
    geometry, poses = random_robot_and_poses(rng, 1)
    gap = geometry.base_radius / 2 - geometry.platform_radius
    base: dict[str, object] = {
        "schema_version": 1,
        "robot": {
            "base_radius": geometry.base_radius,
            "platform_radius": geometry.platform_radius,
            "leg_length": geometry.leg_length,
            "working_mode": list(geometry.working_mode),
        },
        "springs": {"stiffness": rng.uniform(0.2, 3.0, 3).tolist()},
        "actuators": {"epsilon": float(rng.uniform(0, 2))},
    }
    return base, poses[0], gap
