"""The vertex-velocity transformation of the homogeneous stiffness ``K~`` (Eqs. 40-41): the
paper's as printed where it is defined at every task pose, else the least-squares one.

A robot without orientation has no platform vertices: the stiffness study leaves ``K~`` out for
it and does not come here.
"""

from __future__ import annotations

import numpy as np

from preloadcli.analysis.model import PoseModel, describe_pose
from preloadcli.core.robot import FloatArray
from preloadcli.core.stiffness import (
    twist_from_vertices_least_squares,
    twist_from_vertices_paper,
)
from preloadcli.errors import OptionError
from preloadcli.vocabulary import VertexMap


def vertex_transformation(
    model: PoseModel, chosen: VertexMap | None
) -> tuple[VertexMap, FloatArray, tuple[str, ...]]:
    """The vertex map used, its transformation at every pose ``(N, 6, 3)`` and the notes that
    say which (a fallback first, where the paper's was not defined, then which map).

    Parameters
    ----------
    model : PoseModel
        The task's kinematics (its platform vertices ``kinematics.pm``).
    chosen : VertexMap or None
        The map asked for; None: the paper's where it is defined at every pose.

    Raises
    ------
    OptionError
        ``chosen`` is the paper's map and it is undefined at a task pose.
    """
    pm = model.kinematics.pm
    fallback = ""
    vertex_map = VertexMap.least_squares
    if chosen is not VertexMap.least_squares:
        transformation = twist_from_vertices_paper(pm)
        undefined = ~np.all(np.isfinite(transformation), axis=(-1, -2))
        if np.any(undefined):
            index = int(np.argmax(undefined))
            where = (
                f"task pose {index + 1} of {len(model.poses)} at "
                f"{describe_pose(model.poses[index])}: the printed vertex transformation of "
                "Eq. 40 is undefined or ill-conditioned at this orientation (D is singular or "
                "nearly so, |tr P| < 0.5 r)"
            )
            if chosen is VertexMap.paper:
                raise OptionError(
                    "vertex_map",
                    chosen.value,
                    f"{where}; least_squares is defined at every orientation (and is what the "
                    "default uses where the paper's map is not)",
                )
            fallback = f"Vertex map least_squares, not the paper's: at {where}."
            transformation = twist_from_vertices_least_squares(pm)
        else:
            vertex_map = VertexMap.paper
    else:
        transformation = twist_from_vertices_least_squares(pm)
    note = (
        "K~ through the vertex transformation of Eqs. 40-41 as printed (C and D checked "
        "against the rigid-motion vertex displacements; no correction needed)."
        if vertex_map is VertexMap.paper
        else "K~ through the least-squares vertex transformation (not the paper's Eq. 40)."
    )
    return vertex_map, transformation, ((fallback,) if fallback else ()) + (note,)
