"""Sizing the spring part with the preloads (``springs.size``, ``preload solve``).

The candidates are every combination of the size's dimension values (ranges in catalogue
steps, or series). Each is a part (:mod:`preloadcli.core.springs`) with a rate; those the
formulas refuse (out of their validity range) are left out. The spring angles' travel over the
task does not depend on the rate, so before any preload is solved a candidate whose torque
range ``k (max - min)(psi - psi_home)`` cannot fit its static, fatigue or arbor limits is
dropped (a necessary condition). The rest are taken best first (least mass, or largest rate
for ``objective: stiffness``): the preloads are solved for each (sampled, as ``solve
--no-certify``) until one passes every limit; that part is the solution, solved again as asked
(certified by default).

Deviation: this is a search over the catalogue grid, not a continuous optimum; the chosen part
is the best of the grid that passes, and at most ``size.max_solves`` candidates are solved.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from preloadcli import tasks
from preloadcli.analysis.model import home_spring_angles, robot_of, task_poses_of
from preloadcli.analysis.springs import part_dimensions
from preloadcli.core import springs as core
from preloadcli.core.robot import FloatArray, kinematics, unwrap_along_path, wrap_near
from preloadcli.errors import InfeasibleError, SpecError, TaskError
from preloadcli.spec import LoadedSpec, Spec
from preloadcli.vocabulary import TaskKind

__all__ = ["Sizing", "candidate_parts", "size_springs"]


@dataclass(frozen=True)
class Sizing:
    """How the part was chosen.

    Attributes
    ----------
    candidates : int
        Parts of the grid the formulas accept.
    feasible : int
        Of which meet the necessary condition of the travel.
    solved : int
        Candidates whose preloads were solved.
    objective : str
        ``material`` or ``stiffness``.
    dimensions : dict of str to float
        The chosen part's dimensions [m] (body_turns [-]).
    """

    candidates: int
    feasible: int
    solved: int
    objective: str
    dimensions: dict[str, float]

    @property
    def note(self) -> str:
        """One line for the report."""
        best = "least material" if self.objective == "material" else "stiffest"
        return (
            f"Spring part sized ({best} of the grid that passes): {self.candidates} candidate "
            f"parts, {self.feasible} whose torque range over the task fits their limits, "
            f"{self.solved} solved for preloads until one passed."
        )


def candidate_parts(kind: str, grids: dict[str, list[float]], empirical: bool = True) -> list[Any]:
    """Every combination of the dimension values as a core part (the grid's last name varying
    fastest)."""
    names = list(grids)
    mesh = np.meshgrid(*[np.asarray(grids[n]) for n in names], indexing="ij")
    columns = {n: m.ravel() for n, m in zip(names, mesh, strict=True)}
    count = mesh[0].size if mesh else 0
    parts: list[Any] = []
    for i in range(count):
        values = {n: float(columns[n][i]) for n in names}
        if kind == "helical_torsion":
            parts.append(
                core.HelicalTorsion(
                    values["wire"],
                    values["coil_diameter"],
                    values["body_turns"],
                    values.get("legs", 0.0),
                    values.get("arbor", 0.0),
                    empirical,
                )
            )
        elif kind == "leaf":
            parts.append(core.Leaf(values["length"], values["thickness"], values["width"]))
        else:
            parts.append(core.Notch(values["radius"], values["thickness"], values["width"]))
    return parts


def _travel(loaded: LoadedSpec) -> FloatArray:
    """Per spring, the range of ``psi - psi_home`` over the task's poses [rad], shape (2, 3)."""
    spec = loaded.spec
    task = task_poses_of(loaded, "solve")
    home = tasks.home_pose(spec.task, task.poses)
    psi_home = home_spring_angles(spec, home)
    psi = kinematics(robot_of(spec), task.poses).psi
    if task.kind == TaskKind.path:
        psi = unwrap_along_path(psi)
        psi = psi + 2 * np.pi * np.round((psi_home - psi[0]) / (2 * np.pi))
    else:
        psi = wrap_near(psi, psi_home)
    change = psi - psi_home
    return np.stack([change.min(axis=0), change.max(axis=0)])


def _fits(props: core.PartProperties, width: FloatArray, spec: Spec) -> bool:
    """Whether a torque range of ``rate * width`` can meet the part's limits (necessary)."""
    sweep = props.rate * float(np.max(width))
    limit = props.yield_strength / (spec.limits.stress_safety * props.stress_per_torque)
    room = limit if isinstance(props.part, core.HelicalTorsion) else 2 * limit
    if isinstance(props.part, core.HelicalTorsion) and props.part.arbor:
        p = props.part
        turns = p.body_turns * (p.coil_diameter / (p.arbor + p.wire) - 1)
        room = min(room, props.rate * 2 * np.pi * turns)
    if sweep > room:
        return False
    factor = spec.limits.fatigue_safety or 1.0
    if props.endurance is not None:
        amplitude = props.stress_per_torque * sweep / 2
        if amplitude > props.endurance / factor:
            return False
    return True


def _carries(props: core.PartProperties, needed: FloatArray, width: FloatArray, spec: Spec) -> bool:
    """Whether the part's static limit leaves room for the least torque a solved design needed
    plus the travel (an estimate from the designs solved so far: at each pose the springs must
    give the torques the statics need whatever their rate, so a stiffer spring's torque range
    lies about the same least torque and adds its travel)."""
    limit = props.yield_strength / (spec.limits.stress_safety * props.stress_per_torque)
    return bool(np.all(needed + props.rate * width <= limit))


def size_springs(
    loaded: LoadedSpec, solve_sampled: Callable[[LoadedSpec], Any]
) -> tuple[LoadedSpec, Sizing]:
    """The spec with the sized part, and how it was chosen.

    Parameters
    ----------
    loaded : LoadedSpec
        A spec with ``springs.size``.
    solve_sampled : callable
        ``LoadedSpec -> SolveResult`` without certification (the sizing's inner solve).

    Raises
    ------
    InfeasibleError
        No candidate passes (the message says how many were tried and why the best failed).
    """
    spec = loaded.spec
    springs = spec.springs
    size = springs.size
    assert size is not None
    try:
        grids = springs.size_grids()
    except ValueError as error:
        raise SpecError(f"springs: {error}") from None
    material = _material(spec)
    _check_wires(springs, grids, material)
    empirical = True
    parts = candidate_parts(str(springs.kind), grids, empirical)
    accepted: list[core.PartProperties] = []
    for part in parts:
        try:
            accepted.append(core.properties(part, material))
        except core.PartError:
            continue
    if not accepted:
        raise SpecError(
            f"springs.size: none of the {len(parts)} candidate parts is within the formulas' "
            "validity (spring index, slenderness, t/R, the wire's strength range)"
        )
    width = np.diff(_travel(loaded), axis=0)[0]
    feasible = [props for props in accepted if _fits(props, width, spec)]
    if size.objective == "material":
        feasible.sort(key=lambda p: (np.inf if p.mass is None else p.mass, _volume(p)))
    else:
        feasible.sort(key=lambda p: -p.rate)
    solved = 0
    reason = "no candidate's torque range over the task fits its stress and fatigue limits"
    needed: FloatArray | None = None  # the least torque the task needs, per spring [N m]
    queue = list(feasible)
    while queue and solved < size.max_solves:
        props = queue.pop(0)
        if needed is not None and not _carries(props, needed, width, spec):
            continue
        solved += 1
        candidate = _with_part(loaded, props.part)
        try:
            result = solve_sampled(candidate)
        except (InfeasibleError, TaskError) as error:
            reason = str(error)
            continue
        if result.passed:
            sizing = Sizing(
                len(accepted), len(feasible), solved, size.objective, part_dimensions(props.part)
            )
            return candidate, sizing
        reason = result.verdict.summary
        low = np.minimum(
            np.abs(result.limits.spring_torque_min), np.abs(result.limits.spring_torque_max)
        )
        needed = low if needed is None else np.minimum(needed, low)
    raise InfeasibleError(
        f"springs.size: no {springs.kind} part of the grid passes: {len(accepted)} candidates, "
        f"{len(feasible)} whose torque range fits their limits, {solved} solved "
        f"(size.max_solves {size.max_solves}); the last: {_first_clause(reason)}"
    )


def _first_clause(reason: str, most: int = 240) -> str:
    """A reason's first clause (up to its first ``"; "``), at most ``most`` characters: the
    last candidate's whole message (an infeasibility lists its conflicting constraints) would
    make one line of hundreds of characters."""
    clause = reason.split("; ")[0]
    return clause if len(clause) <= most else clause[: most - 3] + "..."


def _check_wires(springs: Any, grids: dict[str, list[float]], material: core.Material) -> None:
    """A wire diameter outside the material's strength fit is bad input, named by its field."""
    wire = material.wire
    if wire is None or "wire" not in grids:
        return
    low, high = wire.diameters
    field = "series.wire" if "wire" in springs.size.series else "dimensions.wire"
    for i, d in enumerate(grids["wire"]):
        if not low * (1 - 1e-9) <= d <= high * (1 + 1e-9):
            where = f"{field}[{i}]" if field == "series.wire" else field
            raise SpecError(
                f"springs.size.{where}: wire {d * 1e3:g} mm is outside the "
                f"{low * 1e3:g}..{high * 1e3:g} mm of {material.name}'s strength "
                f"{'table' if wire.table else 'fit'}"
            )


def _volume(props: core.PartProperties) -> float:
    part = props.part
    if isinstance(part, core.HelicalTorsion):
        return np.pi * part.wire**2 / 4 * (np.pi * part.coil_diameter * part.body_turns + part.legs)
    if isinstance(part, core.Leaf):
        return part.length * part.thickness * part.width
    return part.radius * part.thickness * part.width


def _material(spec: Spec) -> core.Material:
    """The springs' material as the core takes it (through a one-candidate part)."""
    springs = spec.springs
    assert springs.size is not None
    grids = springs.size_grids()
    first = {name: values[0] for name, values in grids.items()}
    try:
        props = springs.sized(first).part_properties()
    except ValueError:
        props = None
    if props is not None:
        return props[0].material
    if isinstance(springs.material, str):
        return core.MATERIALS[springs.material]
    # a given material whose first candidate is invalid: validate it through the spec model
    from preloadcli.spec.models import SpringMaterial

    return SpringMaterial.model_validate(springs.material).material()


def _with_part(loaded: LoadedSpec, part: Any) -> LoadedSpec:
    """The spec with this part instead of the size (validated again as a whole)."""
    spec = loaded.spec
    data = spec.model_dump(mode="json", exclude_none=True)
    springs = {k: v for k, v in data["springs"].items() if k not in ("size", "stiffness")}
    springs["part"] = part_dimensions(part)
    data["springs"] = springs
    return LoadedSpec(
        spec=Spec.model_validate(data),
        path=loaded.path,
        base_dir=loaded.base_dir,
        warnings=loaded.warnings,
    )
