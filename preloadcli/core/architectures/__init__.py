"""The architectures: one module each (its leg kinematics, written once for every evaluator).

Adding an architecture means one module here (a :class:`~preloadcli.core.architecture.Leg`
subclass and an :class:`~preloadcli.core.architecture.Architecture`) and its spec model.
"""

from preloadcli.core.architecture import Architecture
from preloadcli.core.architectures.five_bar import FIVE_BAR, FiveBarLeg
from preloadcli.core.architectures.prr import PRR, PrrLeg
from preloadcli.core.architectures.rpr import RPR, RprLeg
from preloadcli.core.architectures.rrr import RRR, RrrLeg

#: Every architecture by its spec name.
ARCHITECTURES: dict[str, Architecture] = {arch.name: arch for arch in (PRR, RRR, RPR, FIVE_BAR)}

__all__ = [
    "ARCHITECTURES",
    "FIVE_BAR",
    "PRR",
    "RPR",
    "RRR",
    "FiveBarLeg",
    "PrrLeg",
    "RprLeg",
    "RrrLeg",
]
