"""The verdict on a design: the one rule that decides pass or fail.

``solve``, ``check``, ``batch``, the reports' ``passed`` field and the exit codes all take their
verdict from :func:`judge`, so that they cannot disagree: a design passes when it is
backlash-free (every actuator force stays at or above ``-epsilon`` at every pose, under every
admissible wrench and every listed case) **and** it meets the spec's design limits (the force
margin and the spring torque limits), and, where a certificate was asked for, it is certified.

Every evaluation a command made counts, not only the nominal robot's at its sampled poses: a
manufactured robot drawn within the tolerances (``--tolerance-samples``) that falls below
``-epsilon + limits.margin``, or a sampled admissible wrench (``--monte-carlo``) that puts an
actuator below ``-epsilon``, fails the design as a listed wrench case does. No command passes
what one of its evaluations found failing.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from preloadcli.analysis.model import FORCE_TOLERANCE
from preloadcli.vocabulary import FailureReason, VerdictScope

if TYPE_CHECKING:
    from preloadcli.analysis.certification import CertificationResult, ToleranceSample
    from preloadcli.analysis.evaluation import Evaluation, LimitsCheck
    from preloadcli.analysis.verification import MonteCarloResult
    from preloadcli.spec import Spec

__all__ = ["DesignVerdict", "Judged", "judge", "tolerance_robots"]


def tolerance_robots(spec: Spec, *, certify: bool, requested: int | None = None) -> int:
    """How many manufactured robots a verdict draws within the spec's tolerances.

    ``requested`` (``--tolerance-samples N``) where given; else, for a sampled verdict
    (``--no-certify``) of a spec with tolerances, ``analysis.tolerance_samples``, so that a
    sampled verdict honours the tolerances too; else none (a certificate covers every robot
    within the tolerances, and without tolerances there is only the nominal robot).
    """
    if requested is not None:
        return requested
    toleranced = bool(spec.tolerances.model_dump(exclude_defaults=True))
    if certify or not toleranced:
        return 0
    return spec.analysis.tolerance_samples


@dataclass(frozen=True)
class DesignVerdict:
    """Whether a design passes, and why not.

    Attributes
    ----------
    backlash_free : bool
        Every actuator force stays at or above ``-epsilon`` over the task, under every
        admissible wrench and every wrench of ``wrench.cases``.
    limits_met : bool
        The design meets ``limits.margin`` and the spring torque limits.
    certified : bool or None
        The certificate's outcome where one was asked for; None where none was.
    failing_actuators : tuple of int
        Actuators (1-based) whose force can fall below ``-epsilon``.
    min_margin_with_cases : float
        The smallest actuator force over the task, under the worst admissible wrench and under
        every listed case, plus ``epsilon`` [N]: negative where backlash is possible.
    reasons : tuple of str
        Why the design does not pass, one line each; empty when it passes. A margin short of
        the default ``limits.margin`` of 0 is backlash and said once, as backlash.
    reason_kinds : tuple of FailureReason
        What each of ``reasons`` is, in the same order.
    tolerance_robots_failing : int or None
        Of the manufactured robots drawn within the tolerances, how many fall below
        ``-epsilon + limits.margin`` somewhere on the sampled task; None where none were drawn.
    monte_carlo_backlash_free : bool or None
        No sampled admissible wrench put an actuator below ``-epsilon``; None without
        ``--monte-carlo``.
    """

    backlash_free: bool
    limits_met: bool
    certified: bool | None
    failing_actuators: tuple[int, ...]
    min_margin_with_cases: float
    reasons: tuple[str, ...]
    tolerance_robots_failing: int | None = None
    monte_carlo_backlash_free: bool | None = None
    reason_kinds: tuple[FailureReason, ...] = ()

    @property
    def passed(self) -> bool:
        """Backlash-free, within every limit, not refused by a certificate, and no sampled
        manufactured robot or sampled wrench found failing."""
        return (
            self.backlash_free
            and self.limits_met
            and self.certified is not False
            and not self.tolerance_robots_failing
            and self.monte_carlo_backlash_free is not False
        )

    @property
    def exit_code(self) -> int:
        """0 when the design passes, 1 when it does not."""
        return 0 if self.passed else 1

    @property
    def summary(self) -> str:
        """One line: the reasons, or that the design passes."""
        if self.passed:
            return "backlash-free and within the limits"
        return "; ".join(self.reasons)


def judge(
    evaluation: Evaluation,
    limits: LimitsCheck,
    *,
    certified: bool | None = None,
    effort_unit: str = "N",
    tolerance_sample: ToleranceSample | None = None,
    monte_carlo: MonteCarloResult | None = None,
) -> DesignVerdict:
    """The verdict on a mounted design from its margins and its design limits.

    Parameters
    ----------
    evaluation : Evaluation
        The margins of the design over the task (closed-form worst case and the cases).
    limits : LimitsCheck
        The spec's design limits at the design.
    certified : bool, optional
        The outcome of a certificate, where one was computed: False fails the design.
    effort_unit : str
        The unit of the actuator efforts in the reasons: "N" or "N m".
    tolerance_sample : ToleranceSample, optional
        Manufactured robots drawn within the tolerances and checked at the sampled poses: any
        of them below ``-epsilon + limits.margin`` fails the design.
    monte_carlo : MonteCarloResult, optional
        Admissible wrenches sampled at every pose: any actuator force below ``-epsilon`` fails
        the design.

    Returns
    -------
    DesignVerdict
        ``passed`` is the exit-0 verdict of ``solve``, ``check`` and ``batch``.
    """
    lowest = min(
        [float(np.min(evaluation.min_actuator_force))]
        + [float(np.min(case.min_force)) for case in evaluation.cases]
    )
    below = _below_monte_carlo_floor(evaluation, monte_carlo)
    found = _failure_reasons(evaluation, limits, certified, effort_unit, tolerance_sample, below)
    return DesignVerdict(
        backlash_free=evaluation.backlash_free,
        limits_met=limits.ok,
        certified=certified,
        failing_actuators=tuple(evaluation.failing_actuators),
        min_margin_with_cases=lowest + float(evaluation.epsilon),
        reasons=tuple(text for _, text in found),
        tolerance_robots_failing=None
        if tolerance_sample is None
        else int(tolerance_sample.failing),
        monte_carlo_backlash_free=None if below is None else not below,
        reason_kinds=tuple(kind for kind, _ in found),
    )


def _below_monte_carlo_floor(
    evaluation: Evaluation, monte_carlo: MonteCarloResult | None
) -> list[int] | None:
    """The actuators (1-based) that a sampled admissible wrench put below ``-epsilon`` (with
    the force tolerance); None without Monte Carlo wrenches."""
    if monte_carlo is None:
        return None
    epsilon = float(evaluation.epsilon)
    floor = -epsilon - FORCE_TOLERANCE * max(1.0, epsilon)
    lowest = monte_carlo.lowest_force
    return [i + 1 for i in range(lowest.size) if lowest[i] < floor]


def _failure_reasons(
    evaluation: Evaluation,
    limits: LimitsCheck,
    certified: bool | None,
    effort_unit: str,
    tolerance_sample: ToleranceSample | None,
    below_floor: list[int] | None,
) -> list[tuple[FailureReason, str]]:
    """Why a design does not pass, each reason with its kind, in the order of :func:`judge`."""
    found: list[tuple[FailureReason, str]] = []

    def say(kind: FailureReason, text: str) -> None:
        found.append((kind, text))

    if not evaluation.backlash_free:
        actuators = ", ".join(str(i) for i in evaluation.failing_actuators)
        say(
            FailureReason.backlash,
            f"backlash possible: actuator(s) {actuators} fall below -epsilon",
        )
    if not limits.meets_margin and (evaluation.backlash_free or limits.margin > 0):
        say(
            FailureReason.margin,
            f"margin {limits.min_margin:.6g} {effort_unit} is below the required limits.margin "
            f"{limits.margin:g} {effort_unit}",
        )
    if not limits.meets_torque_limits:
        say(
            FailureReason.spring_torque,
            "a spring torque leaves limits.min_spring_torque / limits.max_spring_torque",
        )
    if tolerance_sample is not None and tolerance_sample.failing:
        below = "have backlash" if limits.margin <= 0 else "fall short of limits.margin"
        say(
            FailureReason.tolerances,
            f"{int(tolerance_sample.failing)} of {tolerance_sample.robots} manufactured robots "
            f"drawn within the tolerances can {below} at the sampled poses (worst margin "
            f"{tolerance_sample.worst_margin:.6g} {effort_unit})",
        )
    if below_floor and evaluation.backlash_free:  # else said above, as backlash
        say(
            FailureReason.monte_carlo,
            f"backlash found by Monte Carlo: a sampled admissible wrench puts actuator(s) "
            f"{', '.join(str(i) for i in below_floor)} below -epsilon",
        )
    if not limits.meets_travel_limits:
        say(
            FailureReason.spring_travel,
            "a spring's travel over the task exceeds limits.max_spring_travel",
        )
    if not limits.meets_assembly_limits:
        say(FailureReason.assembly_angle, "an assembly angle exceeds limits.max_assembly_angle")
    if limits.springs is not None:
        for text in limits.springs.reasons:
            say(FailureReason.spring_part, text)
    if certified is False and not found:  # a sampled failure already says why
        say(
            FailureReason.not_certified,
            "not certified over the continuous task (see the certificate)",
        )
    return found


class Judged:
    """The verdict of a result of ``solve`` or ``check`` (a base of both): its margins, its
    limits, its certificate where one was computed, and its sampled manufactured robots and
    sampled wrenches where drawn, judged once by :func:`judge`."""

    spec: Spec
    evaluation: Evaluation
    limits: LimitsCheck
    certification: CertificationResult | None
    tolerance_sample: ToleranceSample | None

    @property
    def verdict(self) -> DesignVerdict:
        """What every command, the batch, the sweep and the reports give."""
        from preloadcli.analysis.model import robot_of

        certified = None if self.certification is None else self.certification.certified
        unit = robot_of(self.spec).architecture.effort_unit
        return judge(
            self.evaluation,
            self.limits,
            certified=certified,
            effort_unit=unit,
            tolerance_sample=self.tolerance_sample,
            monte_carlo=getattr(self, "monte_carlo", None),  # check's --monte-carlo only
        )

    @property
    def verdict_scope(self) -> VerdictScope:
        """What the verdict covers: certified (a certificate over the continuous task and the
        tolerances was computed) or sampled (the sampled poses, and the sampled manufactured
        robots where drawn)."""
        return VerdictScope.sampled if self.certification is None else VerdictScope.certified

    @property
    def passed(self) -> bool:
        """Backlash-free and within every design limit at the sampled poses (also of every
        sampled manufactured robot and under every sampled wrench), and certified over the
        continuous task where a certificate was computed: the exit-0 verdict."""
        return self.verdict.passed
