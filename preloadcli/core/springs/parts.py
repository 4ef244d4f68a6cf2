"""The parts (a helical torsion spring, a leaf, a notch) and their properties in a material:
rate, stress per torque, strengths, validity."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from preloadcli.vocabulary import SpringKind

from .formulas import (
    HELICAL_INDEX_RANGE,
    LEAF_SLENDERNESS,
    NOTCH_RATIO_RANGE,
    curvature_factor_inner,
    helical_active_turns,
    helical_rate,
    leaf_rate,
    notch_compliance,
    notch_stress_concentration,
    wire_tensile_strength,
)
from .materials import Material


@dataclass(frozen=True)
class HelicalTorsion:
    """A helical torsion spring of round wire: ``wire`` d, ``coil_diameter`` D (mean),
    ``body_turns`` N_b, ``legs`` l1 + l2 [m], the ``arbor`` it winds onto [m] (0: none) and
    the rate formula."""

    wire: float
    coil_diameter: float
    body_turns: float
    legs: float = 0.0
    arbor: float = 0.0
    empirical_rate: bool = True


@dataclass(frozen=True)
class Leaf:
    """A blade flexure: ``length`` L, ``thickness`` t, ``width`` b [m]."""

    length: float
    thickness: float
    width: float


@dataclass(frozen=True)
class Notch:
    """A right circular notch hinge: ``radius`` R, least ``thickness`` t, ``width`` b [m]."""

    radius: float
    thickness: float
    width: float


Part = HelicalTorsion | Leaf | Notch


@dataclass(frozen=True)
class PartProperties:
    """What a part is as a spring.

    Attributes
    ----------
    kind : SpringKind
    rate : float
        [N m/rad].
    stress_per_torque : float
        Largest stress per joint torque [Pa/(N m)] (with the curvature or concentration factor).
    yield_strength : float
        Static strength the stress is compared with [Pa].
    tensile_strength : float or None
        [Pa] (the Goodman line's end).
    endurance : float or None
        Fully reversed endurance limit [Pa] (None: no fatigue data).
    mass : float or None
        [kg] of the elastic part (the coil body and legs; the blade; the notch's block of
        length 2R), None without a density.
    factor : float
        ``K_i`` (helical) or ``K_t`` (notch); 1 for a leaf [-].
    """

    kind: SpringKind
    rate: float
    stress_per_torque: float
    yield_strength: float
    tensile_strength: float | None
    endurance: float | None
    mass: float | None
    factor: float
    part: Part
    material: Material


class PartError(ValueError):
    """A part or material the formulas cannot take; ``field`` names the spec field."""

    def __init__(self, field: str, message: str) -> None:
        super().__init__(message)
        self.field = field


def properties(part: Part, material: Material) -> PartProperties:
    """The part as a spring: rate, stress per torque, strengths, mass.

    Raises
    ------
    PartError
        Dimensions outside a formula's validity, or a material without a needed value; its
        ``field`` names the part's or the material's field.
    """
    e = material.youngs_modulus
    if isinstance(part, HelicalTorsion):
        d, big_d = part.wire, part.coil_diameter
        index = big_d / d
        low, high = HELICAL_INDEX_RANGE
        if not low <= index <= high:
            raise PartError(
                "coil_diameter",
                f"spring index D/d = {index:.3g} is outside {low:g}..{high:g} (D the mean coil "
                "diameter, d the wire)",
            )
        if part.arbor and part.arbor >= big_d - d:
            raise PartError(
                "arbor",
                f"arbor {part.arbor * 1e3:g} mm does not fit the coil's inside diameter "
                f"{(big_d - d) * 1e3:g} mm",
            )
        wire = material.wire
        if wire is not None:
            lo, hi = wire.diameters
            if not lo * (1 - 1e-9) <= d <= hi * (1 + 1e-9):
                raise PartError(
                    "wire",
                    f"wire {d * 1e3:g} mm is outside the {lo * 1e3:g}..{hi * 1e3:g} mm range of "
                    f"{material.name}'s strength {'table' if wire.table else 'fit'}",
                )
            sut: float | None = float(wire_tensile_strength(d, wire))
            assert sut is not None
            sy = wire.yield_ratio * sut  # Shigley Eq. 10-57
            sr = wire.repeated_fatigue_ratio * sut  # Shigley Table 10-10
            se: float | None = (sr / 2) / (1 - sr / (2 * sut))  # Goodman, zero-to-max -> reversed
        else:
            sy, sut, se = _strengths(material)
        na = float(helical_active_turns(part.body_turns, big_d, part.legs))
        rate = float(helical_rate(d, big_d, na, e, empirical=part.empirical_rate))
        ki = float(curvature_factor_inner(index))
        per_torque = ki * 32 / (np.pi * d**3)  # Shigley Eq. 10-44
        wire_length = np.pi * big_d * part.body_turns + part.legs
        volume = np.pi * d**2 / 4 * wire_length
        return _props(
            SpringKind.helical_torsion, rate, per_torque, sy, sut, se, volume, ki, part, material
        )
    if isinstance(part, Leaf):
        if part.length < LEAF_SLENDERNESS * part.thickness:
            raise PartError(
                "length",
                f"L/t = {part.length / part.thickness:.3g} is below {LEAF_SLENDERNESS:g}: not a "
                "slender blade",
            )
        if part.width < part.thickness:
            raise PartError(
                "width",
                "a leaf's width must be at least its thickness (it bends about its thin axis)",
            )
        sy, sut, se = _strengths(material)
        rate = float(leaf_rate(e, part.width, part.thickness, part.length))
        per_torque = 6 / (part.width * part.thickness**2)  # sigma = 6 M/(b t^2) = E t theta/(2 L)
        volume = part.length * part.thickness * part.width
        return _props(SpringKind.leaf, rate, per_torque, sy, sut, se, volume, 1.0, part, material)
    ratio = part.thickness / part.radius
    low, high = NOTCH_RATIO_RANGE
    if not low <= ratio <= high:
        raise PartError(
            "thickness", f"t/R = {ratio:.3g} is outside {low:g}..{high:g} for a notch hinge"
        )
    sy, sut, se = _strengths(material)
    rate = 1.0 / float(notch_compliance(e, part.width, part.thickness, part.radius))
    kt = float(notch_stress_concentration(part.thickness, part.radius))
    per_torque = kt * 6 / (part.width * part.thickness**2)
    volume = 2 * part.radius * (part.thickness + 2 * part.radius * (1 - np.pi / 4)) * part.width
    return _props(SpringKind.notch, rate, per_torque, sy, sut, se, volume, kt, part, material)


def _strengths(material: Material) -> tuple[float, float | None, float | None]:
    """Static strength, tensile strength and endurance of a material given by its values."""
    static = material.yield_strength or material.tensile_strength
    if static is None:
        raise PartError(
            "material", f"material {material.name}: give yield_strength or tensile_strength"
        )
    return static, material.tensile_strength, material.fatigue_strength


def _props(
    kind: SpringKind,
    rate: float,
    per_torque: float,
    sy: float,
    sut: float | None,
    se: float | None,
    volume: float,
    factor: float,
    part: Part,
    material: Material,
) -> PartProperties:
    mass = None if material.density is None else float(volume * material.density)
    return PartProperties(
        kind, rate, float(per_torque), float(sy), sut, se, mass, factor, part, material
    )
