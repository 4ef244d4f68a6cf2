"""Real spring parts on a design: the part's limits over the task (``springs.kind``).

A real part (:mod:`preloadcli.core.springs`) gives the springs' rate; over the task its torques
range over ``[torque_min, torque_max]`` per spring (the evaluation's), and every limit of the part
(static stress, Goodman fatigue, winding direction, arbor clearance) is a monotone function of
that range. This module checks them at the sampled poses (with the pose where a failing one is
decided), and gives the certifier the torque interval that implies them
(:func:`certified_limits`), so that a certificate covers the part's limits.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from preloadcli.analysis.model import torque_limits_of
from preloadcli.core import springs as core
from preloadcli.core.robot import FloatArray, kinematics
from preloadcli.core.statics import spring_torques
from preloadcli.spec import Spec
from preloadcli.vocabulary import SpringKind, SpringLimit

__all__ = [
    "SpringLimitCheck",
    "SpringPart",
    "SpringProfile",
    "SpringsCheck",
    "certified_limits",
    "check_springs",
    "part_of",
    "spring_profile",
]

_REQUIRED = {
    SpringLimit.stress: "limits.stress_safety",
    SpringLimit.fatigue: "limits.fatigue_safety",
    SpringLimit.direction: "the winding direction (torque >= 0 as wound)",
    SpringLimit.coil_clearance: "springs.part.arbor",
}


@dataclass(frozen=True)
class SpringLimitCheck:
    """One limit of the spring parts over the task.

    Attributes
    ----------
    limit : SpringLimit
    required : float
        The factor or bound it must reach.
    value, margin : ndarray, shape (3,)
        Per spring, what is achieved and ``value - required`` (safety factors [-]; the least
        torque in the winding direction [N m]; the least arbor clearance [m]).
    met : ndarray of bool, shape (3,)
    counterexample : ndarray, shape (3, 3)
        Per spring, the task pose where the limit is decided (where the torque is extreme)
        [m, m, rad]; nan where the poses were not kept.
    """

    limit: SpringLimit
    required: float
    value: FloatArray
    margin: FloatArray
    met: np.ndarray
    counterexample: FloatArray

    @property
    def ok(self) -> bool:
        """Met by every spring."""
        return bool(np.all(self.met))

    @property
    def failing_poses(self) -> tuple[FloatArray | None, ...]:
        """Per spring where it fails, the task pose deciding it; None where met (or where the
        poses were not kept)."""
        return tuple(
            None if bool(met) or np.any(np.isnan(pose)) else pose
            for met, pose in zip(self.met, self.counterexample, strict=True)
        )

    @property
    def requirement(self) -> str:
        """The spec field that states the requirement."""
        return _REQUIRED[self.limit]


@dataclass(frozen=True)
class SpringPart:
    """One spring's part.

    Attributes
    ----------
    material : str
    dimensions : dict of str to float
        [m] (``body_turns`` [-]).
    rate : float
        [N m/rad].
    yield_strength : float
        [Pa].
    endurance : float or None
        [Pa].
    factor : float
        ``K_i``, ``K_t`` or 1 [-].
    mass : float or None
        [kg].
    pivot_shift : float or None
        Leaf: the tip's distance from the circle about the blade's middle at this spring's
        largest rotation [m].
    """

    material: str
    dimensions: dict[str, float]
    rate: float
    yield_strength: float
    endurance: float | None
    factor: float
    mass: float | None
    pivot_shift: float | None


@dataclass(frozen=True)
class SpringsCheck:
    """The spring parts of a design over its task: the part list and its limits.

    Attributes
    ----------
    kind : SpringKind
    material : str
    dimensions : dict of str to float
        The part's dimensions [m] (``body_turns`` [-]).
    rate : float
        [N m/rad].
    preloads, assembly_angles : ndarray, shape (3,)
        [N m], [rad].
    torque_min, torque_max : ndarray, shape (3,)
        Over the task [N m].
    max_stress : ndarray, shape (3,)
        Largest stress over the task [Pa].
    yield_strength : float
        The static strength [Pa].
    endurance : float or None
        The fully reversed endurance limit [Pa].
    factor : float
        ``K_i`` (helical), ``K_t`` (notch) or 1 (leaf) [-].
    stress_per_torque : float
        [Pa/(N m)].
    max_turns : ndarray, shape (3,)
        Largest wind-up from the free angle over the task, in turns [-].
    mass : float or None
        One part's mass [kg].
    pivot_shift : float or None
        Leaf: the tip's distance from the circle about the blade's middle at the largest
        rotation [m].
    limits : tuple of SpringLimitCheck
    parts : tuple of SpringPart
        Each spring's part. ``material`` ... ``pivot_shift`` above are spring 1's (every
        spring's where one part serves all: ``per_spring`` False).
    per_spring : bool
        Each spring has a part or material of its own (``springs.part`` / ``material`` lists).
    """

    kind: SpringKind
    material: str
    dimensions: dict[str, float]
    rate: float
    preloads: FloatArray
    assembly_angles: FloatArray
    torque_min: FloatArray
    torque_max: FloatArray
    max_stress: FloatArray
    yield_strength: float
    endurance: float | None
    factor: float
    stress_per_torque: float
    max_turns: FloatArray
    mass: float | None
    pivot_shift: float | None
    limits: tuple[SpringLimitCheck, ...]
    parts: tuple[SpringPart, ...] = ()
    per_spring: bool = False

    @property
    def assembly_angles_deg(self) -> FloatArray:
        """:attr:`assembly_angles` in degrees."""
        return np.rad2deg(self.assembly_angles)

    @property
    def ok(self) -> bool:
        """Every limit met by every spring."""
        return all(check.ok for check in self.limits)

    @property
    def reasons(self) -> tuple[str, ...]:
        """One line per failing limit, naming the springs, the value and the pose."""
        lines = []
        for check in self.limits:
            if check.ok:
                continue
            springs = [i for i in range(len(check.met)) if not check.met[i]]
            worst = min(springs, key=lambda i: check.margin[i])
            pose = check.counterexample[worst]
            where = (
                ""
                if np.any(np.isnan(pose))
                else (
                    f" at ({pose[0] * 1e3:.3f} mm, {pose[1] * 1e3:.3f} mm, "
                    f"{np.degrees(pose[2]):.3f} deg)"
                )
            )
            names = ", ".join(str(i + 1) for i in springs)
            lines.append(f"{self.kind} spring(s) {names}: {_describe(check, worst)}{where}")
        return tuple(lines)


def _describe(check: SpringLimitCheck, i: int) -> str:
    value = check.value[i]
    if check.limit is SpringLimit.stress:
        return f"static safety {value:.3g} is below limits.stress_safety {check.required:g}"
    if check.limit is SpringLimit.fatigue:
        return (
            f"Goodman fatigue safety {value:.3g} is below limits.fatigue_safety {check.required:g}"
        )
    if check.limit is SpringLimit.direction:
        return (
            f"the torque reverses ({value:.4g} N m against the winding direction): a torsion "
            "spring is loaded to close its coils"
        )
    return f"the wound coil's inside diameter clears the arbor by {value * 1e3:.4g} mm (< 0)"


def part_of(spec: Spec) -> core.Parts | None:
    """The spec's spring part (one for all springs), each spring's (a tuple of three, where
    ``springs.part`` or ``material`` is a list), or None for ideal springs."""
    props = spec.springs.part_properties()
    if props is None:
        return None
    assert all(isinstance(p, core.PartProperties) for p in props)
    return tuple(props) if spec.springs.per_spring else props[0]


def _fatigue_factor(spec: Spec, props: core.Parts) -> float | None:
    """The Goodman factor required: the spec's, else 1 where every spring's material has
    fatigue data."""
    if spec.limits.fatigue_safety is not None:
        return spec.limits.fatigue_safety
    if any(p.endurance is None or p.tensile_strength is None for p in core.per_spring(props)):
        return None
    return 1.0


def _material_name(spec: Spec, i: int) -> str:
    material = spec.springs.material
    if isinstance(material, list):
        material = material[i]
    return material if isinstance(material, str) else "given in the spec"


def part_dimensions(part: core.Part) -> dict[str, float]:
    """A part's dimensions by name [m] (``body_turns`` [-]), as the spec's ``springs.part``."""
    if isinstance(part, core.HelicalTorsion):
        return {
            "wire": part.wire,
            "coil_diameter": part.coil_diameter,
            "body_turns": part.body_turns,
            "legs": part.legs,
            "arbor": part.arbor,
        }
    if isinstance(part, core.Leaf):
        return {"length": part.length, "thickness": part.thickness, "width": part.width}
    return {"radius": part.radius, "thickness": part.thickness, "width": part.width}


def spring_torques_at(
    spec: Spec,
    poses: FloatArray,
    home_pose: FloatArray,
    preloads: FloatArray,
    *,
    ordered: bool,
) -> FloatArray:
    """Spring torques at the poses [N m], shape ``(N, 3)`` (Eq. 21), in chunks."""
    from preloadcli.analysis.model import home_spring_angles, robot_of
    from preloadcli.core.robot import unwrap_along_path, wrap_near

    robot = robot_of(spec)
    psi_home = home_spring_angles(spec, home_pose)
    stiffness = np.asarray(spec.springs.stiffness, dtype=np.float64)
    psi = np.concatenate(
        [kinematics(robot, poses[i : i + 100_000]).psi for i in range(0, len(poses), 100_000)]
    )
    if ordered:
        psi = unwrap_along_path(psi)
        psi = psi + 2 * np.pi * np.round((psi_home - psi[0]) / (2 * np.pi))
    else:
        psi = wrap_near(psi, psi_home)
    return spring_torques(stiffness, np.asarray(preloads, dtype=np.float64), psi, psi_home)


def check_springs(
    spec: Spec,
    preloads: FloatArray,
    torque_min: FloatArray,
    torque_max: FloatArray,
    *,
    poses: FloatArray | None = None,
    torques: FloatArray | None = None,
) -> SpringsCheck | None:
    """The spring parts' limits over the task (None for ideal springs).

    Parameters
    ----------
    spec : Spec
    preloads : ndarray, shape (3,)
        Torques at the home pose [N m].
    torque_min, torque_max : ndarray, shape (3,)
        Per spring, the torque range over the task [N m].
    poses, torques : ndarray, shape (N, 3), optional
        The task poses and the spring torques there, to name the pose where a limit is
        decided.
    """
    props = part_of(spec)
    if props is None:
        return None
    preloads = np.asarray(preloads, dtype=np.float64)
    lo = np.asarray(torque_min, dtype=np.float64)
    hi = np.asarray(torque_max, dtype=np.float64)
    results = core.part_limits(
        props,
        lo,
        hi,
        preloads,
        stress_safety=spec.limits.stress_safety,
        fatigue_safety=_fatigue_factor(spec, props),
    )
    checks = _limit_checks(results, preloads.size, poses, torques)
    largest = np.maximum(np.abs(lo), np.abs(hi))
    each = core.per_spring(props, preloads.size)
    rates = np.array([p.rate for p in each])
    per_torque = np.array([p.stress_per_torque for p in each])
    parts = _spring_parts(spec, each, largest)
    per_spring = spec.springs.per_spring
    first = each[0]
    leaf_pivots = [part.pivot_shift for part in parts if part.pivot_shift is not None]
    return SpringsCheck(
        kind=first.kind,
        material=parts[0].material,
        dimensions=parts[0].dimensions,
        rate=first.rate,
        preloads=preloads,
        assembly_angles=preloads / rates,
        torque_min=lo,
        torque_max=hi,
        max_stress=per_torque * largest,
        yield_strength=first.yield_strength,
        endurance=first.endurance,
        factor=first.factor,
        stress_per_torque=first.stress_per_torque,
        max_turns=largest / rates / (2 * np.pi),
        mass=first.mass,
        pivot_shift=(
            (parts[0].pivot_shift if per_spring else max(leaf_pivots)) if leaf_pivots else None
        ),
        limits=checks,
        parts=parts,
        per_spring=per_spring,
    )


def _limit_checks(
    results: tuple[core.LimitResult, ...],
    springs: int,
    poses: FloatArray | None,
    torques: FloatArray | None,
) -> tuple[SpringLimitCheck, ...]:
    """Each limit of the parts over the task, with the pose where each spring's is decided:
    where its torque is largest or smallest (the limit's ``extreme``), nan without poses."""
    checks = []
    for result in results:
        where = np.full((springs, 3 if poses is None else poses.shape[1]), np.nan)
        if poses is not None and torques is not None and len(poses):
            index = np.where(
                result.extreme == 1, np.argmax(torques, axis=0), np.argmin(torques, axis=0)
            )
            where = poses[index]
        checks.append(
            SpringLimitCheck(
                limit=result.limit,
                required=result.required,
                value=result.value,
                margin=result.margin,
                met=result.met,
                counterexample=where,
            )
        )
    return tuple(checks)


def _spring_parts(
    spec: Spec, each: tuple[core.PartProperties, ...], largest: FloatArray
) -> tuple[SpringPart, ...]:
    """Each spring's part as reported: material, dimensions, properties and, for a leaf, the
    shift of its tip at the largest torque over the task ``largest`` [N m]."""
    parts = []
    for i, p in enumerate(each):
        pivot = None
        if isinstance(p.part, core.Leaf):
            pivot = float(core.leaf_tip_deviation(p.part.length, largest[i] / p.rate))
        parts.append(
            SpringPart(
                material=_material_name(spec, i),
                dimensions=part_dimensions(p.part),
                rate=p.rate,
                yield_strength=p.yield_strength,
                endurance=p.endurance,
                factor=p.factor,
                mass=p.mass,
                pivot_shift=pivot,
            )
        )
    return tuple(parts)


def certified_limits(
    spec: Spec,
    preloads: FloatArray,
    torque_range: tuple[FloatArray, FloatArray] | None,
) -> tuple[FloatArray | None, FloatArray | None]:
    """The spring torque limits ``(min, max)`` the certifier proves: the spec's
    ``limits.min_spring_torque`` / ``max_spring_torque`` intersected with the part's interval
    (:func:`preloadcli.core.springs.certified_torque_box`; its fatigue part from the sampled
    ``torque_range``, static limits only without one) [N m]."""
    limits = spec.limits
    low, high = torque_limits_of(spec)  # max_spring_torque: a magnitude
    props = part_of(spec)
    if props is None:
        return low, high
    if torque_range is None:
        box_low, box_high = core.static_torque_box(props, preloads, limits.stress_safety)
    else:
        box_low, box_high = core.certified_torque_box(
            props,
            torque_range[0],
            torque_range[1],
            preloads,
            stress_safety=limits.stress_safety,
            fatigue_safety=_fatigue_factor(spec, props),
        )
    low = box_low if low is None else np.maximum(low, box_low)
    high = box_high if high is None else np.minimum(high, box_high)
    return low, high


def is_real(spec: Spec) -> bool:
    """Whether the springs are real parts."""
    return spec.springs.kind is not SpringKind.ideal


@dataclass(frozen=True)
class SpringProfile:
    """Torque and stress of each spring along poses, and what they are held to.

    Attributes
    ----------
    torques, stresses : ndarray, shape (N, 3)
        [N m], [Pa] (the largest stress of the part at that torque).
    allowable : ndarray, shape (3,)
        Each spring's static strength over ``limits.stress_safety`` [Pa].
    torque_limit : ndarray, shape (3,)
        The torque at that stress [N m].
    """

    torques: FloatArray
    stresses: FloatArray
    allowable: FloatArray
    torque_limit: FloatArray


def spring_profile(
    spec: Spec,
    poses: FloatArray,
    home_pose: FloatArray,
    preloads: FloatArray,
    *,
    ordered: bool,
) -> SpringProfile | None:
    """The spring parts' torques and stresses along ``poses`` (None for ideal springs)."""
    props = part_of(spec)
    if props is None:
        return None
    torques = spring_torques_at(spec, poses, home_pose, preloads, ordered=ordered)
    each = core.per_spring(props, preloads.size)
    per_torque = np.array([p.stress_per_torque for p in each])
    allowable = np.array([p.yield_strength for p in each]) / spec.limits.stress_safety
    return SpringProfile(
        torques=torques,
        stresses=per_torque * np.abs(torques),
        allowable=allowable,
        torque_limit=allowable / per_torque,
    )
