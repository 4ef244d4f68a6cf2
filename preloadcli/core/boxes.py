"""The boxes of the certifier's cover: the task's unit boxes times the tolerance box.

A :class:`Boxes` is a batch of boxes of one piece kind (:class:`~preloadcli.core.pieces.Pieces`):
each a range of the piece's unit-box parameters and of the normalised tolerances
``delta in [-1, 1]``, with the branch reference of each spring's ``arctan2`` term at its centre
and a lower bound of each actuator's effort inherited from its parent. Here they are made (the
task's initial grid), halved, joined, and mapped back onto poses.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from preloadcli.core.certifier_problem import Problem
from preloadcli.core.certifier_settings import SETTINGS
from preloadcli.core.effort import angle_changes, model_at
from preloadcli.core.pieces import pose as piece_pose
from preloadcli.core.robot import FloatArray, wrap_angle


@dataclass
class Boxes:
    """A batch of boxes of one piece kind: unit-box parameters, tolerances, branch references,
    and the lower bounds of their parents (valid for them until they are evaluated)."""

    group: int  # index into problem.pieces
    piece: np.ndarray  # (B,) row of the group's table
    lo: FloatArray  # (B, d + t)
    hi: FloatArray  # (B, d + t)
    near: FloatArray  # (B, legs) branch reference of each leg's spring arctan2 term
    bound: FloatArray  # (B, actuators) a lower bound of each actuator's effort over the box
    proven: np.ndarray | None = None  # (B,) inside a box already proven (split to tighten)

    def __len__(self) -> int:
        return int(self.piece.shape[0])

    @property
    def nbytes(self) -> int:
        """Bytes of its arrays."""
        arrays = (self.piece, self.lo, self.hi, self.near, self.bound)
        return sum(a.nbytes for a in arrays) + len(self)

    @property
    def inside_proven(self) -> np.ndarray:
        """Per box, whether its inside is proven already (none when not recorded)."""
        return np.zeros(len(self), dtype=bool) if self.proven is None else self.proven

    def take(self, mask: np.ndarray) -> Boxes:
        """The boxes where ``mask`` holds."""
        return Boxes(
            self.group,
            self.piece[mask],
            self.lo[mask],
            self.hi[mask],
            self.near[mask],
            self.bound[mask],
            self.inside_proven[mask],
        )


def join_boxes(parts: list[Boxes]) -> Boxes:
    """The boxes of several parts of one group as one (an empty part kept if all are)."""
    parts = [p for p in parts if len(p)] or parts[:1]
    return Boxes(
        parts[0].group,
        np.concatenate([p.piece for p in parts]),
        np.concatenate([p.lo for p in parts]),
        np.concatenate([p.hi for p in parts]),
        np.concatenate([p.near for p in parts]),
        np.concatenate([p.bound for p in parts]),
        np.concatenate([p.inside_proven for p in parts]),
    )


def initial_boxes(problem: Problem, group: int) -> Boxes:
    """Each piece cut into its initial grid (a path's piece is one box), tolerances whole."""
    pieces = problem.pieces[group]
    d = pieces.dimensions
    t = problem.tolerances.count
    splits = pieces.splits[:d] if len(pieces.splits) >= d else pieces.splits + (1,)
    axes = [np.linspace(0.0, 1.0, n + 1) for n in splits]
    grids = np.meshgrid(*[np.arange(n) for n in splits], indexing="ij")
    cells = np.stack([g.ravel() for g in grids], axis=-1)  # (M, d)
    count = len(pieces.table) * len(cells)
    piece = np.repeat(np.arange(len(pieces.table)), len(cells))
    cells = np.tile(cells, (len(pieces.table), 1))
    lo = np.empty((count, d + t))
    hi = np.empty((count, d + t))
    for j in range(d):
        lo[:, j] = axes[j][cells[:, j]]
        hi[:, j] = axes[j][cells[:, j] + 1]
    lo[:, d:] = -1.0
    hi[:, d:] = 1.0
    legs = problem.robot.dof
    return Boxes(group, piece, lo, hi, np.zeros((count, legs)), np.full((count, legs), -np.inf))


def with_references(
    problem: Problem, boxes: Boxes, path_references: list[FloatArray] | None
) -> Boxes:
    """Initial boxes with the branch references of their centres.

    A path's boxes tile each piece in order from its start, so the references are the sampled
    branch at the piece's start continued through the boxes' starts and centres (each step's
    change wrapped to (-pi, pi]: the boxes are small enough that a spring turns by less).
    """
    d = problem.pieces[boxes.group].dimensions
    centres = 0.5 * (boxes.lo + boxes.hi)
    if not problem.ordered:
        boxes.near = branch_references(problem, boxes.group, boxes.piece, centres, None, None)
        return boxes
    assert path_references is not None
    pieces = len(problem.pieces[boxes.group].table)
    per_piece = len(boxes) // pieces  # initial_boxes: piece-major, in order along the piece
    points = np.empty((2 * len(boxes), centres.shape[1]))
    points[0::2] = centres
    points[0::2, :d] = boxes.lo[:, :d]
    points[1::2] = centres
    sequence = np.repeat(boxes.piece, 2)
    starts = path_references[boxes.group][sequence]
    zero = np.zeros_like(points)
    zero[:, d:] = points[:, d:]
    # the arctan2 term along each piece, from its start, unwrapped
    at_start = branch_references(problem, boxes.group, sequence, zero, starts, zero)
    along = branch_references(problem, boxes.group, sequence, points, at_start, zero) - at_start
    legs = problem.robot.dof
    along = along.reshape(pieces, 2 * per_piece, legs)
    steps = np.diff(along, axis=1, prepend=0.0)
    unwrapped = np.cumsum((steps + np.pi) % (2 * np.pi) - np.pi, axis=1).reshape(-1, legs)
    boxes.near = (starts + unwrapped)[1::2]
    return boxes


def branch_references(
    problem: Problem,
    group: int,
    piece: np.ndarray,
    points: FloatArray,
    previous: FloatArray | None,
    previous_points: FloatArray | None,
) -> FloatArray:
    """Reference values (branches) of each spring's ``arctan2`` term at points ``(B, d + t)``.

    Workspace: the term at the point, with its spring angle change taken within pi of the home
    pose's (the sampled check's convention). Path: continued from the references
    ``previous`` at ``previous_points`` (the parent box's centre, or the path's sampled, unwrapped
    angles), by the change between the two points wrapped to (-pi, pi].
    """
    pieces = problem.pieces[group]
    rows = pieces.table[piece]
    d = pieces.dimensions
    home = problem.home_pose

    def term(at: FloatArray) -> tuple[FloatArray, FloatArray]:
        params = tuple(at[:, j] for j in range(d))
        x, y, theta = piece_pose(np, pieces, rows, params)
        with np.errstate(all="ignore"):
            model = model_at(np, problem.robot, x, y, theta)
            start = model_at(np, problem.robot, float(home[0]), float(home[1]), float(home[2]))
            turns = angle_changes(np, model.states, start.states, 0.0)
        return np.stack([np.broadcast_to(t, x.shape) for t in turns], -1), np.broadcast_to(
            theta - float(home[2]), x.shape
        )

    angles, turned = term(points)
    k = problem.robot.turns
    if previous is None or previous_points is None:
        # within pi of home: dpsi = angle - k turned wrapped to (-pi, pi]
        return wrap_angle(angles - k * turned[:, None]) + k * turned[:, None]
    before, _ = term(previous_points)
    return previous + wrap_angle(angles - before)


def halve(problem: Problem, boxes: Boxes, share: FloatArray, d: int) -> Boxes:
    """Each box halved along the parameter of its largest ``share``."""
    share = share.copy()
    share[:, :d] += SETTINGS.task_first  # ties: split the task before the tolerances
    axis = np.argmax(share, axis=-1)
    index = np.arange(len(boxes))
    middle = 0.5 * (boxes.lo[index, axis] + boxes.hi[index, axis])
    left_hi = boxes.hi.copy()
    left_hi[index, axis] = middle
    right_lo = boxes.lo.copy()
    right_lo[index, axis] = middle
    parent = 0.5 * (boxes.lo + boxes.hi)
    children = Boxes(
        boxes.group,
        np.concatenate([boxes.piece, boxes.piece]),
        np.concatenate([boxes.lo, right_lo]),
        np.concatenate([left_hi, boxes.hi]),
        np.zeros((2 * len(boxes), problem.robot.dof)),
        np.concatenate([boxes.bound, boxes.bound]),
        np.concatenate([boxes.inside_proven, boxes.inside_proven]),
    )
    centres = 0.5 * (children.lo + children.hi)
    previous = np.concatenate([boxes.near, boxes.near]) if problem.ordered else None
    children.near = branch_references(
        problem,
        boxes.group,
        children.piece,
        centres,
        previous,
        np.concatenate([parent, parent]) if problem.ordered else None,
    )
    return children


def box_poses(problem: Problem, boxes: Boxes, points: FloatArray) -> FloatArray:
    """The poses ``(B, 3)`` of one point per box (its task parameters)."""
    pieces = problem.pieces[boxes.group]
    d = pieces.dimensions
    rows = pieces.table[boxes.piece]
    x, y, theta = piece_pose(np, pieces, rows, tuple(points[:, j] for j in range(d)))
    return np.stack([np.broadcast_to(v, (len(points),)) for v in (x, y, theta)], -1)


def pose_ranges(problem: Problem, boxes: Boxes) -> FloatArray:
    """Each box's pose range ``(B, 3, 2)`` (x, y, theta; by its corners and centre)."""
    pieces = problem.pieces[boxes.group]
    d = pieces.dimensions
    rows = pieces.table[boxes.piece]
    corners = []
    for bits in range(2**d):
        at = tuple(np.where((bits >> j) & 1, boxes.hi[:, j], boxes.lo[:, j]) for j in range(d))
        corners.append(piece_pose(np, pieces, rows, at))
    centre = tuple(0.5 * (boxes.lo[:, j] + boxes.hi[:, j]) for j in range(d))
    corners.append(piece_pose(np, pieces, rows, centre))
    values = np.stack(
        [np.stack([np.broadcast_to(v, (len(boxes),)) for v in c], -1) for c in corners], -1
    )  # (B, 3, corners)
    return np.stack([values.min(axis=-1), values.max(axis=-1)], axis=-1)


def det_crossing(problem: Problem, boxes: Boxes) -> FloatArray | None:
    """A pose where ``det J`` changes sign between two corners of one of the boxes."""
    pieces = problem.pieces[boxes.group]
    d = pieces.dimensions
    rows = pieces.table[boxes.piece]
    signs = []
    for bits in range(2**d):
        at = tuple(np.where((bits >> j) & 1, boxes.hi[:, j], boxes.lo[:, j]) for j in range(d))
        x, y, theta = piece_pose(np, pieces, rows, at)
        with np.errstate(all="ignore"):
            model = model_at(np, problem.robot, x, y, theta)
        signs.append(np.sign(np.broadcast_to(model.maps.det, (len(boxes),))))
    signs_array = np.stack(signs, -1)
    crossed = np.any(signs_array > 0, axis=-1) & np.any(signs_array < 0, axis=-1)
    if not np.any(crossed):
        return None
    index = int(np.argmax(crossed))
    centre = 0.5 * (boxes.lo[index : index + 1] + boxes.hi[index : index + 1])
    x, y, theta = piece_pose(
        np, pieces, rows[index : index + 1], tuple(centre[:, j] for j in range(d))
    )
    return np.array([float(np.asarray(v).ravel()[0]) for v in (x, y, theta)])
