"""The spec: pydantic models, YAML loading and units, the only place where units are converted."""

from .loading import LoadedSpec, load_spec, spec_from_dict, spec_to_si_dict
from .models import (
    DEFAULT_ARCHITECTURE,
    LEG_MODELS,
    ROBOT_MODELS,
    Actuators,
    Analysis,
    Circle,
    Design,
    Disk,
    Limits,
    OrientationRange,
    Path,
    Polygon,
    Polyline,
    PrrRobot,
    Rectangle,
    Robot,
    Segment,
    Spec,
    Spiral,
    Springs,
    Task,
    Workspace,
    Wrench,
)
from .units import parse_quantity, unit_factor

__all__ = [
    "DEFAULT_ARCHITECTURE",
    "LEG_MODELS",
    "ROBOT_MODELS",
    "Actuators",
    "Analysis",
    "Circle",
    "Design",
    "Limits",
    "Disk",
    "LoadedSpec",
    "OrientationRange",
    "Path",
    "Polygon",
    "Polyline",
    "PrrRobot",
    "Rectangle",
    "Robot",
    "Segment",
    "Spec",
    "Spiral",
    "Springs",
    "Task",
    "Workspace",
    "Wrench",
    "load_spec",
    "parse_quantity",
    "spec_from_dict",
    "spec_to_si_dict",
    "unit_factor",
]


def __getattr__(name: str) -> object:
    """Each architecture's leg and robot model by its class name (``PrrLeg``, ``RrrRobot``)."""
    from .robots import model_named

    return model_named(name)
