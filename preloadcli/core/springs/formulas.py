"""The formulas of each kind: a helical torsion spring's rate, curvature factor, active turns and
coil under wind-up; a leaf flexure's rate and pivot; a circular notch hinge's compliance and
stress concentration. Their sources are in the package's docstring."""

from __future__ import annotations

import numpy as np

from ..robot import FloatArray
from .materials import WireStrength

GAMMA_END_MOMENT = 0.7346
"""Howell's characteristic radius factor of a cantilever under a pure end moment [-]."""


HELICAL_INDEX_RANGE = (3.0, 20.0)
"""Spring index ``C = D/d`` the helical formulas accept (our bound: the curved-beam factor is
derived for C > 1; spring makers coil about 4 to 16)."""


LEAF_SLENDERNESS = 10.0
"""A leaf's ``L/t`` must be at least this (slender-beam theory)."""


NOTCH_RATIO_RANGE = (0.02, 2.0)
"""``t/R`` a notch hinge's closed form accepts."""


def wire_tensile_strength(d: FloatArray | float, wire: WireStrength) -> FloatArray:
    """Minimum tensile strength of spring wire [Pa]: ``S_ut = A/d^m`` (Shigley Eq. 10-14), or
    the wire's printed table (rows interpolated linearly; bands a step each).

    Parameters
    ----------
    d : array_like
        Wire diameter [m], within ``wire.diameters`` for a table.
    wire : WireStrength
        The wire's constants or table.
    """
    diameter = np.asarray(d, dtype=np.float64)
    if wire.table is None:
        return wire.a / diameter**wire.m  # Shigley Eq. 10-14
    sizes = np.array([row[0] for row in wire.table])
    strengths = np.array([row[1] for row in wire.table])
    if wire.bands:  # the band (previous size, size] holding d
        index = np.searchsorted(sizes * (1 + 1e-9), diameter, side="left")
        return strengths[np.minimum(index, len(sizes) - 1)]
    return np.interp(diameter, sizes, strengths)


def curvature_factor_inner(index: FloatArray | float) -> FloatArray:
    """Bending stress correction of the inner fibre of a coil ``K_i`` [-] (Shigley Eq. 10-43).

    Parameters
    ----------
    index : array_like
        Spring index ``C = D/d`` [-].
    """
    c = np.asarray(index, dtype=np.float64)
    return (4 * c**2 - c - 1) / (4 * c * (c - 1))  # Shigley Eq. 10-43


def helical_active_turns(
    body_turns: FloatArray | float, mean_diameter: FloatArray | float, legs: FloatArray | float
) -> FloatArray:
    """Equivalent active turns with the legs' bending, ``N_a = N_b + (l1 + l2)/(3 pi D)`` [-].

    Parameters
    ----------
    body_turns : array_like
        ``N_b`` [-].
    mean_diameter : array_like
        ``D`` [m].
    legs : array_like
        ``l1 + l2``, the two straight legs' lengths together [m].
    """
    return np.asarray(body_turns) + np.asarray(legs) / (3 * np.pi * np.asarray(mean_diameter))


def helical_rate(
    wire: FloatArray | float,
    mean_diameter: FloatArray | float,
    active_turns: FloatArray | float,
    youngs_modulus: float,
    *,
    empirical: bool = False,
) -> FloatArray:
    """Rate of a helical torsion spring [N m/rad].

    Parameters
    ----------
    wire, mean_diameter : array_like
        ``d`` and ``D`` [m].
    active_turns : array_like
        ``N_a`` (:func:`helical_active_turns`) [-].
    youngs_modulus : float
        ``E`` [Pa].
    empirical : bool
        Shigley's ``d^4 E/(10.8 D N_a)`` per turn (Eq. 10-52, friction included) instead of the
        beam-theory ``d^4 E/(64 D N_a)`` per radian (Eq. 10-51, EN 13906-3).
    """
    d = np.asarray(wire, dtype=np.float64)
    stiffness = d**4 * youngs_modulus / np.asarray(mean_diameter) / np.asarray(active_turns)
    if empirical:
        return stiffness / (10.8 * 2 * np.pi)  # Shigley Eq. 10-52, per turn -> per radian
    return stiffness / 64.0  # Shigley Eq. 10-51


def coil_diameter_under_windup(
    mean_diameter: FloatArray | float, body_turns: FloatArray | float, turns: FloatArray | float
) -> FloatArray:
    """Mean coil diameter wound ``turns`` tighter, ``D' = N_b D/(N_b + turns)`` [m]
    (Shigley Eq. 10-53)."""
    nb = np.asarray(body_turns, dtype=np.float64)
    return nb * np.asarray(mean_diameter) / (nb + np.asarray(turns))  # Shigley Eq. 10-53


def leaf_rate(
    youngs_modulus: float,
    width: FloatArray | float,
    thickness: FloatArray | float,
    length: FloatArray | float,
) -> FloatArray:
    """Rate of a blade flexure under an end moment, ``E b t^3/(12 L)`` [N m/rad]."""
    return (
        youngs_modulus * np.asarray(width) * np.asarray(thickness) ** 3 / (12 * np.asarray(length))
    )


def leaf_tip_deviation(length: FloatArray | float, angle: FloatArray | float) -> FloatArray:
    """How far the tip of a blade bent by an end moment to ``angle`` lies off the circle about
    the blade's middle [m].

    The pure-moment elastica is an arc: tip ``(L sin a/a, L (1 - cos a)/a)``; a pin at ``L/2``
    would put it at ``(L/2 + L/2 cos a, L/2 sin a)``. Their distance is the rotation centre's
    error a designer who draws a pin makes.
    """
    length_ = np.asarray(length, dtype=np.float64)
    a = np.abs(np.asarray(angle, dtype=np.float64))
    safe = np.where(a > 1e-9, a, 1.0)
    sinc = np.where(a > 1e-9, np.sin(a) / safe, 1.0 - a**2 / 6)
    cosc = np.where(a > 1e-9, (1 - np.cos(a)) / safe, a / 2)
    x = length_ * sinc - length_ / 2 * (1 + np.cos(a))
    y = length_ * cosc - length_ / 2 * np.sin(a)
    return np.hypot(x, y)


def notch_compliance(
    youngs_modulus: float,
    width: FloatArray | float,
    thickness: FloatArray | float,
    radius: FloatArray | float,
) -> FloatArray:
    """Rotational compliance ``theta/M`` of a right circular notch hinge [rad/(N m)].

    The exact integral ``(12/(E b)) int_{-R}^{R} dx/h(x)^3`` of the section
    ``h = t + 2 (R - sqrt(R^2 - x^2))`` (Paros & Weisbord 1965; Lobontiu 2002, Ch. 2). With
    ``x = R sin phi``, ``h = a - c cos phi`` (``a = t + 2R``, ``c = 2R``) and the integral is
    ``R (a I_3 - I_2)/c`` where ``I_n = int_{-pi/2}^{pi/2} dphi/(a - c cos phi)^n`` follow from
    ``I_1`` by the reduction ``(n-1)(a^2-c^2) I_n = 2c/a^(n-1) + (2n-3) a I_(n-1) - (n-2) I_(n-2)``.

    Parameters
    ----------
    youngs_modulus : float
        ``E`` [Pa].
    width, thickness, radius : array_like
        ``b``, the least thickness ``t`` and the notch radius ``R`` [m].
    """
    b = np.asarray(width, dtype=np.float64)
    t = np.asarray(thickness, dtype=np.float64)
    r = np.asarray(radius, dtype=np.float64)
    a, c = t + 2 * r, 2 * r
    w2 = a**2 - c**2  # t^2 + 4 R t > 0
    w = np.sqrt(w2)
    i1 = 4 / w * np.arctan(np.sqrt((a + c) / (a - c)))  # tan(phi/2) from -1 to 1
    i2 = (2 * c / a + a * i1) / w2
    i3 = (2 * c / a**2 + 3 * a * i2 - i1) / (2 * w2)
    integral = r * (a * i3 - i2) / c
    return 12 / (youngs_modulus * b) * integral


def notch_stress_concentration(
    thickness: FloatArray | float, radius: FloatArray | float
) -> FloatArray:
    """Bending stress concentration of a circular notch hinge ``K_t = (1 + t/(2R))^(9/20)`` [-]
    (S. T. Smith, Flexures, 2000, after Pilkey; an approximation)."""
    return (1 + np.asarray(thickness) / (2 * np.asarray(radius))) ** (9 / 20)
