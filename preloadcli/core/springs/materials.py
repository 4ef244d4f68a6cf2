"""Spring materials: moduli and strengths, and spring wires whose tensile strength is a function
of their diameter (Shigley Table 10-4 fits; EN 10270-1 SM and -3 1.4310 NS tables)."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class WireStrength:
    """Tensile strength of a spring wire as a function of its diameter: a fit ``S_ut = A/d^m``
    or a printed table of the minimum tensile strength.

    Attributes
    ----------
    a : float
        ``A`` [Pa m^m] (Shigley Table 10-4 gives it in MPa mm^m); unused with a ``table``.
    m : float
        The exponent [-]; unused with a ``table``.
    yield_ratio : float
        Bending yield strength of a torsion spring over ``S_ut`` (Shigley Eq. 10-57) [-].
    repeated_fatigue_ratio : float
        Zero-to-maximum bending fatigue strength over ``S_ut`` (Table 10-10, 1e6 cycles) [-].
    diameters : tuple of float
        The diameter range the fit or the table holds for [m].
    table : tuple of (float, float), optional
        ``(d, S_ut)`` rows [m, Pa], diameters increasing: a row per printed diameter
        (interpolated linearly between rows) or, with ``bands``, the upper diameter of each band
        ``(previous d, d]`` and the band's strength.
    bands : bool
        The table gives diameter bands (a step per band) rather than rows.
    """

    a: float
    m: float
    yield_ratio: float
    repeated_fatigue_ratio: float
    diameters: tuple[float, float]
    table: tuple[tuple[float, float], ...] | None = None
    bands: bool = False


@dataclass(frozen=True)
class Material:
    """A spring material.

    Attributes
    ----------
    name : str
    youngs_modulus : float
        ``E`` [Pa].
    shear_modulus : float or None
        ``G`` [Pa] (not used by the bending springs here; kept for the record).
    yield_strength, tensile_strength : float or None
        [Pa]; a wire's follow from its diameter (``wire``).
    fatigue_strength : float or None
        Fully reversed endurance limit [Pa] (a wire's: from ``wire``).
    density : float or None
        [kg/m^3], for the material used (least-material sizing).
    wire : WireStrength or None
        For spring wires: the strengths as functions of the wire diameter.
    source : str
        Where the values come from.
    """

    name: str
    youngs_modulus: float
    shear_modulus: float | None = None
    yield_strength: float | None = None
    tensile_strength: float | None = None
    fatigue_strength: float | None = None
    density: float | None = None
    wire: WireStrength | None = None
    source: str = ""


_MPA_MM = 1e6 * 1e-3  # an ``A`` in MPa mm^m is A * 1e6 * (1e-3)^m Pa m^m


def _wire(a_mpa_mm: float, m: float, yield_ratio: float, d_mm: tuple[float, float]) -> WireStrength:
    return WireStrength(
        a=a_mpa_mm * 1e6 * (1e-3) ** m,
        m=m,
        yield_ratio=yield_ratio,
        repeated_fatigue_ratio=0.50,
        diameters=(d_mm[0] * 1e-3, d_mm[1] * 1e-3),
    )


def _table_wire(
    rows_mm_mpa: tuple[tuple[float, float], ...],
    yield_ratio: float,
    *,
    bands: bool,
    smallest_mm: float | None = None,
) -> WireStrength:
    """A wire from a printed table of ``(d [mm], minimum S_ut [MPa])``."""
    rows = tuple((d * 1e-3, r * 1e6) for d, r in rows_mm_mpa)
    low = rows[0][0] if smallest_mm is None else smallest_mm * 1e-3
    return WireStrength(
        a=math.nan,
        m=math.nan,
        yield_ratio=yield_ratio,
        repeated_fatigue_ratio=0.50,
        diameters=(low, rows[-1][0]),
        table=rows,
        bands=bands,
    )


# EN 10270-1 grade SM, the minimum of each printed row (mollificiomodenese.it, "Carbon steel
# wire EN 10270-1", classe SM). The page prints 15.0 mm as 1160-1260 N/mm^2, above both its
# neighbours (14 mm: 1130, 16 mm: 1090): a misprint, so that row is left out and 15 mm is
# interpolated between 14 and 16 mm (1110, the lower and so the safe side).
_EN10270_1_SM = (
    (0.3, 2370), (0.4, 2270), (0.5, 2200), (0.6, 2140), (0.7, 2090), (0.8, 2050),
    (0.9, 2010), (1.0, 1980), (1.1, 1950), (1.2, 1920), (1.3, 1900), (1.4, 1870),
    (1.5, 1850), (1.6, 1830), (1.7, 1810), (1.8, 1790), (1.9, 1770), (2.0, 1760),
    (2.1, 1740), (2.4, 1700), (2.5, 1690), (2.6, 1670), (2.8, 1650), (3.0, 1630),
    (3.2, 1610), (3.4, 1590), (3.5, 1580), (3.6, 1570), (3.8, 1550), (4.0, 1530),
    (4.5, 1500), (5.0, 1460), (5.5, 1430), (6.0, 1400), (6.5, 1380), (7.0, 1350),
    (7.5, 1330), (8.0, 1310), (8.5, 1290), (9.0, 1270), (9.5, 1260), (10.0, 1240),
    (10.5, 1220), (11.0, 1210), (12.0, 1180), (12.5, 1170), (13.0, 1160), (14.0, 1130),
    (16.0, 1090), (17.0, 1070), (18.0, 1050), (19.0, 1030), (20.0, 1020),
)  # fmt: skip


# EN 10270-3 1.4310 (X10CrNi18-8) NS, the minimum tensile strength of each diameter band
# (d_prev, d] (stahlbecker.com, "Tensile strength (Rm) of spring steel wire X10CrNi18-8 (NS)";
# the same minima in cecchi.com's AISI 302 EN 10270-3 table, which also prints E and density).
_EN10270_3_14310_NS = (
    (0.20, 2200), (0.30, 2150), (0.40, 2100), (0.50, 2050), (0.65, 2000), (0.80, 1950),
    (1.00, 1900), (1.25, 1850), (1.50, 1800), (1.75, 1750), (2.00, 1700), (2.50, 1650),
    (3.00, 1600), (3.50, 1550), (4.25, 1500), (5.00, 1450), (6.00, 1400), (7.00, 1350),
    (8.50, 1300), (10.00, 1250),
)  # fmt: skip


MATERIALS: dict[str, Material] = {
    "music_wire": Material(
        "music_wire",
        youngs_modulus=203.4e9,  # 29.5 Mpsi, Shigley Table 10-5 (0.033-0.063 in)
        shear_modulus=81.7e9,
        density=7850.0,
        wire=_wire(2211.0, 0.145, 0.78, (0.10, 6.5)),  # ASTM A228, Table 10-4
        source="ASTM A228; Shigley Tables 10-4, 10-5, Eq. 10-57, Table 10-10",
    ),
    "chrome_silicon": Material(
        "chrome_silicon",
        youngs_modulus=203.4e9,
        shear_modulus=77.2e9,
        density=7850.0,
        wire=_wire(1974.0, 0.108, 0.87, (1.6, 9.5)),  # ASTM A401, Table 10-4
        source="ASTM A401; Shigley Tables 10-4, 10-5, Eq. 10-57, Table 10-10",
    ),
    "stainless_302": Material(
        "stainless_302",
        youngs_modulus=193.0e9,
        shear_modulus=69.0e9,
        density=7900.0,
        wire=_wire(1867.0, 0.146, 0.61, (0.3, 2.5)),  # ASTM A313, Table 10-4
        source="ASTM A313 (302); Shigley Tables 10-4, 10-5, Eq. 10-57, Table 10-10",
    ),
    "en10270_1_sm": Material(
        "en10270_1_sm",
        youngs_modulus=206e9,  # 206 kN/mm^2 and G 81.5 kN/mm^2 as printed with the table
        shear_modulus=81.5e9,
        density=7850.0,
        wire=_table_wire(_EN10270_1_SM, 0.78, bands=False),  # cold-drawn carbon, Eq. 10-57
        source="EN 10270-1 SM, minimum Rm per diameter (mollificiomodenese.it); Shigley Eq. "
        "10-57, Table 10-10",
    ),
    "en10270_3_1_4310_ns": Material(
        "en10270_3_1_4310_ns",
        youngs_modulus=185e9,  # 185 kN/mm^2, G 73 kN/mm^2, 8.0 kg/dm^3 (cecchi.com, AISI 302)
        shear_modulus=73e9,
        density=8000.0,
        wire=_table_wire(_EN10270_3_14310_NS, 0.61, bands=True, smallest_mm=0.0),
        source="EN 10270-3 1.4310 NS, minimum Rm per diameter band (stahlbecker.com, "
        "cecchi.com); Shigley Eq. 10-57 (austenitic stainless), Table 10-10",
    ),
    "aluminium_7075_t6": Material(
        "aluminium_7075_t6",
        youngs_modulus=71.7e9,
        shear_modulus=26.9e9,
        yield_strength=503e6,
        tensile_strength=572e6,
        fatigue_strength=159e6,  # rotating bending, 5e8 cycles
        density=2810.0,
        source="ASM Aerospace Specification Metals, 7075-T6 data sheet",
    ),
    "titanium_6al4v": Material(
        "titanium_6al4v",
        youngs_modulus=113.8e9,
        shear_modulus=44.0e9,
        yield_strength=880e6,
        tensile_strength=950e6,
        fatigue_strength=510e6,  # unnotched, 1e7 cycles
        density=4430.0,
        source="ASM Aerospace Specification Metals, Ti-6Al-4V (grade 5, annealed) data sheet",
    ),
}
"""The bundled materials by name."""
