"""Issue 22: the spec's robot models, the tolerances and their order derived from the registry
(:data:`preloadcli.core.architectures.ARCHITECTURES`), as they were before it existed."""

from __future__ import annotations

from typing import Any

import numpy as np
import yaml

from preloadcli.analysis.certification import tolerances_of
from preloadcli.core.architectures import ARCHITECTURES
from preloadcli.spec import LEG_MODELS, ROBOT_MODELS, spec_from_dict
from tests.conftest import SPECS


def _asymmetric(**tolerances: Any) -> Any:
    data = yaml.safe_load((SPECS / "asymmetric-3prr.yaml").read_text(encoding="utf-8"))
    data["tolerances"] = {"robot": tolerances}
    return spec_from_dict(data).spec


def test_a_3prr_tolerances_its_length_before_its_direction_on_each_leg() -> None:
    """The certifier's tolerance parameters (and so the sampled robots' draws) keep the order
    they had before the registry: per leg its base point, anchor, length, then direction."""
    names = tolerances_of(_asymmetric(direction="0.5 deg", length="0.3 mm")).names
    assert names[:2] == ("robot.legs.length (leg 1)", "robot.legs.direction (leg 1)")
    assert len(names) == 6


def test_a_negative_half_width_tolerances_the_same_interval() -> None:
    """``direction: -0.5 deg`` is a half-width of 0.5 deg, as it always was: three parameters,
    not none (a tolerance silently dropped would certify the nominal robot only)."""
    tolerances = tolerances_of(_asymmetric(direction="-0.5 deg"))
    assert len(tolerances.names) == 3
    widths = [abs(shift) for _, shifts in tolerances.geometry for _, shift in shifts]
    np.testing.assert_allclose(widths, np.deg2rad(0.5))


def test_the_spec_models_of_the_architectures_keep_their_names() -> None:
    """``preloadcli.spec.PrrLeg``, ``RrrRobot``, ... are the models the registry builds."""
    import preloadcli.spec as spec
    import preloadcli.spec.models as models

    for name, architecture in ARCHITECTURES.items():
        leg = getattr(spec, f"{architecture.model_name}Leg")
        assert leg is LEG_MODELS[name] is getattr(models, leg.__name__)
        assert ROBOT_MODELS[name].__name__.endswith("Robot")
    assert spec.PrrLegsRobot is ROBOT_MODELS["3-PRR"] and spec.RrrRobot is ROBOT_MODELS["3-RRR"]
