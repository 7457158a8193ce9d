"""The synthesis problem: m poses, n path points and optional constraints.

A *position* is a point of the coupler path, ``(x, y)``; a *pose* is a position
with an orientation ``angle`` (radians) of the moving frame (Sec. 1 of the
paper). Positions are ordered along the path.

Mixed synthesis constraints (MIC, Sec. 3) each fix one mixed synthesis
parameter (Eqs. 13-15):

* ``fixed_pivot`` ``[x0, y0]`` -- the input link's fixed pivot, z2 = -(x0 + j y0);
* ``crank`` ``{"length": l2, "theta1": θ1, "phi0": φ0}`` -- the input link,
  z3 = -l2 exp(j(θ1 + φ0)); θ1 + φ0 is the crank's direction at position 1;
* ``coupler`` ``{"r": r, "alpha": α, "delta": δ}`` -- z1 = exp(j(δ - α)) / r.

Motion synthesis constraints (MOC, Sec. 4) are linear in the G-manifold
coefficients (notes, sec. 2) and restrict every dyad:

* ``{"type": "fixed_pivot_on_line", "through": [[x, y], [x, y]]}``
* ``{"type": "fixed_pivot_at", "point": [x, y]}`` (counts as two)
* ``{"type": "moving_pivot_on_line", "frame": "moving", "through": [[u, v], [u, v]]}``
* ``{"type": "moving_pivot_at", "frame": "moving", "point": [u, v]}`` (counts as two)

Moving-frame coordinates are relative to the coupler frame (origin at the
coupler point, x axis along the pose angle). Every MOC takes an optional
``"applies_to"``: ``"input"``, ``"output"`` or ``"both"`` (the default, the
paper's meaning): which dyad it binds. A point MOC binds one dyad: on both, it
would put both pivots at one point.

Two optional keys bound the search as a designer would: ``"dyad_types"`` (the
dyad types allowed, e.g. ``["RR"]`` for revolute joints only) and
``"max_size"`` (the largest link over the task's extent,
:func:`linkage_lab.quality.task_extent`).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .errors import ProblemError
from .records import Coupler, Crank, MixedConstraints, MotionConstraint, Position
from .validation import (APPLIES_TO, COORD_MAX, DYAD_TYPES, MAX_POSITIONS, MOTION_CONSTRAINT_TYPES,  # noqa: F401
                         PROBLEM_KEYS, REPEAT, SAME_POINT, check_problem, problem_fields)

__all__ = ["MAX_POSITIONS", "SAME_POINT", "REPEAT", "COORD_MAX", "PROBLEM_KEYS", "MOTION_CONSTRAINT_TYPES",
           "Position", "Crank", "Coupler", "MixedConstraints", "MotionConstraint", "Problem",
           "transform_problem", "validate_problem"]


@dataclass(frozen=True)
class Problem:
    """An m-pose, n-path-point mixed synthesis problem (Sec. 3).

    Attributes
    ----------
    positions : tuple of Position
        In path order.
    name, description, source : str
    mixed_constraints : MixedConstraints
        The MIC (Sec. 3).
    motion_constraints : tuple of MotionConstraint
        The MOC (Sec. 4).
    dyad_types : tuple of str or None
        The dyad types allowed ("RR", "PR", "RP"); None: all.
    max_size : float or None
        Largest link (or coupler-point offset) over the task's extent; None: any.

    Examples
    --------
    >>> p = Problem.from_dict({"positions": [{"x": 0, "y": 0, "angle": 0.1},
    ...                                      {"x": 1, "y": 0}]})
    >>> p.m, p.n
    (1, 1)
    """

    positions: tuple[Position, ...]
    name: str = ""
    mixed_constraints: MixedConstraints = field(default_factory=MixedConstraints)
    motion_constraints: tuple[MotionConstraint, ...] = ()
    description: str = ""
    source: str = ""
    dyad_types: tuple[str, ...] | None = None
    max_size: float | None = None

    @functools.cached_property
    def m(self) -> int:
        """Number of poses."""
        return sum(p.is_pose for p in self.positions)

    @property
    def n(self) -> int:
        """Number of path points."""
        return len(self.positions) - self.m

    @functools.cached_property
    def z(self) -> np.ndarray:
        """All positions as complex numbers, in order (computed once; read-only)."""
        z = np.array([complex(p.x, p.y) for p in self.positions], dtype=complex)
        z.setflags(write=False)
        return z

    @functools.cached_property
    def pose_mask(self) -> np.ndarray:
        """Which positions are poses (computed once; read-only)."""
        mask = np.array([p.is_pose for p in self.positions], dtype=bool)
        mask.setflags(write=False)
        return mask

    @functools.cached_property
    def angles(self) -> np.ndarray:
        """Pose angles, NaN for path points (computed once; read-only)."""
        angles = np.array([np.nan if p.angle is None else p.angle for p in self.positions], dtype=float)
        angles.setflags(write=False)
        return angles

    @property
    def motion_rows(self) -> int:
        return sum(c.rows for c in self.motion_constraints)

    # -- JSON ---------------------------------------------------------------
    @classmethod
    def from_dict(cls, data: Any) -> "Problem":
        """Build and validate a problem from the JSON structure of the README.

        The fields are read by :func:`linkage_lab.validation.problem_fields`,
        the problem checked by :func:`validate_problem`.

        Parameters
        ----------
        data : dict
            A problem file's parsed JSON: ``positions`` (a list of ``{"x", "y"[, "angle"]}``)
            and optional ``name``, ``description``, ``source``,
            ``mixed_constraints``, ``motion_constraints``, ``dyad_types``, ``max_size``.

        Returns
        -------
        Problem

        Raises
        ------
        ProblemError
            Naming the offending field and the fix.

        Examples
        --------
        >>> p = Problem.from_dict({"name": "one pose, one point",
        ...                        "positions": [{"x": 0, "y": 0, "angle": 0.1}, {"x": 1, "y": 0}]})
        >>> p.name, p.m, p.n, p.positions[0]
        ('one pose, one point', 1, 1, Position(x=0.0, y=0.0, angle=0.1))
        >>> Problem.from_dict({"positions": [{"x": 0, "y": 0}, {"x": 0, "y": 0}]})
        Traceback (most recent call last):
        ...
        linkage_lab.errors.ProblemError: 'positions' are all at one point (x = 0, y = 0): give positions spread along the path: a coupler turning about one point is a single revolute joint, not a four-bar task
        """
        return validate_problem(cls(**problem_fields(data)))

    def to_dict(self) -> dict:
        """The problem as its file holds it; :meth:`from_dict` reads it back to an equal problem.

        Returns
        -------
        dict

        Examples
        --------
        >>> from linkage_lab.io import load_problem
        >>> problem = load_problem("data/examples/example2.json")
        >>> Problem.from_dict(problem.to_dict()) == problem, problem.to_dict()["positions"][0]
        (True, {'x': -5.263, 'y': 1.441, 'angle': 0.161})
        """
        out: dict[str, Any] = {"name": self.name}
        for key in ("description", "source"):
            if getattr(self, key):
                out[key] = getattr(self, key)
        out["positions"] = []
        for p in self.positions:
            item = {"x": p.x, "y": p.y}
            if p.angle is not None:
                item["angle"] = p.angle
            out["positions"].append(item)
        if self.mixed_constraints.count:
            out["mixed_constraints"] = self.mixed_constraints.to_dict()
        if self.motion_constraints:
            out["motion_constraints"] = [c.to_dict() for c in self.motion_constraints]
        if self.dyad_types is not None:
            out["dyad_types"] = list(self.dyad_types)
        if self.max_size is not None:
            out["max_size"] = self.max_size
        return out


def transform_problem(problem: Problem, scale: float = 1.0, rotation: float = 0.0, shift: complex = 0j) -> Problem:
    """The same task moved by the similarity w -> scale * exp(j rotation) * w + shift.

    Positions and fixed-frame data (the fixed-pivot MIC, fixed-frame MOC) are
    mapped; pose angles and the crank direction turn by ``rotation``; lengths
    (crank, coupler r) and moving-frame MOC scale. A four-bar solving the
    original problem, moved by the same similarity, solves this one with its
    path errors times ``scale`` and the same angle errors.

    Parameters
    ----------
    problem : Problem
    scale : float
        Positive.
    rotation : float
        Radians, counter-clockwise.
    shift : complex

    Returns
    -------
    Problem

    Examples
    --------
    >>> p = Problem((Position(1.0, 0.0, 0.5), Position(0.0, 1.0)))
    >>> q = transform_problem(p, scale=2.0, rotation=math.pi / 2, shift=1j)
    >>> [(round(r.x, 12), round(r.y, 12), r.angle) for r in q.positions]
    [(0.0, 3.0, 2.0707963267948966), (-2.0, 1.0, None)]
    """
    scale, rotation, shift = float(scale), float(rotation), complex(shift)
    if not (math.isfinite(scale) and scale > 0 and math.isfinite(rotation) and np.isfinite(shift)):
        raise ProblemError("transform", f"scale {scale!r}, rotation {rotation!r}, shift {shift!r}",
                           "give a positive finite scale and finite rotation and shift")
    turn = scale * complex(math.cos(rotation), math.sin(rotation))

    def fixed(pt):
        w = turn * complex(*pt) + shift
        return (w.real, w.imag)

    pos = tuple(Position(*fixed((p.x, p.y)), None if p.angle is None else p.angle + rotation)
                for p in problem.positions)
    mic = problem.mixed_constraints
    mic = MixedConstraints(
        fixed_pivot=None if mic.fixed_pivot is None else fixed(mic.fixed_pivot),
        crank=None if mic.crank is None else Crank(mic.crank.length * scale, mic.crank.theta1, mic.crank.phi0 + rotation),
        coupler=None if mic.coupler is None else Coupler(mic.coupler.r * scale, mic.coupler.alpha, mic.coupler.delta))
    mocs = []
    for c in problem.motion_constraints:
        f = fixed if c.type.startswith("fixed") else (lambda pt: (pt[0] * scale, pt[1] * scale))
        mocs.append(MotionConstraint(c.type, through=None if c.through is None else (f(c.through[0]), f(c.through[1])),
                                     point=None if c.point is None else f(c.point), frame=c.frame,
                                     applies_to=c.applies_to))
    return Problem(pos, problem.name, mic, tuple(mocs), problem.description, problem.source, problem.dyad_types,
                   problem.max_size)


def validate_problem(problem: Any) -> Problem:
    """Check a problem however it was built (loader or by hand); return it unchanged.

    The checks are :func:`linkage_lab.validation.check_problem`'s (the rules are
    listed in :mod:`linkage_lab.validation`): besides the types and finiteness
    of every number, it refuses what no synthesis can use (more than
    ``MAX_POSITIONS`` positions, all at one point, a position repeating the one
    before it, malformed MIC or MOC). Too few positions for a cell of Table 1
    is left to :func:`linkage_lab.synthesis.classify`, which says what to add.

    Parameters
    ----------
    problem : Problem
        However it was built.

    Returns
    -------
    Problem
        The same object.

    Raises
    ------
    ProblemError
        Naming the field (``positions[3]``, ``mixed_constraints.crank.length``,
        ``motion_constraints[0].through`` ...) and the fix.

    Examples
    --------
    >>> validate_problem(Problem((Position(0, 0), Position(0, 0), Position(1, 0))))
    Traceback (most recent call last):
    ...
    linkage_lab.errors.ProblemError: positions[1] repeats positions[0] (x = 0, y = 0): remove the duplicate: positions are ordered along the path, each listed once
    """
    if not isinstance(problem, Problem):
        raise ProblemError("problem", f"is a {type(problem).__name__}", "pass a Problem (use load_problem or Problem.from_dict)")
    check_problem(problem)
    return problem
