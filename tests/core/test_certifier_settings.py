"""The certifier's tuning constants are one frozen dataclass, each field documented with its
reason, and the modules of the certifier and the certified design write no tuning number of
their own (they read :data:`~preloadcli.core.certifier_settings.SETTINGS`)."""

from __future__ import annotations

import ast
import dataclasses
import inspect
import re

import pytest

from preloadcli.core import certifier_settings
from preloadcli.core.certifier_settings import SETTINGS, CertifierSettings
from tests.conftest import ROOT


def test_every_setting_is_documented_with_its_reason() -> None:
    doc = inspect.getdoc(CertifierSettings) or ""
    attributes = doc.split("Attributes\n----------\n", 1)[1]
    documented = set()
    for line in attributes.splitlines():
        match = re.match(r"^(\w+(?:, \w+)*) : ", line)
        if match:
            documented.update(match.group(1).split(", "))
    names = {f.name for f in dataclasses.fields(CertifierSettings)}
    assert names == documented


def test_the_settings_are_frozen() -> None:
    with pytest.raises(dataclasses.FrozenInstanceError):
        SETTINGS.batch = 1  # type: ignore[misc]
    assert certifier_settings.SETTINGS == CertifierSettings()


#: The modules that read the settings; the numbers they may still write are structure: 0, 1, 2
#: and 3 (counts, the three actuators, ``1 + |b|``, a box's centre and half-width with 0.5),
#: 3 and 6 (the offsets of the torque rows' kinds), 16 and 18 (the outputs per box in the batch
#: size), 4 and 8 (the bytes estimate of a kept unproven box) and 1e300 and 1e-300 (an infinite
#: width made finite, a division by zero avoided). ``certifier_problem.py`` is not among them:
#: its numbers are the defaults of the user's budgets (``Budget``).
READERS = (
    "preloadcli/core/certifier.py",
    "preloadcli/core/boxes.py",
    "preloadcli/core/box_quantities.py",
    "preloadcli/core/design_rows.py",
    "preloadcli/solvers/certified.py",
)
STRUCTURAL = {0, 1, 2, 3, 4, 6, 8, 16, 18, 0.5, 1e300, 1e-300}


@pytest.mark.parametrize("path", READERS)
def test_no_tuning_number_is_written_outside_the_settings(path: str) -> None:
    tree = ast.parse((ROOT / path).read_text(encoding="utf-8"))
    numbers = {
        node.value
        for node in ast.walk(tree)
        if isinstance(node, ast.Constant)
        and isinstance(node.value, int | float)
        and not isinstance(node.value, bool)
    }
    assert numbers - STRUCTURAL == set(), path
