"""Real springs for the passive joints: helical torsion springs, leaf flexures, notch hinges.

The paper (Wei & Simaan 2010) ends a design at an ideal linear spring: a rate ``K_S``, a preload
torque and an assembly angle (Eq. 21). This module turns a part (a wire, a blade, a notch) and
its material into that rate and into the limits of the part over the torques the task gives it:

* the rate [N m/rad] that replaces ``springs.stiffness``;
* the stress per unit torque [Pa/(N m)] (every kind here is linear: its largest stress is a
  fixed multiple of the joint torque);
* the static strength, the tensile strength and the fully reversed endurance limit of the
  material as made into the part (for spring wire a function of its diameter);
* the limits over a task from the per-spring torque range ``[lo, hi]`` (:func:`part_limits`),
  and the torque interval that implies all of them (:func:`certified_torque_box`), so that a
  certifier proving the torques within that interval certifies the part.

Formulas and their sources (cited again at the lines that implement them):

* helical torsion spring: Shigley's Mechanical Engineering Design (Budynas & Nisbett, 9th ed.,
  Sec. 10-12): the inner-fibre curvature factor ``K_i = (4C^2 - C - 1)/(4C(C - 1))``
  (Eq. 10-43), the stress ``sigma = K_i 32 M/(pi d^3)`` (Eq. 10-44), the active turns with the
  legs ``N_a = N_b + (l1 + l2)/(3 pi D)`` (Eq. 10-47), the rate ``k = d^4 E/(64 D N_a)`` [per
  radian] of beam theory (Eq. 10-51; the same as EN 13906-3) or Shigley's empirical
  ``d^4 E/(10.8 D N_a)`` per turn (Eq. 10-52, which accounts for the friction between the coils
  and the arbor), the coil diameter under wind-up ``D' = N_b D/(N_b + n_turns)`` (Eq. 10-53);
  the wire's tensile strength ``S_ut = A/d^m`` with Table 10-4's constants, the bending yield
  strength of torsion springs ``S_y = 0.78 S_ut`` (music wire and cold-drawn carbon steel),
  ``0.87 S_ut`` (oil-tempered and low-alloy), ``0.61 S_ut`` (austenitic stainless) (Eq. 10-57),
  and the repeated-bending fatigue strength ``S_r = 0.50 S_ut`` at 1e6 cycles, unpeened
  (Table 10-10), made fully reversed on the Goodman line ``S_e = (S_r/2)/(1 - S_r/(2 S_ut))``.
  EN 10270 wires are bundled from their printed minimum tensile strength tables instead of a
  fit: EN 10270-1 grade SM (a row per diameter, interpolated linearly between rows) and
  EN 10270-3 1.4310 NS (diameter bands, the band's value); their static and fatigue ratios are
  Shigley's for the same kind of wire (cold-drawn carbon 0.78, austenitic stainless 0.61;
  S_r = 0.50 S_ut). Deviation: grades SL, SH, DM and DH are not bundled (their full tables were
  not at hand); give such a wire as a material with its own ``tensile_strength``.
* leaf (blade) flexure under a pure end moment: ``k = E b t^3/(12 L)``, the surface stress
  ``sigma = E t theta/(2 L)``, exact for any rotation (the elastica of a pure moment is a circular
  arc). The pseudo-rigid-body pivot of Howell (Compliant Mechanisms, 2001, Sec. 5.5, an end
  moment): characteristic radius factor ``gamma = 0.7346``, the pivot at ``(1 - gamma) L`` from
  the fixed end; reported as the distance the blade's tip leaves the circle about the blade's
  middle (the pin a designer would draw).
* right circular notch hinge: the exact Euler-Bernoulli compliance of the variable section
  ``h(x) = t + 2 (R - sqrt(R^2 - x^2))``, ``theta/M = (12/(E b)) int_{-R}^{R} dx/h^3`` in closed
  form (the integral Paros & Weisbord 1965 and Lobontiu, Compliant Mechanisms: Design of
  Flexure Hinges, 2002, Ch. 2, integrate), evaluated here by the reduction formula of
  ``int dphi/(a - c cos phi)^n`` (``x = R sin phi``); validity refused outside
  ``0.02 <= t/R <= 2`` (our bound: a thinner hinge than 1/50 of its radius or a notch shallower
  than its thickness is not a notch hinge). The largest stress is ``K_t 6 M/(b t^2)`` with the
  stress concentration factor ``K_t = (1 + t/(2R))^(9/20)`` (S. T. Smith, Flexures, 2000, after
  Pilkey), an approximation.

Everything is SI: lengths [m], moduli and strengths [Pa], torques [N m], angles [rad].

By module: :mod:`.materials`, :mod:`.formulas`, :mod:`.parts`, :mod:`.limits`.
"""

from preloadcli.core.springs.formulas import (
    GAMMA_END_MOMENT,
    HELICAL_INDEX_RANGE,
    LEAF_SLENDERNESS,
    NOTCH_RATIO_RANGE,
    coil_diameter_under_windup,
    curvature_factor_inner,
    helical_active_turns,
    helical_rate,
    leaf_rate,
    leaf_tip_deviation,
    notch_compliance,
    notch_stress_concentration,
    wire_tensile_strength,
)
from preloadcli.core.springs.limits import (
    LimitResult,
    Parts,
    certified_torque_box,
    mass_of,
    part_limits,
    per_spring,
    static_torque_box,
)
from preloadcli.core.springs.materials import MATERIALS, Material, WireStrength
from preloadcli.core.springs.parts import (
    HelicalTorsion,
    Leaf,
    Notch,
    Part,
    PartError,
    PartProperties,
    properties,
)

__all__ = [
    "HELICAL_INDEX_RANGE",
    "LEAF_SLENDERNESS",
    "NOTCH_RATIO_RANGE",
    "PartError",
    "mass_of",
    "static_torque_box",
    "GAMMA_END_MOMENT",
    "HelicalTorsion",
    "Leaf",
    "LimitResult",
    "MATERIALS",
    "Material",
    "Notch",
    "Part",
    "PartProperties",
    "Parts",
    "WireStrength",
    "certified_torque_box",
    "coil_diameter_under_windup",
    "curvature_factor_inner",
    "helical_active_turns",
    "helical_rate",
    "leaf_rate",
    "leaf_tip_deviation",
    "notch_compliance",
    "notch_stress_concentration",
    "part_limits",
    "per_spring",
    "properties",
    "wire_tensile_strength",
]
