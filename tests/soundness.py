"""An independent statics oracle and random design cases for the soundness campaign.

Nothing here uses preloadcli's kinematics, Jacobians or closed-form worst case. The oracle is
written from ``design/conventions.md``: inverse kinematics of the 3-PRR; ``J`` and ``J_psi_q`` by
central finite differences of it (``dq = J dx``, ``dpsi = J_psi_q dq``); actuator forces from
Eq. 20, ``w' + J^T tau_p + J^T J_psi_q^T tau_s = 0``, solved with ``numpy.linalg.solve`` for each
sampled wrench; spring torques ``tau_s = preload - K_S (psi - psi_home)``. Admissible wrenches
are sampled from each set's definition (inside and on the boundary, plus the offset).

Used by ``tests/e2e/test_soundness.py`` (a small seeded run) and
``benchmarks/soundness_campaign.py`` (a large one).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from preloadcli.analysis import DesignPreloads, check, solve
from preloadcli.errors import InfeasibleError, SpecError
from preloadcli.spec import spec_from_dict

#: Finite-difference step of the Jacobians [m, m, rad]; central differences err by ~h^2.
FD_STEP = 1e-6
#: Agreement demanded between the oracle's forces and a reported one [N, relative to scale].
FORCE_AGREEMENT = 1e-5


# --- the oracle -------------------------------------------------------------------------------


def inverse_kinematics(robot: dict[str, Any], poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Slider positions q and spring angles psi, ``(N, 3)`` each (NaN where a leg cannot reach)."""
    rb, r, leg = robot["base_radius"], robot["platform_radius"], robot["leg_length"]
    modes = np.asarray(robot.get("working_mode", [-1, -1, -1]), dtype=float)
    k = np.arange(3)
    vertex_angle = np.deg2rad(90.0 + 120.0 * k)
    vertices = rb * np.stack([np.cos(vertex_angle), np.sin(vertex_angle)], axis=-1)
    start, end = vertices, np.roll(vertices, -1, axis=0)  # leg i on side V_{i-1} -> V_i
    u = (end - start) / np.linalg.norm(end - start, axis=-1, keepdims=True)
    mid = 0.5 * (start + end)
    n = np.stack([-u[:, 1], u[:, 0]], axis=-1)  # z x u
    x, y, theta = poses[:, 0:1], poses[:, 1:2], poses[:, 2:3]
    alpha = np.deg2rad([150.0, 270.0, 30.0])
    mx = x + r * np.cos(theta + alpha)
    my = y + r * np.sin(theta + alpha)
    dx, dy = mx - mid[:, 0], my - mid[:, 1]
    along = dx * u[:, 0] + dy * u[:, 1]
    across = dx * n[:, 0] + dy * n[:, 1]
    with np.errstate(invalid="ignore"):
        q = along + modes * np.sqrt(leg**2 - across**2)
    sx, sy = mid[:, 0] + q * u[:, 0], mid[:, 1] + q * u[:, 1]
    phi = np.arctan2(sy - my, sx - mx)  # S_i - M_i = l (cos phi, sin phi)
    psi = phi - np.deg2rad(120.0 * k) - theta
    return q, psi


def _wrapped(angle: np.ndarray) -> np.ndarray:
    return np.remainder(angle + np.pi, 2 * np.pi) - np.pi


def jacobians(robot: dict[str, Any], poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``J`` (dq = J dx) and ``J_psi_q`` (dpsi = J_psi_q dq) by central differences, (N, 3, 3)."""
    count = poses.shape[0]
    dq = np.empty((count, 3, 3))
    dpsi = np.empty((count, 3, 3))
    for axis in range(3):
        step = np.zeros(3)
        step[axis] = FD_STEP
        q_plus, psi_plus = inverse_kinematics(robot, poses + step)
        q_minus, psi_minus = inverse_kinematics(robot, poses - step)
        dq[:, :, axis] = (q_plus - q_minus) / (2 * FD_STEP)
        dpsi[:, :, axis] = _wrapped(psi_plus - psi_minus) / (2 * FD_STEP)
    return dq, dpsi @ np.linalg.inv(dq)  # dpsi/dx = J_psi_q J


def actuator_forces(
    spec: dict[str, Any],
    preloads: np.ndarray,
    home_pose: np.ndarray,
    poses: np.ndarray,
    wrenches: np.ndarray,
) -> np.ndarray:
    """Actuator forces ``(N, S, 3)`` at ``poses`` (N, 3) under ``wrenches`` (S, 3) or (N, S, 3)."""
    robot = spec["robot"]
    stiffness = np.broadcast_to(np.asarray(spec["springs"]["stiffness"], dtype=float), (3,))
    _, psi = inverse_kinematics(robot, poses)
    _, psi_home = inverse_kinematics(robot, np.asarray(home_pose, dtype=float)[None])
    tau_s = preloads - stiffness * _wrapped(psi - psi_home)  # (N, 3)
    j, j_psi_q = jacobians(robot, poses)
    jt = np.swapaxes(j, -1, -2)
    spring_wrench = np.einsum("nij,nkj,nk->ni", jt, j_psi_q, tau_s)  # J^T J_psi_q^T tau_s
    w = np.broadcast_to(wrenches, (poses.shape[0],) + np.shape(wrenches)[-2:])
    rhs = -(w + spring_wrench[:, None, :])  # J^T tau_p = -(w' + J^T J_psi_q^T tau_s), Eq. 20
    return np.linalg.solve(jt[:, None], rhs[..., None])[..., 0]


def sample_wrenches(wrench: dict[str, Any], count: int, rng: np.random.Generator) -> np.ndarray:
    """``count`` admissible wrenches ``(count, 3)`` of a spec's set: half on its boundary (where a
    linear function is least), half inside; the offset added."""
    half = count // 2
    if "norm_bound" in wrench:
        g = rng.normal(size=(count, 3))
        g /= np.linalg.norm(g, axis=-1, keepdims=True)
        radius = np.where(np.arange(count) < half, 1.0, rng.random(count) ** (1 / 3))
        centred = wrench["norm_bound"] * radius[:, None] * g
    elif "ellipsoid" in wrench:
        g = rng.normal(size=(count, 3))
        g /= np.linalg.norm(g, axis=-1, keepdims=True)
        radius = np.where(np.arange(count) < half, 1.0, rng.random(count) ** (1 / 3))
        centred = np.asarray(wrench["ellipsoid"]) * radius[:, None] * g
    elif "box" in wrench:
        p = np.asarray(wrench["box"])
        centred = rng.uniform(-1, 1, size=(count, 3)) * p
        corners = rng.choice([-1.0, 1.0], size=(half, 3)) * p  # the vertices of the box
        centred[:half] = corners
    elif "force_bound" in wrench:
        f, m = wrench["force_bound"], wrench["moment_bound"]
        angle = rng.uniform(0, 2 * np.pi, count)
        radius = f * np.where(np.arange(count) < half, 1.0, np.sqrt(rng.random(count)))
        moment = np.where(
            np.arange(count) < half, m * rng.choice([-1.0, 1.0], count), rng.uniform(-m, m, count)
        )
        centred = np.column_stack([radius * np.cos(angle), radius * np.sin(angle), moment])
    else:
        raise ValueError(f"unknown wrench set {sorted(wrench)}")
    return centred + np.asarray(wrench.get("offset", [0.0, 0.0, 0.0]))


def admissible(wrench: dict[str, Any], w: np.ndarray, tolerance: float = 1e-9) -> bool:
    """Whether ``w`` belongs to the spec's set (or is one of its listed cases)."""
    w = np.asarray(w, dtype=float)
    if any(np.allclose(w, case, rtol=0, atol=tolerance) for case in wrench.get("cases", [])):
        return True
    c = w - np.asarray(wrench.get("offset", [0.0, 0.0, 0.0]))
    slack = 1.0 + 1e-9
    if "norm_bound" in wrench:
        return bool(np.linalg.norm(c) <= wrench["norm_bound"] * slack + tolerance)
    if "ellipsoid" in wrench:
        axes = np.asarray(wrench["ellipsoid"])
        if np.any(axes == 0) and np.any(np.abs(c[axes == 0]) > tolerance):
            return False
        scaled = np.divide(c, axes, out=np.zeros(3), where=axes > 0)
        return bool(np.linalg.norm(scaled) <= slack + tolerance)
    if "box" in wrench:
        return bool(np.all(np.abs(c) <= np.asarray(wrench["box"]) * slack + tolerance))
    f, m = wrench["force_bound"], wrench["moment_bound"]
    return bool(
        np.hypot(c[0], c[1]) <= f * slack + tolerance and abs(c[2]) <= m * slack + tolerance
    )


# --- random cases -----------------------------------------------------------------------------


def random_spec(rng: np.random.Generator) -> dict[str, Any]:
    """A random robot (random working modes), task (path or small workspace), wrench set and
    springs, all in SI numbers."""
    base = rng.uniform(0.08, 0.3)
    platform = rng.uniform(0.1, 0.4) * base
    gap = base / 2 - platform
    leg = gap * rng.uniform(1.3, 3.0)
    modes = [int(s) for s in rng.choice([-1, 1], size=3)]
    reach = 0.15 * gap
    centre = rng.uniform(-reach, reach, size=2)
    size = rng.uniform(0.1, 1.0) * reach
    theta = float(rng.uniform(-0.3, 0.3))
    kind = rng.choice(["circle", "segment", "disk", "rectangle"])
    task: dict[str, Any]
    if kind == "circle":
        task = {
            "path": {
                "circle": {
                    "center": centre.tolist(),
                    "radius": size,
                    "start_angle": float(rng.uniform(0, 6.28)),
                },
                "orientation": theta,
                "samples": int(rng.integers(8, 40)),
            }
        }
    elif kind == "segment":
        end = centre + rng.uniform(-size, size, size=2)
        task = {
            "path": {
                "segment": {"start": centre.tolist(), "end": end.tolist()},
                "orientation": theta,
                "samples": int(rng.integers(5, 30)),
            }
        }
    else:
        region: dict[str, Any]
        if kind == "disk":
            region = {"disk": {"center": centre.tolist(), "radius": size}}
        else:
            region = {
                "rectangle": {"min": (centre - size).tolist(), "max": (centre + size).tolist()}
            }
        spread = float(rng.uniform(0, 0.2))
        orientation: Any = (
            theta
            if rng.random() < 0.5
            else {"min": theta - spread, "max": theta + spread, "samples": 3}
        )
        task = {
            "workspace": {
                **region,
                "resolution": size / rng.uniform(2, 5),
                "orientation": orientation,
                "boundary_samples": 16,
            }
        }
    kinds = ["norm_bound", "force_moment", "box", "ellipsoid"]
    set_kind = rng.choice(kinds)
    scale = rng.uniform(0.2, 3.0)
    wrench: dict[str, Any]
    if set_kind == "norm_bound":
        wrench = {"norm_bound": scale}
    elif set_kind == "force_moment":
        wrench = {"force_bound": scale, "moment_bound": scale * rng.uniform(0.05, 1.0)}
    else:
        wrench = {set_kind: (scale * rng.uniform(0.1, 1.0, size=3)).tolist()}
    if rng.random() < 0.4:
        wrench["offset"] = (rng.uniform(-0.5, 0.5, size=3) * scale).tolist()
    if rng.random() < 0.3:
        wrench["cases"] = [(rng.uniform(-1, 1, size=3) * scale).tolist()]
    stiffness: Any = float(rng.uniform(0.2, 5.0))
    if rng.random() < 0.5:
        stiffness = (10.0 ** rng.uniform(-1, 1, size=3)).tolist()
    return {
        "schema_version": 1,
        "name": "soundness case",
        "robot": {"base_radius": base, "platform_radius": platform, "leg_length": leg,
                  "working_mode": modes},
        "springs": {"stiffness": stiffness},
        "actuators": {"epsilon": float(rng.choice([0.0, rng.uniform(0.1, 2.0)]))},
        "wrench": wrench,
        "task": task,
        "method": "robust",
        "analysis": {"max_poses": 20_000},
    }  # fmt: skip


@dataclass
class Outcome:
    """One design checked and judged by the oracle."""

    verdict: str  # "backlash-free", "unsafe" or "skipped" (the task was invalid or infeasible)
    false_free: bool = False  # check said backlash-free, the oracle found backlash
    false_unsafe: bool = False  # a reported backlash event the oracle does not confirm
    lowest_sampled: float = float("nan")  # the oracle's lowest force over the samples [N]
    closed_form: float = float("nan")  # check's lowest worst-case force, cases included [N]
    epsilon: float = float("nan")  # the backlash threshold [N]
    events: int = 0  # backlash events verified
    notes: list[str] = field(default_factory=list)


def run_case(rng: np.random.Generator, samples: int = 200) -> Outcome:
    """A random spec, a design near its robust optimum (so that verdicts go both ways), the
    package's check of it, and the oracle's judgement."""
    data = random_spec(rng)
    try:
        loaded = spec_from_dict(data)
        optimum = solve(loaded, certify=False).preloads
    except (SpecError, InfeasibleError) as error:
        return Outcome("skipped", notes=[str(error).splitlines()[0]])
    factor = rng.choice([rng.uniform(0.6, 0.98), rng.uniform(1.02, 1.5)])
    preloads = optimum * factor + rng.normal(0.0, 0.02, size=3) * np.max(np.abs(optimum))
    try:
        result = check(loaded, DesignPreloads(preloads, None, "campaign"))
    except (SpecError, InfeasibleError) as error:
        return Outcome("skipped", notes=[str(error).splitlines()[0]])
    from preloadcli.reports.convert import check_report

    report = check_report(result)
    evaluation = result.evaluation
    epsilon = evaluation.epsilon
    poses = np.asarray(evaluation.poses)
    home = np.asarray(report.home_pose)
    wrench = data["wrench"]
    sampled = np.stack([sample_wrenches(wrench, samples, rng) for _ in range(poses.shape[0])])
    extra = np.asarray(wrench.get("cases", []), dtype=float).reshape(-1, 3)
    if extra.size:
        sampled = np.concatenate(
            [sampled, np.broadcast_to(extra, (poses.shape[0],) + extra.shape)], 1
        )
    forces = actuator_forces(data, preloads, home, poses, sampled)
    scale = 1.0 + float(np.max(np.abs(forces)))
    outcome = Outcome(
        "backlash-free" if report.backlash_free else "unsafe",
        lowest_sampled=float(forces.min()),
        closed_form=min(
            [float(np.min(evaluation.min_actuator_force))]
            + [float(np.min(case.min_force)) for case in evaluation.cases]
        ),
        epsilon=epsilon,
    )
    if report.backlash_free:
        outcome.false_free = bool(forces.min() < -epsilon - FORCE_AGREEMENT * scale)
        if outcome.false_free:
            where = np.unravel_index(np.argmin(forces), forces.shape)
            outcome.notes.append(f"oracle force {forces.min():.6g} N at pose {poses[where[0]]}")
    else:
        assert report.backlash, "an unsafe verdict without a backlash event"
        for event in report.backlash:
            pose, w = np.asarray(event.pose), np.asarray(event.wrench)
            force = actuator_forces(data, preloads, home, pose[None], w[None])[0, 0]
            i = event.actuator - 1
            confirmed = (
                admissible(wrench, w)
                and force[i] < -epsilon + FORCE_AGREEMENT * scale
                and abs(force[i] - event.force) <= FORCE_AGREEMENT * scale
            )
            outcome.events += 1
            if not confirmed:
                outcome.false_unsafe = True
                outcome.notes.append(
                    f"event {event}: oracle force {force[i]:.9g} N, admissible "
                    f"{admissible(wrench, w)}"
                )
    return outcome
