"""Tests of preloadcli.spec.units: quantity strings and plain numbers -> SI."""

from __future__ import annotations

import math

import pytest
from pydantic import BaseModel, ValidationError

from preloadcli.spec.units import (
    Angle,
    Length,
    NonNegativeForce,
    PositiveLength,
    TorsionalStiffness,
    parse_quantity,
    unit_factor,
)

DEG = math.pi / 180.0


@pytest.mark.parametrize(
    ("text", "dimension", "expected"),
    [
        ("50 mm", "length", 0.05),
        ("-80mm", "length", -0.08),
        ("1.5 m", "length", 1.5),
        ("2 cm", "length", 0.02),
        ("3 um", "length", 3e-6),
        ("3 \u00b5m", "length", 3e-6),
        ("3 \u03bcm", "length", 3e-6),
        ("1e-3 m", "length", 1e-3),
        ("1E3 mm", "length", 1.0),
        (".5 m", "length", 0.5),
        ("+2 mm", "length", 0.002),
        ("10 deg", "angle", 10 * DEG),
        ("10\u00b0", "angle", 10 * DEG),
        ("0.5 mrad", "angle", 5e-4),
        ("2 rad", "angle", 2.0),
        ("1 N", "force", 1.0),
        ("250 mN", "force", 0.25),
        ("2 kN", "force", 2000.0),
        ("1 N*m", "moment", 1.0),
        ("1 N m", "moment", 1.0),
        ("1 N\u00b7m", "moment", 1.0),
        ("1.73 N*m", "moment", 1.73),
        ("4 Nm", "moment", 4.0),
        ("5 mN*m", "moment", 5e-3),
        ("5 N*mm", "moment", 5e-3),
        ("1 N*m/rad", "torsional_stiffness", 1.0),
        ("1 N m/rad", "torsional_stiffness", 1.0),
        ("1 N*m / rad", "torsional_stiffness", 1.0),
        ("3 N*mm/rad", "torsional_stiffness", 3e-3),
        ("3 mN*m/rad", "torsional_stiffness", 3e-3),
        ("1 N*m/deg", "torsional_stiffness", 1.0 / DEG),
        ("2 Nm/rad", "torsional_stiffness", 2.0),
        ("2000 N/m", "linear_stiffness", 2000.0),
        ("2 N/mm", "linear_stiffness", 2000.0),
        ("2 kN/m", "linear_stiffness", 2000.0),
    ],
)
def test_units_convert_to_si(text: str, dimension: str, expected: float) -> None:
    assert parse_quantity(text, dimension) == pytest.approx(expected, rel=1e-15)


@pytest.mark.parametrize(("value", "dimension"), [(2, "length"), (0.5, "angle"), (-3, "moment")])
def test_plain_numbers_are_si(value: float, dimension: str) -> None:
    result = parse_quantity(value, dimension)
    assert result == value
    assert type(result) is float


def test_wrong_dimension_says_what_was_expected() -> None:
    with pytest.raises(ValueError) as info:
        parse_quantity("10 deg", "length")
    assert str(info.value).startswith(
        'expected a length such as "50 mm" or a number in m, got "10 deg"'
    )


@pytest.mark.parametrize(
    ("text", "dimension"),
    [
        ("1 N*m", "torsional_stiffness"),  # a moment is not a stiffness: the angle counts
        ("1 N*m/rad", "moment"),
        ("2000 N/m", "force"),
        ("1 N", "length"),
        ("1 m*m", "length"),
        ("5 m^2", "length"),  # an area
    ],
)
def test_wrong_dimension_is_refused(text: str, dimension: str) -> None:
    with pytest.raises(ValueError, match="expected a"):
        parse_quantity(text, dimension)


def test_unknown_unit_is_named_with_a_suggestion() -> None:
    with pytest.raises(ValueError) as info:
        parse_quantity("5 mmm", "length")
    assert 'unknown unit "mmm"' in str(info.value)
    assert 'did you mean "mm"' in str(info.value)


@pytest.mark.parametrize("text", ["5 nm", "5 inch", "5 MM", "5 m^"])
def test_other_unknown_units(text: str) -> None:
    with pytest.raises(ValueError, match="unknown unit"):
        parse_quantity(text, "length")


@pytest.mark.parametrize(
    "value",
    [math.nan, math.inf, -math.inf, "nan mm", "inf m", "-inf", "NaN", "infinity", "1e400 m"],
)
def test_non_finite_is_refused(value: object) -> None:
    with pytest.raises(ValueError, match="must be finite"):
        parse_quantity(value, "length")


@pytest.mark.parametrize("value", [True, False])
def test_booleans_are_refused(value: bool) -> None:
    with pytest.raises(ValueError, match="boolean"):
        parse_quantity(value, "length")


@pytest.mark.parametrize(
    ("value", "match"),
    [
        ("50", "missing unit"),
        ("mm", "got"),
        ("", "got"),
        ("1 N*", "malformed unit"),
        ("1 /m", "malformed unit"),
        ("1 N/m/rad", 'at most one "/"'),
        (None, "got null"),
        ([1, 2], "got a list"),
    ],
)
def test_malformed_values_are_refused(value: object, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        parse_quantity(value, "linear_stiffness" if value == "1 N/m/rad" else "length")


def test_unknown_dimension_is_a_value_error() -> None:
    with pytest.raises(ValueError, match="unknown dimension"):
        parse_quantity(1.0, "luminous_intensity")


def test_unit_factor() -> None:
    assert unit_factor("mm", "length") == 1e-3
    assert unit_factor("deg", "angle") == pytest.approx(DEG)
    with pytest.raises(ValueError, match="expected an angle"):
        unit_factor("mm", "angle")


class _Model(BaseModel):
    length: Length = 0.0
    positive: PositiveLength = 1.0
    angle: Angle = 0.0
    force: NonNegativeForce = 0.0
    stiffness: TorsionalStiffness = 1.0


def test_annotated_types_validate_and_convert() -> None:
    model = _Model(length="-5 mm", positive="2 cm", angle="90 deg", force=0, stiffness="2 N*m/rad")
    assert model.length == pytest.approx(-0.005)
    assert model.positive == pytest.approx(0.02)
    assert model.angle == pytest.approx(math.pi / 2)
    assert model.force == 0.0
    assert model.stiffness == 2.0


@pytest.mark.parametrize(
    ("field", "value", "match"),
    [
        ("positive", 0, "must be > 0"),
        ("positive", "-1 mm", "must be > 0"),
        ("force", "-1 N", "must be >= 0"),
        ("stiffness", 0.0, "must be > 0"),
        ("length", "3 deg", "expected a length"),
    ],
)
def test_annotated_types_refuse(field: str, value: object, match: str) -> None:
    with pytest.raises(ValidationError, match=match):
        _Model.model_validate({field: value})


def test_annotated_types_json_schema_documents_both_forms() -> None:
    schema = _Model.model_json_schema()["properties"]
    forms = schema["positive"]["anyOf"]
    assert forms[0]["type"] == "number"
    assert forms[0]["exclusiveMinimum"] == 0
    assert forms[1]["type"] == "string"
    assert "e.g. 50 mm" in forms[1]["description"]
    assert "e.g. 1 N*m/rad" in schema["stiffness"]["anyOf"][1]["description"]


@pytest.mark.parametrize(
    ("text", "dimension", "suggested"),
    [
        ("10 mn", "force", "mN"),  # issue 15: a force unit, not the length "m"
        ("10 kn", "force", "kN"),
        ("10 KN", "force", "kN"),
        ("1 newton", "force", "N"),
        ("10 MM", "length", "mm"),
        ("1 mn", "length", "m"),
        ("3 meters", "length", "m"),
        ("10 nm", "moment", "Nm"),
        ("1 n*m/rad", "torsional_stiffness", "N"),  # the unit a product needs
        ("2000 n/m", "linear_stiffness", "N"),
        ("2000 N/mn", "linear_stiffness", "m"),  # in the denominator: a length
        ("5 degs", "angle", "deg"),
        ("5 degrees", "angle", "deg"),
        ("2 rads", "angle", "rad"),
    ],
)
def test_a_unit_typo_suggests_a_unit_of_the_right_dimension(
    text: str, dimension: str, suggested: str
) -> None:
    with pytest.raises(ValueError) as info:
        parse_quantity(text, dimension)
    assert f'(did you mean "{suggested}"?)' in str(info.value)


def test_an_unknown_unit_far_from_any_lists_the_units_of_its_dimension() -> None:
    with pytest.raises(ValueError) as info:
        parse_quantity("10 xyz", "force")
    assert str(info.value).startswith(
        'unknown unit "xyz" in "10 xyz" (units of a force: N, mN, kN); expected a force'
    )
