"""From analysis results to report models: one converter per report.

The analysis results (:class:`~preloadcli.analysis.SolveResult`,
:class:`~preloadcli.analysis.CheckResult`, the studies' results, the batch's) keep numpy arrays
and may change shape as the analysis grows; the report models of :mod:`preloadcli.reports.models`
are the contract. Each converter reads a result and fills its model: numpy values become Python
floats, angles of ``*_deg`` fields become degrees, non-finite per-pose values of the studies
become null. Nothing here computes kinematics; the verdict is :func:`preloadcli.analysis.judge`'s.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from preloadcli import __version__
from preloadcli.analysis import (
    CaseResult,
    CheckResult,
    Evaluation,
    LimitsCheck,
    SolveResult,
    energy,
    robot_of,
)
from preloadcli.reports.models import (
    REPORT_SCHEMA_VERSION,
    BacklashConstraint,
    BacklashEvent,
    BatchEntry,
    BatchReport,
    BatchRun,
    BatchTotals,
    BoundaryCheck,
    CaseMargin,
    CertificateReport,
    CertificationPrice,
    CheckReport,
    CheckTask,
    Counterexample,
    InfeasibleSolveReport,
    LimitsReport,
    ManufacturedDimension,
    MarginMap,
    MonteCarloReport,
    MotionReport,
    NearSingularity,
    PaperComparison,
    RequirementReport,
    RobustReport,
    SingularityReport,
    SolveReport,
    SolveTask,
    SpiReport,
    SpringLimitConstraint,
    SpringLimitReport,
    SpringPartReport,
    SpringsReport,
    StaticsMap,
    StaticsReport,
    StiffnessReport,
    StudyTask,
    SummaryEntry,
    SweepParameter,
    SweepReport,
    SweepRow,
    SweepTotals,
    SynthesisBest,
    SynthesisFree,
    SynthesisGeneration,
    SynthesisReport,
    ToleranceSampleReport,
    UndecidedBoxReport,
)
from preloadcli.reports.tables import NumericTable
from preloadcli.spec import Spec
from preloadcli.vocabulary import DesignObjective, Method, Verdict

if TYPE_CHECKING:
    from preloadcli.analysis.certification import CertificationResult
    from preloadcli.analysis.designs import DesignOutcome
    from preloadcli.analysis.forces import PathForces
    from preloadcli.analysis.studies import (
        MapStatics,
        SingularityResult,
        StaticsResult,
        StiffnessResult,
    )
    from preloadcli.runs.batch import BatchResult
    from preloadcli.runs.sweep import SweepResult
    from preloadcli.runs.synthesis import SynthesisResult

__all__ = [
    "MARGIN_MAP_JSON_LIMIT",
    "batch_report",
    "check_report",
    "infeasible_report",
    "margin_map_table",
    "path_forces_table",
    "solve_report",
    "statics_report",
    "stiffness_report",
    "sweep_report",
    "synthesis_report",
]

#: Largest workspace grid whose margin map goes into a JSON report (beyond it: --map CSV).
MARGIN_MAP_JSON_LIMIT = 1_000_000


def _floats(values: Any) -> Any:
    """numpy arrays and scalars to nested lists of Python floats."""
    return np.asarray(values, dtype=np.float64).tolist()


def _reals(values: Any) -> Any:
    """Arrays to nested lists of floats, non-finite values (inf, NaN) to None."""
    array = np.asarray(values, dtype=np.float64)
    if np.all(np.isfinite(array)):
        return array.tolist()
    cells = array.astype(object)
    cells[~np.isfinite(array)] = None
    return cells.tolist()


def _finite(value: float | None) -> float | None:
    """A scale, bound or number: None and non-finite values (no bound) become None."""
    if value is None or not math.isfinite(value):
        return None
    return float(value)


# --- solve and check -----------------------------------------------------------------------------


def _header(command: str, spec: Spec) -> dict[str, Any]:
    """The fields every report of one spec starts with: the format, the command, the spec's
    name, the robot's architecture and the unit of its efforts."""
    architecture = robot_of(spec).architecture
    return {
        "schema_version": REPORT_SCHEMA_VERSION,
        "version": __version__,
        "command": command,
        "name": spec.name,
        "architecture": architecture.name,
        "effort_unit": architecture.effort_unit,
    }


def _case(case: CaseResult) -> CaseMargin:
    return CaseMargin(
        wrench=_floats(case.wrench),
        min_actuator_force=_floats(case.min_force),
        worst_pose=_floats(case.worst_pose),
        backlash_free=case.backlash_free,
        max_scale=_finite(case.max_scale),
        max_scale_unbounded=case.max_scale is not None and math.isinf(case.max_scale),
    )


def _backlash_events(evaluation: Evaluation) -> list[BacklashEvent]:
    """Per failing actuator, its lowest force under the worst admissible wrench or a case."""
    limit = -evaluation.epsilon
    events = []
    for actuator in evaluation.failing_actuators:
        i = actuator - 1
        candidates = [
            (
                float(evaluation.min_actuator_force[i]),
                evaluation.worst_pose[i],
                evaluation.worst_wrench[i],
                "worst admissible wrench",
            )
        ] + [
            (float(case.min_force[i]), case.worst_pose[i], case.wrench, f"case {k + 1}")
            for k, case in enumerate(evaluation.cases)
        ]
        force, pose, wrench, source = min(candidates, key=lambda item: item[0])
        events.append(
            BacklashEvent(
                actuator=actuator,
                force=force,
                below_threshold_by=limit - force,
                pose=_floats(pose),
                wrench=_floats(wrench),
                under=source,
            )
        )
    return events


def _limits(limits: LimitsCheck, stiffness: Any) -> LimitsReport:
    low, high = limits.spring_torque_min, limits.spring_torque_max
    return LimitsReport(
        margin=limits.margin,
        meets_margin=limits.meets_margin,
        spring_torque_min=_floats(low),
        spring_torque_max=_floats(high),
        spring_travel_deg=_floats(np.rad2deg((high - low) / stiffness)),  # tau linear in psi
        meets_torque_limits=limits.meets_torque_limits,
        meets_spring_angle_limits=limits.meets_travel_limits and limits.meets_assembly_limits,
        warnings=list(limits.warnings),
        ok=limits.ok,
        springs=None if limits.springs is None else _springs(limits.springs),
    )


def _springs(check: Any) -> SpringsReport:
    def pose(row: Any, met: bool) -> Any:
        return None if met or np.any(np.isnan(row)) else _floats(row)

    return SpringsReport(
        kind=str(check.kind),
        material=check.material,
        dimensions={key: float(value) for key, value in check.dimensions.items()},
        rate=check.rate,
        preloads=_floats(check.preloads),
        assembly_angles_deg=_floats(np.rad2deg(check.assembly_angles)),
        max_stress=_floats(check.max_stress),
        yield_strength=check.yield_strength,
        endurance=check.endurance,
        factor=check.factor,
        max_turns=_floats(check.max_turns),
        mass=check.mass,
        pivot_shift=check.pivot_shift,
        limits=[
            SpringLimitReport(
                limit=str(item.limit),
                required=item.required,
                value=_floats(item.value),
                margin=_floats(item.margin),
                met=tuple(bool(v) for v in item.met),
                counterexample=tuple(
                    pose(item.counterexample[i], bool(item.met[i])) for i in range(3)
                ),
            )
            for item in check.limits
        ],
        ok=check.ok,
        per_spring=check.per_spring,
        parts=[
            SpringPartReport(
                material=part.material,
                dimensions={key: float(value) for key, value in part.dimensions.items()},
                rate=part.rate,
                yield_strength=part.yield_strength,
                endurance=part.endurance,
                factor=part.factor,
                mass=part.mass,
                pivot_shift=part.pivot_shift,
            )
            for part in check.parts
        ],
    )


#: How the certifier's exhausted budgets are raised.
_BUDGETS = {
    "max_boxes": "analysis.certify.max_boxes (or --max-boxes)",
    "time_limit": "analysis.certify.time_limit (or --time-limit)",
    "min_width": "analysis.certify.min_width",
    "max_memory": "analysis.certify.max_memory (or --max-memory)",
}


def _worst_box(certification: Any, threshold: float) -> UndecidedBoxReport | None:
    """The certificate's worst undecided box and what would decide it, in words."""
    c = certification.certificate
    box = c.worst_box
    if box is None:
        return None
    names = list(certification.tolerance_names)
    d = box.task_dimensions
    widest = None
    if box.widest >= d and box.widest - d < len(names):
        widest = names[box.widest - d]
    elif 0 <= box.widest < d:
        widest = "task"
    advice: list[str] = []
    if c.exhausted == "interrupted":
        advice.append("the run was interrupted: run it again to finish")
    if not np.isfinite(box.bound):
        advice.append("the budget ran out before this box was evaluated")
    if np.isfinite(box.sampled) and box.sampled - threshold < 0.01 * max(1.0, abs(threshold)):
        advice.append(
            f"the design has almost no margin there (least effort {box.sampled:.6g} against "
            f"the threshold {threshold:g}): more preload (limits.margin) would decide it"
        )
    if widest is not None and widest != "task":
        advice.append(
            f"a tighter {widest} would narrow the enclosure most (it causes most of its width)"
        )
    if c.stalled:
        advice.append(
            "a larger budget would not help: the lowest bound did not move over the last half "
            "of the run"
        )
    elif c.exhausted in _BUDGETS:
        advice.append(f"a larger {_BUDGETS[c.exhausted]} would split it further")
    return UndecidedBoxReport(
        pose_min=_floats(box.pose_range[:, 0]),
        pose_max=_floats(box.pose_range[:, 1]),
        tolerances={
            name: (float(lo), float(hi)) for name, (lo, hi) in zip(names, box.deltas, strict=True)
        },
        bound=float(box.bound) if np.isfinite(box.bound) else None,
        actuator=box.actuator,
        sampled=float(box.sampled) if np.isfinite(box.sampled) else None,
        widest=widest,
        advice="; ".join(advice) or "a larger budget would split it further",
    )


def _cause_fields(certification: CertificationResult) -> dict[str, Any]:
    """A counterexample's place against the samples and its manufactured robot."""
    cause = certification.cause
    if cause is None:
        return {}
    return {
        "where": cause.text,
        "at_sample": None if cause.at_sample is None else cause.at_sample + 1,
        "manufactured": [
            ManufacturedDimension(
                name=m.name, nominal=m.nominal, manufactured=m.manufactured, text=m.text
            )
            for m in cause.manufactured
        ],
    }


def _certificate(result: SolveResult | CheckResult) -> CertificateReport | None:
    """The certificate of a solve or check, if one was computed."""
    certification = result.certification
    if certification is None:
        return None
    c = certification.certificate
    counterexample = None
    if c.counterexample is not None:
        x = c.counterexample
        counterexample = Counterexample(
            pose=_floats(x.pose),
            actuator=x.actuator,
            force=x.force,
            wrench=_floats(x.wrench),
            case=x.case,
            tolerances={
                name: float(v)
                for name, v in zip(certification.tolerance_names, x.deltas, strict=True)
            },
            kind=x.kind,
            limit=None if x.kind == "effort" else float(x.limit),
            **_cause_fields(certification),
        )
    exhausted = _BUDGETS.get(c.exhausted) if c.status == "undecided" else None
    if c.stalled:  # never advise raising a budget that did not help
        exhausted = None
    threshold = -result.evaluation.epsilon + result.spec.limits.margin
    return CertificateReport(
        status=c.status,
        lower_bound=_reals(c.lower_bound),
        sampled_min=_reals(c.sampled_min),
        boxes=c.boxes,
        counterexample=counterexample,
        undecided_boxes=int(max(c.undecided_count, c.undecided.shape[0])),
        reasons=list(c.reasons),
        raise_budget=exhausted,
        singularity=None if c.singular is None else _floats(c.singular),
        unreachable=None if c.unreachable is None else _floats(c.unreachable),
        tolerances=list(certification.tolerance_names),
        proven_share=float(c.proven_share),
        worst_box=_worst_box(certification, threshold),
        stalled=bool(c.stalled),
    )


def _design_fields(result: SolveResult | CheckResult) -> dict[str, Any]:
    """The fields of :class:`~preloadcli.reports.models.DesignReport`, from the analysis."""
    evaluation, limits = result.evaluation, result.limits
    preloads, stiffness = result.preloads, result.stiffness
    certification = result.certification
    verdict = result.verdict
    return {
        "home_pose": _floats(result.home_pose),
        "home_pose_source": result.home_pose_source,
        "preloads": _floats(preloads),
        "assembly_angles_deg": _floats(np.rad2deg(result.assembly_angles)),
        "spring_angles_home_deg": _floats(np.rad2deg(result.psi_home)),
        "spring_stiffness": _floats(stiffness),
        "energy": energy(preloads, stiffness),
        "epsilon": evaluation.epsilon,
        "evaluated_poses": int(evaluation.poses.shape[0]),
        "min_actuator_force": _floats(evaluation.min_actuator_force),
        "worst_pose": _floats(evaluation.worst_pose),
        "worst_wrench": _floats(evaluation.worst_wrench),
        "max_wrench_norm": _finite(evaluation.max_wrench_norm),
        "max_wrench_scale": _finite(evaluation.max_wrench_scale),
        "min_margin": limits.min_margin,
        "min_margin_with_cases": verdict.min_margin_with_cases,
        "wrench_set_backlash_free": evaluation.wrench_set_backlash_free,
        "backlash_free": verdict.backlash_free,
        "failing_actuators": list(verdict.failing_actuators),
        "cases": [_case(case) for case in evaluation.cases],
        "backlash": _backlash_events(evaluation),
        "limits": _limits(limits, stiffness),
        "passed": verdict.passed,
        "reasons": list(verdict.reasons),
        "verdict_scope": result.verdict_scope.value,
        "certificate": _certificate(result),
        "most_sensitive_tolerance": (
            certification.sensitive_to if certification and certification.sensitive_to else None
        ),
        "tolerance_effect": (
            certification.sensitivity if certification and certification.sensitive_to else None
        ),
        "tolerance_sensitivity": (
            dict(certification.sensitivities) if certification is not None else {}
        ),
        "tolerance_samples": _tolerance_samples(result),
        "motion": _motion(evaluation),
    }


def _motion(evaluation: Evaluation) -> MotionReport | None:
    """The loads of a robot with mass, at each actuator's worst pose."""
    motion = evaluation.motion
    if motion is None:
        return None
    actuators = np.arange(3)
    index = evaluation.worst_index
    scales = evaluation.motion_scales
    low, high = (None, None) if scales is None else (scales[0], _finite(scales[1]))
    return MotionReport(
        kind=motion.kind,
        duration=motion.duration,
        scales_exist=scales is not None,
        min_scale=low,
        max_scale=high,
        worst_time=None if motion.times is None else _floats(motion.times[index]),
        motion_effort=_floats(motion.total[index, actuators]),
    )


def _requirement(result: SolveResult) -> RequirementReport | None:
    if result.requirement is None:
        return None
    eq31 = result.requirement.eq31
    kkt = result.requirement.kkt
    scan = result.requirement.poses
    return RequirementReport(
        scanned_poses=int(scan.shape[0]),
        max_required_torque=_floats(result.stiffness * eq31.max_requirement),
        max_required_torque_pose=_floats(scan[eq31.max_requirement_index]),
        max_required_torque_wrench=_floats(kkt.wrench[eq31.max_requirement_index, :]),
        spring_travel_deg=_floats(np.rad2deg(eq31.travel)),
        max_spring_angle_pose=_floats(np.vstack([scan, result.home_pose[None]])[eq31.travel_index]),
        spring_angles_home_deg=_floats(np.rad2deg(result.psi_home)),
    )


def _robust(result: SolveResult) -> RobustReport | None:
    details = result.robust
    if details is None:
        return None
    robust_max = float(np.max(np.abs(result.preloads)))
    paper = None
    if details.paper_preloads is not None and details.paper_energy is not None:
        paper_max = float(np.max(np.abs(details.paper_preloads)))
        saving = details.paper_energy - details.energy
        paper = PaperComparison(
            preloads=_floats(details.paper_preloads),
            energy=details.paper_energy,
            max_torque=paper_max,
            energy_saving=saving,
            energy_saving_fraction=saving / details.paper_energy
            if details.paper_energy > 0
            else None,
            max_torque_saving=paper_max - robust_max,
        )
    active: list[BacklashConstraint | SpringLimitConstraint] = []
    for constraint in details.active:
        if constraint.kind == "backlash":
            assert constraint.pose is not None
            active.append(
                BacklashConstraint(
                    kind="backlash",
                    actuator=constraint.actuator,
                    pose=_floats(constraint.pose),
                    side=None,
                )
            )
        else:
            active.append(
                SpringLimitConstraint(
                    kind="spring limit",
                    spring=constraint.actuator,
                    pose=None,
                    side=constraint.detail,
                )
            )
    return RobustReport(
        objective=details.objective,
        solver=details.solver,
        energy=details.energy,
        max_torque=robust_max,
        constraints=details.constraints,
        active_constraints=active,
        active_count=details.active_count,
        paper_method=paper,
        paper_note=details.paper_note or None,
    )


def infeasible_report(spec: Spec, message: str) -> InfeasibleSolveReport:
    """The ``solve`` report when no preload meets the constraints (exit 1)."""
    return InfeasibleSolveReport(
        **_header("solve", spec),
        method=spec.method,
        feasible=False,
        passed=False,
        backlash_free=False,
        message=message,
        spec=spec,
    )


def solve_report(result: SolveResult) -> SolveReport:
    """The ``solve`` report of a solved design."""
    return SolveReport(
        **_header("solve", result.spec),
        method=result.method,
        psi_mode=result.psi_mode,
        integration_steps=result.integration_steps,
        task=SolveTask(kind=result.task_kind),
        feasible=True,
        requirement=_requirement(result),
        robust=_robust(result),
        certification_price=_price(result),
        **_design_fields(result),
        notes=list(result.notes),
        spec=result.spec,
    )


def _price(result: SolveResult) -> CertificationPrice | None:
    design = result.certified_design
    if design is None or result.sampled_preloads is None:
        return None
    sampled = result.sampled_preloads
    nominal = result.nominal_preloads
    tolerance = result.tolerance_price
    return CertificationPrice(
        nominal_certified_preloads=None if nominal is None else _floats(nominal),
        nominal_certified_energy=None if nominal is None else energy(nominal, result.stiffness),
        tolerance_extra_energy=None if tolerance is None else tolerance[0],
        tolerance_extra_largest_preload=None if tolerance is None else tolerance[1],
        sampled_preloads=_floats(sampled),
        sampled_energy=energy(sampled, result.stiffness),
        extra_energy=energy(result.preloads, result.stiffness) - energy(sampled, result.stiffness),
        extra_largest_preload=float(np.max(np.abs(result.preloads)) - np.max(np.abs(sampled))),
        iterations=design.iterations,
        boxes=design.boxes,
    )


def _tolerance_samples(result: SolveResult | CheckResult) -> ToleranceSampleReport | None:
    sample = result.tolerance_sample
    if sample is None:
        return None
    names = result.certification.tolerance_names if result.certification else ()
    if not names:
        from preloadcli.analysis.certification import tolerances_of

        names = tolerances_of(result.spec).names
    return ToleranceSampleReport(
        robots=sample.robots,
        seed=sample.seed,
        failing=sample.failing,
        worst_margin=sample.worst_margin,
        worst_tolerances={
            name: float(v) for name, v in zip(names, sample.worst_deltas, strict=True)
        },
    )


def _boundary(result: CheckResult) -> BoundaryCheck | None:
    if result.boundary is None:
        return None
    return BoundaryCheck(
        boundary_min_actuator_force=_floats(result.boundary.boundary_min_force),
        area_min_actuator_force=_floats(result.boundary.area_min_force),
        boundary_finds_worst=[bool(v) for v in result.boundary.boundary_finds_worst],
        assumption_holds=bool(np.all(result.boundary.boundary_finds_worst)),
    )


def _grid_margins(result: CheckResult) -> tuple[Any, Any, Any]:
    """A workspace's grid poses, their margins and their limiting actuators (0-based)."""
    evaluation = result.evaluation
    grid = evaluation.poses[: result.grid_size]
    forces = evaluation.forces[: result.grid_size]
    return grid, forces.min(axis=1) + evaluation.epsilon, np.argmin(forces, axis=1)


def _margin_map(result: CheckResult) -> MarginMap | None:
    if result.boundary is None or result.grid_size > MARGIN_MAP_JSON_LIMIT:
        return None
    grid, margin, limiting = _grid_margins(result)
    return MarginMap(
        x=_floats(grid[:, 0]),
        y=_floats(grid[:, 1]),
        theta=_floats(grid[:, 2]),
        margin=_floats(margin),
        limiting_actuator=(limiting + 1).tolist(),
    )


def _monte_carlo(result: CheckResult) -> MonteCarloReport | None:
    mc = result.monte_carlo
    if mc is None:
        return None
    return MonteCarloReport(
        samples_per_pose=mc.samples,
        seed=mc.seed,
        lowest_actuator_force=_floats(mc.lowest_force),
        lowest_pose=_floats(mc.lowest_pose),
        lowest_wrench=_floats(mc.lowest_wrench),
        largest_gap=mc.largest_gap,
        sound=mc.sound,
    )


def check_report(result: CheckResult) -> CheckReport:
    """The ``check`` report of a design verified over its task."""
    notes = []
    if result.boundary is not None and result.grid_size > MARGIN_MAP_JSON_LIMIT:
        notes.append(
            f"margin_map: {result.grid_size} grid poses exceed {MARGIN_MAP_JSON_LIMIT} for "
            "a JSON report; write it as CSV with --map FILE"
        )
    return CheckReport(
        **_header("check", result.spec),
        task=CheckTask(kind=result.task_kind, grid_poses=result.grid_size),
        preload_source=result.preload_source,
        boundary_check=_boundary(result),
        margin_map=_margin_map(result),
        monte_carlo=_monte_carlo(result),
        **_design_fields(result),
        notes=notes + list(result.notes),
        spec=result.spec,
    )


def margin_map_table(result: CheckResult) -> NumericTable:
    """A workspace's margin map as a side output (``check --map FILE``): one row per grid pose.

    CSV columns: the pose in mm and deg, each actuator's worst-case effort and the margin
    (their least plus epsilon) in the effort unit. NPZ arrays, in SI: ``x``, ``y``, ``theta``
    [m, m, rad], ``forces`` (n, 3) and ``margin`` [effort_unit], ``limiting_actuator``
    (1-based) and ``effort_unit`` (a string).
    """
    grid, margin, limiting = _grid_margins(result)
    forces = result.evaluation.forces[: result.grid_size]
    unit = robot_of(result.spec).architecture.effort_unit
    return NumericTable(
        header=(
            "x [mm]",
            "y [mm]",
            "theta [deg]",
            *(f"force_{i} [{unit}]" for i in (1, 2, 3)),
            f"margin [{unit}]",
        ),
        rows=np.column_stack(
            [grid[:, 0] * 1e3, grid[:, 1] * 1e3, np.rad2deg(grid[:, 2]), forces, margin]
        ),
        arrays={
            "x": grid[:, 0],
            "y": grid[:, 1],
            "theta": grid[:, 2],
            "forces": forces,
            "margin": margin,
            "limiting_actuator": (limiting + 1).astype(np.int8),
            "effort_unit": np.array(unit),
        },
    )


def path_forces_table(forces: PathForces) -> NumericTable:
    """A path's per-pose forces and spring torques as a side output (``check --forces FILE``).

    CSV columns: the pose in mm and deg, each actuator's effort under the worst admissible
    wrench, under each wrench case K (``case_K force_i``), then each spring's torque [N m].
    NPZ arrays, in SI: ``poses`` (n, 3) [m, m, rad], ``forces`` (n, 3), ``case_wrenches``
    (c, 3) [N, N, N m], ``case_forces`` (c, n, 3) [effort_unit], ``spring_torques`` (n, 3)
    [N m] and ``effort_unit``.
    """
    unit = forces.effort_unit
    poses = forces.poses
    header = ["x [mm]", "y [mm]", "theta [deg]"]
    header += [f"force_{i} [{unit}]" for i in (1, 2, 3)]
    for case in range(forces.case_forces.shape[0]):
        header += [f"case_{case + 1} force_{i} [{unit}]" for i in (1, 2, 3)]
    header += [f"spring_torque_{i} [N m]" for i in (1, 2, 3)]
    columns = [poses[:, 0] * 1e3, poses[:, 1] * 1e3, np.rad2deg(poses[:, 2]), forces.forces]
    columns += list(forces.case_forces)
    columns.append(forces.spring_torques)
    return NumericTable(
        header=tuple(header),
        rows=np.column_stack(columns),
        arrays={
            "poses": poses,
            "forces": forces.forces,
            "case_wrenches": forces.case_wrenches,
            "case_forces": forces.case_forces,
            "spring_torques": forces.spring_torques,
            "effort_unit": np.array(unit),
        },
    )


# --- statics and stiffness -----------------------------------------------------------------------


def _summary(label: str, unit: str, values: Any, poses: Any) -> SummaryEntry:
    """Min and max of a per-pose series and where they occur (non-finite values ignored)."""
    series = np.asarray(values, dtype=np.float64)
    finite = np.isfinite(series)
    if not np.any(finite):
        return SummaryEntry(
            label=label, unit=unit, min=None, min_pose=None, max=None, max_pose=None
        )
    low = int(np.argmin(np.where(finite, series, np.inf)))
    high = int(np.argmax(np.where(finite, series, -np.inf)))
    return SummaryEntry(
        label=label,
        unit=unit,
        min=float(series[low]),
        min_pose=_floats(poses[low]),
        max=float(series[high]),
        max_pose=_floats(poses[high]),
    )


def _study_header(command: str, result: StaticsResult | StiffnessResult) -> dict[str, Any]:
    return {
        **_header(command, result.spec),
        "task": StudyTask(kind=result.task_kind, poses=int(result.poses.shape[0])),
        "home_pose": _floats(result.home_pose),
    }


def _statics_map(statics: MapStatics, unit: str) -> StaticsMap:
    ellipses = statics.ellipses
    return StaticsMap(
        unit=unit,
        singular_values=_reals(ellipses.singular_values),
        axes=_reals(ellipses.axes),
        force_ellipse_semi_axes=_reals(ellipses.planar_semi_axes),
        force_ellipse_angles_deg=_reals(np.rad2deg(ellipses.planar_angles)),
        manipulability=_reals(statics.manipulability),
        inverse_condition_number=_reals(statics.inverse_condition_number),
        condition_number=_reals(statics.condition_number),
        smallest_singular_value=_reals(statics.smallest_singular_value),
    )


def _singularity(singularity: SingularityResult | None) -> SingularityReport | None:
    if singularity is None:
        return None
    return SingularityReport(
        pose=_floats(singularity.pose),
        found=singularity.found,
        crossings=singularity.crossings,
        smallest_singular_value=float(singularity.smallest_singular_value),
        condition_number=_finite(singularity.condition_number),
        scanned_poses=singularity.scanned_poses,
        grid_poses=singularity.grid_poses,
        resolution=singularity.resolution,
        orientation=singularity.orientation,
        region=singularity.region,
    )


def statics_report(result: StaticsResult) -> StaticsReport:
    """The ``statics`` report: the per-pose arrays and their summary."""
    poses = result.poses
    architecture = robot_of(result.spec).architecture
    unit, per_effort = architecture.effort_unit, architecture.per_effort
    jt, spring = result.actuators, result.springs
    near = np.flatnonzero(result.near_singular)
    series = [
        (
            "manipulability ratio J^T J_psi_q^T : J^T",
            architecture.manipulability_unit,
            result.manipulability_ratio,
        ),
        ("inverse condition J^T", "-", jt.inverse_condition_number),
        ("inverse condition J^T J_psi_q^T", "-", spring.inverse_condition_number),
        ("smallest singular value J^T", "SI", jt.smallest_singular_value),
        ("smallest singular value J^T J_psi_q^T", "SI", spring.smallest_singular_value),
        ("condition number J^T", "-", jt.condition_number),
        ("force ellipse major semi-axis J^T", per_effort, jt.ellipses.planar_semi_axes[:, 0]),
        ("force ellipse minor semi-axis J^T", per_effort, jt.ellipses.planar_semi_axes[:, 1]),
        (
            "force ellipse major semi-axis J^T J_psi_q^T",
            "N/(N m)",
            spring.ellipses.planar_semi_axes[:, 0],
        ),
        (
            "force ellipse minor semi-axis J^T J_psi_q^T",
            "N/(N m)",
            spring.ellipses.planar_semi_axes[:, 1],
        ),
    ]
    return StaticsReport(
        **_study_header("statics", result),
        poses=_floats(poses),
        actuator_map=_statics_map(jt, f"J^T: actuator efforts [{unit}] to [N, N, N m]"),
        spring_map=_statics_map(spring, "J^T J_psi_q^T: spring torques [N m] to [N, N, N m]"),
        manipulability_ratio=_reals(result.manipulability_ratio),
        near_singularity=NearSingularity(
            condition_threshold=result.condition_threshold,
            count=int(near.size),
            indices=near.tolist(),
        ),
        summary=[_summary(label, unit, values, poses) for label, unit, values in series],
        nearest_singularity=_singularity(result.singularity),
        notes=list(result.notes),
        spec=result.spec,
    )


def stiffness_report(result: StiffnessResult) -> StiffnessReport:
    """The ``stiffness`` report: the per-pose stiffness matrices, SPI 1-4 and their summary."""
    poses = result.poses
    indices = result.indices
    series = [
        ("SPI 1 (Frobenius norm)", "-", indices.spi1),
        ("SPI 2 (stiffness manipulability)", "-", indices.spi2),
        ("SPI 3 (ellipsoid volume)", "-", indices.spi3),
        ("SPI 4 (isotropy)", "-", indices.spi4),
        ("K_flex translational stiffness k_xx", "N/m", result.k_flex[:, 0, 0]),
        ("K_flex translational stiffness k_yy", "N/m", result.k_flex[:, 1, 1]),
        ("K_flex rotational stiffness k_tt", "N m/rad", result.k_flex[:, 2, 2]),
        ("J^T K_P J translational stiffness k_xx", "N/m", result.k_without[:, 0, 0]),
        ("J^T K_P J translational stiffness k_yy", "N/m", result.k_without[:, 1, 1]),
        ("J^T K_P J rotational stiffness k_tt", "N m/rad", result.k_without[:, 2, 2]),
    ]
    return StiffnessReport(
        **_study_header("stiffness", result),
        actuator_stiffness=_floats(result.actuator_stiffness),
        spring_stiffness=_floats(result.spring_stiffness),
        vertex_map=result.vertex_map,
        poses=_floats(poses),
        k_flex=_reals(result.k_flex),
        k_without=_reals(result.k_without),
        k_tilde_with=_reals(result.k_tilde_with),
        k_tilde_without=_reals(result.k_tilde_without),
        spi=SpiReport(
            spi1=_reals(indices.spi1),
            spi2=_reals(indices.spi2),
            spi3=_reals(indices.spi3),
            spi4=_reals(indices.spi4),
        ),
        positive_definite=bool(np.all(result.positive_definite)),
        summary=[_summary(label, unit, values, poses) for label, unit, values in series],
        notes=list(result.notes),
        spec=result.spec,
    )


# --- batch ---------------------------------------------------------------------------------------


def batch_report(result: BatchResult) -> BatchReport:
    """The JSON summary of a batch: one entry per spec, sorted by path, and the totals.

    The run metadata (wall times) is kept apart in ``run``, so that the rest of the report is
    the same for the same specs whatever the machine or the number of worker processes.
    """
    return BatchReport(
        schema_version=REPORT_SCHEMA_VERSION,
        command="batch",
        version=__version__,
        mode=result.mode,
        verdict_scope="certified" if result.certify else "sampled",
        specs=[
            BatchEntry(
                path=outcome.path,
                name=outcome.name,
                mode=outcome.mode,
                verdict=outcome.verdict,
                exit_code=outcome.exit_code,
                message=outcome.message,
                preloads=outcome.preloads,
                min_margin=outcome.min_margin,
                effort_unit=outcome.effort_unit,
                verdict_scope=(
                    None if outcome.verdict_scope is None else outcome.verdict_scope.value
                ),
            )
            for outcome in result.outcomes
        ],
        totals=BatchTotals(
            specs=len(result.outcomes),
            passed=result.count(Verdict.passed),
            failed=result.count(Verdict.failed),
            error=result.count(Verdict.error),
            exit_code=result.exit_code,
        ),
        run=BatchRun(
            seconds=round(result.seconds, 6),
            spec_seconds={o.path: round(o.seconds, 6) for o in result.outcomes},
        ),
        complete=result.complete,
        not_run=list(result.not_run),
    )


# --- sweep and synthesis -------------------------------------------------------------------------


def _degrees(values: Any) -> Any:
    return None if values is None else [math.degrees(v) for v in values]


def _design_row(outcome: DesignOutcome) -> dict[str, Any]:
    """The fields of a design row from a design's outcome."""
    travel = outcome.max_spring_travel
    return {
        "passed": outcome.passed,
        "failure": outcome.failure,
        "message": outcome.message,
        "preloads": outcome.preloads,
        "assembly_angles_deg": _degrees(outcome.assembly_angles),
        "home_pose": outcome.home_pose,
        "energy": outcome.energy,
        "max_torque": outcome.max_preload,
        "preload_sum": outcome.preload_sum,
        "max_spring_torque": outcome.max_spring_torque,
        "max_spring_travel_deg": None if travel is None else math.degrees(travel),
        "min_margin": outcome.min_margin,
        "spi_min": outcome.spi_min,
        "certified": outcome.certified,
        "effort_unit": outcome.effort_unit,
        "notes": list(outcome.notes),
    }


def _method_notes(method: Method, certify: bool, objective: DesignObjective) -> list[str]:
    scope = (
        "certified over the continuous task and the spec's tolerances"
        if certify
        else "not certified, its verdict holds at the sampled poses (--certify certifies each "
        "design)"
    )
    notes = [
        f"Each design is the spec with its values, solved by the {method} method: {scope}. Its "
        "check is the solve's evaluation of the design at every pose of the task, as check "
        "computes it."
    ]
    if method is Method.robust and not objective.maximised:
        notes.append(f"The robust method minimises {objective} for each design.")
    return notes


def _ranking(rows: list[SweepRow], objective: DesignObjective) -> list[int]:
    sign = -1.0 if objective.maximised else 1.0

    def key(row: SweepRow) -> tuple[int, float, int]:
        if row.passed and row.objective is not None:
            return (0, sign * row.objective, row.index)
        return (1, 0.0, row.index)

    return [row.index for row in sorted(rows, key=key)]


def sweep_report(result: SweepResult) -> SweepReport:
    """The report of a sweep: its rows in factorial order, their ranking and totals."""
    from preloadcli.analysis.designs import objective_value

    rows = [
        SweepRow(
            index=design.index,
            values={
                parameter.key.text: value
                for parameter, value in zip(result.parameters, design.values, strict=True)
            },
            objective=objective_value(design.outcome, result.objective),
            **_design_row(design.outcome),
        )
        for design in result.designs
    ]
    ranking = _ranking(rows, result.objective)
    by_index = {row.index: row for row in rows}
    best = ranking[0] if ranking and by_index[ranking[0]].passed else None
    if best is not None and by_index[best].objective is None:
        best = None
    failures: dict[str, int] = {}
    for row in rows:
        if row.failure is not None:
            failures[row.failure.value] = failures.get(row.failure.value, 0) + 1
    passed = sum(1 for row in rows if row.passed)
    notes = _method_notes(result.method, result.certify, result.objective)
    if not result.complete:
        notes.append(
            f"Interrupted: {len(rows)} of {result.total} designs had finished; the others are "
            "not listed."
        )
    return SweepReport(
        schema_version=REPORT_SCHEMA_VERSION,
        version=__version__,
        command="sweep",
        name=result.name,
        method=result.method,
        objective=result.objective,
        verdict_scope="certified" if result.certify else "sampled",
        parameters=[
            SweepParameter(
                key=parameter.key.text, values=list(parameter.values), unit=parameter.unit
            )
            for parameter in result.parameters
        ],
        complete=result.complete,
        rows=rows,
        ranking=ranking,
        best=best,
        totals=SweepTotals(
            designs=result.total,
            finished=len(rows),
            passed=passed,
            failed=len(rows) - passed,
            failures=dict(sorted(failures.items())),
        ),
        notes=notes,
        spec=result.spec,
    )


def synthesis_report(result: SynthesisResult) -> SynthesisReport:
    """The report of a synthesis: the best design (as a spec too) and the history."""
    from preloadcli.analysis.designs import objective_value
    from preloadcli.runs.synthesis import OPTIMISER, PENALTY

    keys = [parameter.key.text for parameter in result.free]
    notes = _method_notes(result.method, result.certify, result.objective)
    notes.append(
        f"A design that does not pass scores {PENALTY:g}, above every passing design, whatever "
        "made it fail (invalid, unreachable, singular, infeasible, failing its check, a solver "
        "failure or a timeout)."
    )
    if result.best_spec is not None:
        again = "" if result.certify else " --no-certify"
        notes.append(f"best.spec is the best design as a spec; preload solve{again} reproduces it.")
    if not result.best.passed:
        notes.append("No design that passes was found within the bounds and the budget.")
    if not result.complete:
        notes.append(f"Interrupted after {result.evaluations} designs: the best found until then.")
    return SynthesisReport(
        schema_version=REPORT_SCHEMA_VERSION,
        version=__version__,
        command="synthesize",
        name=result.name,
        method=result.method,
        objective=result.objective,
        verdict_scope="certified" if result.certify else "sampled",
        optimiser=OPTIMISER,
        seed=result.seed,
        generations=result.generations,
        population=result.population,
        penalty=PENALTY,
        free=[
            SynthesisFree(key=p.key.text, low=p.low, high=p.high, unit=p.unit) for p in result.free
        ],
        best=SynthesisBest(
            values=dict(zip(keys, result.best_values, strict=True)),
            objective=objective_value(result.best, result.objective),
            score=result.best_score,
            spec=result.best_spec,
            **_design_row(result.best),
        ),
        history=[
            SynthesisGeneration(
                generation=generation.generation,
                evaluations=generation.evaluations,
                passing=generation.passing,
                best_score=generation.best_score,
                best_values=dict(zip(keys, generation.best_values, strict=True)),
            )
            for generation in result.history
        ],
        evaluations=result.evaluations,
        converged=result.converged,
        message=result.message,
        complete=result.complete,
        notes=notes,
        spec=result.spec,
    )
