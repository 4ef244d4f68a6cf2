"""``preload solve``: the paper's algorithm (Sec. 4, Eq. 31) and the exact robust minimum.

The methods themselves: :mod:`.paper_design` (Sec. 4) and :mod:`.robust_design` (the exact
robust minimum); their result: :mod:`.solve_results`. This module chooses the method and
certifies its design.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

from preloadcli.analysis.certification import (
    budget_of,
    certify_design,
    design_certified,
    sample_tolerances,
    tolerances_of,
)
from preloadcli.analysis.evaluation import (
    check_limits,
    evaluate_design_fast,
)
from preloadcli.analysis.model import (
    describe_pose,
    robot_of,
    task_with_boundary,
)
from preloadcli.analysis.paper_design import solve_paper
from preloadcli.analysis.robust_design import paper_method_needs_square, solve_robust
from preloadcli.analysis.solve_results import SolveResult
from preloadcli.analysis.verdict import tolerance_robots
from preloadcli.core.certifier_problem import Budget
from preloadcli.core.certifier_settings import SETTINGS
from preloadcli.core.robot import (
    FloatArray,
)
from preloadcli.errors import InfeasibleError, SolverError, SpecError
from preloadcli.solvers.certified import CertifiedDesign, InfeasibleRows
from preloadcli.solvers.robust import (
    BUILD_ROUNDING,
    PRELOAD_DECIMALS,
    energy,
)
from preloadcli.spec import LoadedSpec
from preloadcli.vocabulary import Method, Objective, PsiMode, TaskKind


def solve(
    loaded: LoadedSpec,
    *,
    method: Method | str | None = None,
    objective: Objective | str | None = None,
    psi_mode: PsiMode | str | None = None,
    steps: int | None = None,
    certify: bool = True,
    budget: Budget | None = None,
    tolerance_samples: int | None = None,
    seed: int = 0,
) -> SolveResult:
    """Required preloads and the margins of that design, by the spec's (or the given) method.

    Parameters
    ----------
    loaded : LoadedSpec
        The spec and the folder its relative file names refer to.
    method : {"robust", "paper"}, optional
        Overrides the spec's ``method``.
    objective : {"energy", "max_torque", "sum"}, optional
        Overrides the spec's ``objective`` (robust method).
    psi_mode, steps : optional
        The paper method's psi mode and Euler steps (see :func:`solve_paper`).
    certify : bool
        Certify the design over the continuous task and the spec's tolerances: the robust
        method refines its sampled optimum into a certified one (:func:`certified`), the
        paper method's design is certified as it is. False: the sampled design only.
    budget : Budget, optional
        The certifier's budgets (default: ``analysis.certify``).
    tolerance_samples : int, optional
        Also check the solved design on this many manufactured robots drawn within the
        tolerances (seeded by ``seed``); default
        (:func:`~preloadcli.analysis.verdict.tolerance_robots`): ``analysis.tolerance_samples``
        for a sampled verdict (``certify=False``) of a spec with tolerances, else none. Any of
        them in backlash fails the design.
    seed : int
        Seed of those manufactured robots.

    Raises
    ------
    SpecError
        Bad input, or an option that does not apply to the method.
    InfeasibleError
        Robust method: no preload meets every constraint (the message names the conflict).
    """
    if loaded.spec.springs.size is not None:  # size the part with the preloads

        def solve_as_given(candidate: LoadedSpec, certifies: bool) -> SolveResult:
            return solve(
                candidate,
                method=method,
                objective=objective,
                psi_mode=psi_mode,
                steps=steps,
                certify=certifies,
                budget=budget if certifies else None,
                tolerance_samples=tolerance_samples,
                seed=seed,
            )

        return _solve_sized(loaded, solve_as_given, certify)
    spec = loaded.spec
    result = _sampled_design(loaded, method, objective, psi_mode, steps)
    if certify:
        result = certified(loaded, result, budget)
    robots = tolerance_robots(spec, certify=certify, requested=tolerance_samples)
    if robots:
        sample = sample_tolerances(loaded, result.preloads, result.home_pose, robots, seed)
        result = dataclasses.replace(result, tolerance_sample=sample)
    return result


def _sampled_design(
    loaded: LoadedSpec,
    method: Method | str | None,
    objective: Objective | str | None,
    psi_mode: PsiMode | str | None,
    steps: int | None,
) -> SolveResult:
    """The sampled design by the spec's (or the given) method, before any certification."""
    spec = loaded.spec
    chosen = spec.method if method is None else Method.parse(method, "method")
    if chosen is Method.paper:
        refused = paper_method_needs_square(spec)
        if refused:
            raise SpecError(f"method paper: {refused}")
        return solve_paper(loaded, psi_mode=psi_mode, steps=steps)
    if (psi_mode or spec.analysis.psi_mode) == PsiMode.integrated:
        raise SpecError(
            "psi mode integrated: the diagnostic applies to method paper only (choose method paper)"
        )
    return solve_robust(loaded, objective=objective)


def _solve_sized(
    loaded: LoadedSpec, solve_as_given: Callable[[LoadedSpec, bool], SolveResult], certify: bool
) -> SolveResult:
    """The solve of a spec that sizes its spring part (``springs.size``): the part sized with
    each candidate's sampled design (:func:`~preloadcli.analysis.sizing.size_springs`), then the
    sized spec solved (certified if ``certify``), the sizing's note first.

    ``solve_as_given(spec, certify)`` solves a spec with the options the solve was given.
    """
    from preloadcli.analysis.sizing import size_springs

    sized, sizing = size_springs(loaded, lambda candidate: solve_as_given(candidate, False))
    result = solve_as_given(sized, certify)
    return dataclasses.replace(result, notes=(sizing.note, *result.notes))


def certified(loaded: LoadedSpec, result: SolveResult, budget: Budget | None = None) -> SolveResult:
    """A solve's design certified over the continuous task and the tolerances.

    Robust method: the sampled optimum is refined into preloads whose constraints hold over
    boxes covering the whole task and every robot within tolerance
    (:func:`~preloadcli.analysis.certification.design_certified`), then re-evaluated at the
    samples and verified by the certifier. Paper method: its design is certified as it is.

    Raises
    ------
    InfeasibleError
        No certified design exists within the certified design's trust region.
    """
    spec = loaded.spec
    budget = budget or budget_of(spec)  # one deadline for the refinement and the proof
    worst = int(np.argmin(result.evaluation.min_actuator_force))
    if result.method != Method.robust or result.robust is None:
        certificate = certify_design(
            loaded,
            result.preloads,
            result.home_pose,
            budget=budget,
            worst_pose=result.evaluation.worst_pose[worst],
            torque_range=(
                result.evaluation.spring_torque_min,
                result.evaluation.spring_torque_max,
            ),
        )
        return dataclasses.replace(result, certification=certificate)
    objective = result.robust.objective
    design = _refined_design(loaded, result, objective, budget)
    task, poses, grid_size = task_with_boundary(loaded, "solve")
    evaluation = evaluate_design_fast(
        spec,
        poses,
        result.home_pose,
        result.psi_home,
        design.preloads,
        ordered=task.kind == TaskKind.path,
        times=task.times,
    )
    worst = int(np.argmin(evaluation.min_actuator_force))
    if design.exhausted == "interrupted":  # Ctrl-C: the proof ends at once, undecided
        budget = dataclasses.replace(budget, interrupted=True)
    certificate = certify_design(
        loaded,
        design.preloads,
        result.home_pose,
        budget=budget,
        worst_pose=evaluation.worst_pose[worst],
        cover=design,
        torque_range=(evaluation.spring_torque_min, evaluation.spring_torque_max),
    )
    robust = dataclasses.replace(
        result.robust, energy=energy(design.preloads, result.stiffness), preloads=design.preloads
    )
    toleranced = tolerances_of(spec).count > 0
    nominal = _nominal_design(loaded, result, objective, budget) if toleranced else None
    return dataclasses.replace(
        result,
        preloads=design.preloads,
        assembly_angles=design.preloads / result.stiffness,
        evaluation=evaluation,
        limits=check_limits(
            spec,
            evaluation,
            preloads=design.preloads,
            home_pose=result.home_pose,
            ordered=task.kind == TaskKind.path,
        ),
        robust=robust,
        certification=certificate,
        sampled_preloads=result.preloads,
        certified_design=design,
        nominal_preloads=nominal,
    )


def _refined_design(
    loaded: LoadedSpec, result: SolveResult, objective: str, budget: Budget
) -> CertifiedDesign:
    """The robust method's sampled optimum refined into a certified design, as printed.

    Raises
    ------
    InfeasibleError
        No certified design exists within the certified design's trust region.
    SolverError
        The certified design could not be found (a box gives no rows at the smallest width,
        or the solvers failed).
    """
    try:
        design = design_certified(
            loaded,
            result.preloads,
            result.home_pose,
            objective,
            budget=budget,
            rounding=BUILD_ROUNDING,
        )
    except InfeasibleRows:
        raise InfeasibleError(
            "no design is certified over the continuous task (and the tolerances) within "
            f"{SETTINGS.max_trust:g} times the sampled optimum's assembly angles; the sampled "
            "optimum is "
            f"{', '.join(f'{v:.6f}' for v in result.preloads)} N m (solved without certification)"
            + _why_uncertifiable(loaded, result, budget)
        ) from None
    except SolverError as error:
        raise SolverError(f"the certified design could not be found: {error}") from None
    return dataclasses.replace(  # the design as printed (its rows allow the rounding)
        design, preloads=np.round(design.preloads, PRELOAD_DECIMALS)
    )


def _nominal_design(
    loaded: LoadedSpec,
    result: SolveResult,
    objective: str,
    budget: Budget,
) -> FloatArray | None:
    """The nominal robot's certified design (the spec without its tolerances), refined from
    the same sampled optimum within what is left of the budget; None when it is not found
    (the price of the tolerances is then not reported)."""
    nominal = dataclasses.replace(
        loaded, spec=loaded.spec.model_copy(update={"tolerances": type(loaded.spec.tolerances)()})
    )
    try:
        design = design_certified(
            nominal,
            result.preloads,
            result.home_pose,
            objective,
            budget=budget,
            rounding=BUILD_ROUNDING,
        )
    except (InfeasibleRows, SolverError):
        return None
    if design.exhausted or not design.complete:
        return None
    return np.round(design.preloads, PRELOAD_DECIMALS)


def _why_uncertifiable(loaded: LoadedSpec, result: SolveResult, budget: Budget | None) -> str:
    """What the certifier finds in the sampled optimum (a singularity between the samples, or
    where it has backlash), to explain why no design is certified; "" when it finds nothing."""
    certificate = certify_design(loaded, result.preloads, result.home_pose, budget=budget)
    found = certificate.certificate
    unit = robot_of(loaded.spec).architecture.effort_unit
    if found.singular is not None:
        return f"; det J changes sign near {describe_pose(found.singular)}: a singularity"
    if found.counterexample is not None:
        example = found.counterexample
        cause = certificate.cause
        between = cause is None or cause.at_sample is None
        where = "between its samples" if between else "under the tolerances"
        said = "" if cause is None else f" ({cause.text})"
        return (
            f"; {where} the sampled optimum has actuator {example.actuator} at "
            f"{example.force:.6g} {unit} at {describe_pose(example.pose)}{said}"
        )
    return ""
