"""Result objects to the report document: a plain JSON-able dict, the one source of every format.

The field names are the contract of ``design/interface.md`` ("Report (JSON) fields"); values are
SI (m, rad, N, N m) unless the name says otherwise (``assembly_angles_deg``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from preloadcli import __version__
from preloadcli.analysis import CaseResult, CheckResult, Evaluation, LimitsCheck, SolveResult
from preloadcli.spec import Spec

REPORT_SCHEMA_VERSION = 1
#: Largest workspace grid whose margin map goes into a JSON report (beyond it: --map CSV).
MARGIN_MAP_JSON_LIMIT = 1_000_000


def _floats(values: Any) -> Any:
    """numpy arrays and scalars to nested lists of Python floats (JSON-able)."""
    array = np.asarray(values, dtype=np.float64)
    return array.tolist()


def _scale(value: float | None) -> float | None:
    """A scale or bound for JSON: None stays None (no bound), inf becomes None as well."""
    if value is None or math.isinf(value):
        return None
    return float(value)


def _case(case: CaseResult) -> dict[str, Any]:
    unbounded = case.max_scale is not None and math.isinf(case.max_scale)
    return {
        "wrench": _floats(case.wrench),
        "min_actuator_force": _floats(case.min_force),
        "worst_pose": _floats(case.worst_pose),
        "backlash_free": case.backlash_free,
        "max_scale": _scale(case.max_scale),
        "max_scale_unbounded": unbounded,
    }


def backlash_events(evaluation: Evaluation) -> list[dict[str, Any]]:
    """Where backlash can occur: per failing actuator, the pose, the wrench and the force."""
    limit = -evaluation.epsilon
    events = []
    for i in range(3):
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
        if i + 1 in evaluation.failing_actuators:
            events.append(
                {
                    "actuator": i + 1,
                    "force": force,
                    "below_threshold_by": limit - force,
                    "pose": _floats(pose),
                    "wrench": _floats(wrench),
                    "under": source,
                }
            )
    return events


def margin_fields(evaluation: Evaluation) -> dict[str, Any]:
    """The backlash-margin fields shared by ``solve`` and ``check`` reports."""
    return {
        "epsilon": evaluation.epsilon,
        "evaluated_poses": int(evaluation.poses.shape[0]),
        "min_actuator_force": _floats(evaluation.min_actuator_force),
        "worst_pose": _floats(evaluation.worst_pose),
        "worst_wrench": _floats(evaluation.worst_wrench),
        "max_wrench_norm": _scale(evaluation.max_wrench_norm),
        "max_wrench_scale": _scale(evaluation.max_wrench_scale),
        "min_margin": float(np.min(evaluation.min_actuator_force) + evaluation.epsilon),
        "wrench_set_backlash_free": evaluation.wrench_set_backlash_free,
        "backlash_free": evaluation.backlash_free,
        "failing_actuators": evaluation.failing_actuators,
        "cases": [_case(case) for case in evaluation.cases],
        "backlash": backlash_events(evaluation),
    }


def limits_fields(limits: LimitsCheck) -> dict[str, Any]:
    """The design-limit fields shared by ``solve`` and ``check`` reports."""
    return {
        "limits": {
            "margin": limits.margin,
            "meets_margin": limits.meets_margin,
            "spring_torque_min": _floats(limits.spring_torque_min),
            "spring_torque_max": _floats(limits.spring_torque_max),
            "meets_torque_limits": limits.meets_torque_limits,
            "ok": limits.ok,
        }
    }


def _requirement(result: SolveResult) -> dict[str, Any] | None:
    if result.requirement is None:
        return None
    eq31 = result.requirement.eq31
    kkt = result.requirement.kkt
    scan = result.requirement.poses
    return {
        "scanned_poses": int(scan.shape[0]),
        "max_required_torque": _floats(result.stiffness * eq31.max_requirement),
        "max_required_torque_pose": _floats(scan[eq31.max_requirement_index]),
        "max_required_torque_wrench": _floats(kkt.wrench[eq31.max_requirement_index, :]),
        "spring_travel_deg": _floats(np.rad2deg(eq31.travel)),
        "max_spring_angle_pose": _floats(
            np.vstack([scan, result.home_pose[None]])[eq31.travel_index]
        ),
        "spring_angles_home_deg": _floats(np.rad2deg(result.psi_home)),
    }


def _robust(result: SolveResult) -> dict[str, Any] | None:
    details = result.robust
    if details is None:
        return None
    paper = None
    if details.paper_preloads is not None and details.paper_energy is not None:
        paper_max = float(np.max(np.abs(details.paper_preloads)))
        robust_max = float(np.max(np.abs(result.preloads)))
        paper = {
            "preloads": _floats(details.paper_preloads),
            "energy": details.paper_energy,
            "max_torque": paper_max,
            "energy_saving": details.paper_energy - details.energy,
            "energy_saving_fraction": (details.paper_energy - details.energy) / details.paper_energy
            if details.paper_energy > 0
            else None,
            "max_torque_saving": paper_max - robust_max,
        }
    return {
        "objective": details.objective,
        "solver": details.solver,
        "energy": details.energy,
        "max_torque": float(np.max(np.abs(result.preloads))),
        "constraints": details.constraints,
        "active_constraints": [
            {
                "kind": c.kind,
                "actuator" if c.kind == "backlash" else "spring": c.actuator,
                "pose": None if c.pose is None else _floats(c.pose),
                "side": c.detail or None,
            }
            for c in details.active
        ],
        "active_count": details.active_count,
        "paper_method": paper,
        "paper_note": details.paper_note or None,
    }


def infeasible_document(spec: Spec, message: str) -> dict[str, Any]:
    """The ``preload solve`` report when no preload meets the constraints (exit 1)."""
    return {
        "schema_version": REPORT_SCHEMA_VERSION,
        "version": __version__,
        "command": "solve",
        "name": spec.name,
        "method": spec.method,
        "feasible": False,
        "passed": False,
        "backlash_free": False,
        "message": message,
        "spec": spec.model_dump(mode="json"),
    }


def solve_document(result: SolveResult) -> dict[str, Any]:
    """The ``preload solve`` report as a JSON-able dict."""
    from preloadcli.solvers.robust import energy

    document: dict[str, Any] = {
        "schema_version": REPORT_SCHEMA_VERSION,
        "version": __version__,
        "command": "solve",
        "name": result.name,
        "method": result.method,
        "psi_mode": result.psi_mode,
        "integration_steps": result.integration_steps,
        "task": {"kind": result.task_kind},
        "feasible": True,
        "home_pose": _floats(result.home_pose),
        "preloads": _floats(result.preloads),
        "assembly_angles_deg": _floats(np.rad2deg(result.assembly_angles)),
        "spring_stiffness": _floats(result.stiffness),
        "energy": energy(result.preloads, result.stiffness),
        "requirement": _requirement(result),
        "robust": _robust(result),
    }
    document.update(margin_fields(result.evaluation))
    document.update(limits_fields(result.limits))
    document["passed"] = result.passed
    document["notes"] = list(result.notes)
    document["spec"] = result.spec.model_dump(mode="json")
    return document


def check_document(result: CheckResult) -> dict[str, Any]:
    """The ``preload check`` report as a JSON-able dict (same names as ``solve`` where shared)."""
    from preloadcli.solvers.robust import energy

    evaluation = result.evaluation
    document: dict[str, Any] = {
        "schema_version": REPORT_SCHEMA_VERSION,
        "version": __version__,
        "command": "check",
        "name": result.name,
        "task": {"kind": result.task_kind, "grid_poses": result.grid_size},
        "preload_source": result.preload_source,
        "home_pose": _floats(result.home_pose),
        "preloads": _floats(result.preloads),
        "assembly_angles_deg": _floats(np.rad2deg(result.assembly_angles)),
        "spring_stiffness": _floats(result.stiffness),
    }
    document.update(margin_fields(evaluation))
    document.update(limits_fields(result.limits))
    document["passed"] = result.passed
    document["energy"] = energy(result.preloads, result.stiffness)
    if result.boundary is not None:
        document["boundary_check"] = {
            "boundary_min_actuator_force": _floats(result.boundary.boundary_min_force),
            "area_min_actuator_force": _floats(result.boundary.area_min_force),
            "boundary_finds_worst": [bool(v) for v in result.boundary.boundary_finds_worst],
            "assumption_holds": bool(np.all(result.boundary.boundary_finds_worst)),
        }
        grid = evaluation.poses[: result.grid_size]
        forces = evaluation.forces[: result.grid_size]
        if result.grid_size > MARGIN_MAP_JSON_LIMIT:
            document["margin_map"] = None
            document["notes"] = [
                f"margin_map: {result.grid_size} grid poses exceed {MARGIN_MAP_JSON_LIMIT} for "
                "a JSON report; write it as CSV with --map FILE"
            ]
        else:
            document["margin_map"] = {
                "x": _floats(grid[:, 0]),
                "y": _floats(grid[:, 1]),
                "theta": _floats(grid[:, 2]),
                "margin": _floats(forces.min(axis=1) + evaluation.epsilon),
                "limiting_actuator": (np.argmin(forces, axis=1) + 1).tolist(),
            }
    if result.monte_carlo is not None:
        mc = result.monte_carlo
        document["monte_carlo"] = {
            "samples_per_pose": mc.samples,
            "seed": mc.seed,
            "lowest_actuator_force": _floats(mc.lowest_force),
            "lowest_pose": _floats(mc.lowest_pose),
            "lowest_wrench": _floats(mc.lowest_wrench),
            "largest_gap": mc.largest_gap,
            "sound": mc.sound,
        }
    document["notes"] = document.get("notes", []) + list(result.notes)
    document["spec"] = result.spec.model_dump(mode="json")
    return document


def margin_map_csv(result: CheckResult) -> str:
    """The workspace margin map as CSV, in the designer's units, one row per grid pose."""
    evaluation = result.evaluation
    grid = evaluation.poses[: result.grid_size]
    forces = evaluation.forces[: result.grid_size]
    margin = forces.min(axis=1) + evaluation.epsilon
    table = np.column_stack(
        [grid[:, 0] * 1e3, grid[:, 1] * 1e3, np.rad2deg(grid[:, 2]), forces, margin]
    )
    header = "x [mm],y [mm],theta [deg],force_1 [N],force_2 [N],force_3 [N],margin [N]\n"
    import io

    buffer = io.StringIO()
    np.savetxt(buffer, table, delimiter=",", fmt="%.9g")
    return header + buffer.getvalue()
