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
import numbers
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .errors import ProblemError
from .records import Coupler, Crank, MixedConstraints, MotionConstraint, Position

__all__ = ["MAX_POSITIONS", "SAME_POINT", "REPEAT", "COORD_MAX", "PROBLEM_KEYS", "MOTION_CONSTRAINT_TYPES",
           "Position", "Crank", "Coupler", "MixedConstraints", "MotionConstraint", "Problem",
           "transform_problem", "validate_problem"]

#: Most positions a problem may have. 20,000 are solved in seconds (README, "Limits").
MAX_POSITIONS = 20_000
#: Two points closer than this times their coordinates' magnitude are one point (rounding).
SAME_POINT = 1e-12
#: Consecutive positions closer than this times the problem's RMS radius repeat each other.
REPEAT = 1e-9
#: Largest coordinate or length accepted: squares and products of them must stay finite.
COORD_MAX = 1e150
PROBLEM_KEYS = ("name", "positions", "mixed_constraints", "motion_constraints", "description", "source",
                "dyad_types", "max_size")

#: Which dyad of a pair a motion constraint binds: the input (driven) dyad, the output dyad, or both.
APPLIES_TO = ("input", "output", "both")
#: The dyad types of Eq. 30 (notes, sec. 1).
DYAD_TYPES = ("RR", "PR", "RP")

MOTION_CONSTRAINT_TYPES = {
    "fixed_pivot_on_line": ("through",),
    "fixed_pivot_at": ("point",),
    "moving_pivot_on_line": ("through",),
    "moving_pivot_at": ("point",),
}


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

        Raises
        ------
        ProblemError
            Naming the offending field and the fix (see :func:`validate_problem`).
        """
        if not isinstance(data, dict):
            raise ProblemError("the problem", f"is a {type(data).__name__}", "give a JSON object with a 'positions' list")
        unknown = set(data) - set(PROBLEM_KEYS)
        if unknown:
            raise ProblemError(f"key {_first(unknown)}", "is not a problem key",
                               "use name, positions, mixed_constraints, motion_constraints (and description, source)")
        if "positions" not in data:
            raise ProblemError("'positions'", "is missing", "give a list of {\"x\", \"y\"[, \"angle\"]} objects")
        raw = data["positions"]
        if not isinstance(raw, list) or not raw:
            raise ProblemError("'positions'", f"is {_show(raw)}, not a non-empty list",
                               "give a list of {\"x\", \"y\"[, \"angle\"]} objects")
        if len(raw) > MAX_POSITIONS:
            raise ProblemError("'positions'", f"has {len(raw)} entries, more than the cap of {MAX_POSITIONS}",
                               f"thin the path to at most {MAX_POSITIONS} positions")
        positions = tuple(_position(p, i) for i, p in enumerate(raw))
        text = {}
        for key in ("name", "description", "source"):
            value = data.get(key, "")
            if not isinstance(value, str):
                raise ProblemError(f"'{key}'", f"is {_show(value)}, not a string", f"give a text {key} or leave it out")
            text[key] = value
        mic_raw = data.get("mixed_constraints")
        mic = _mixed({} if mic_raw is None else mic_raw)
        moc_raw = data.get("motion_constraints")
        moc_raw = [] if moc_raw is None else moc_raw
        if not isinstance(moc_raw, list):
            raise ProblemError("'motion_constraints'", f"is {_show(moc_raw)}, not a list", "give a list of constraint objects")
        moc = tuple(_motion(c, i) for i, c in enumerate(moc_raw))
        types = data.get("dyad_types")
        if types is not None:
            if not isinstance(types, list) or not all(isinstance(t, str) for t in types):
                raise ProblemError("'dyad_types'", f"is {_show(types)}, not a list of dyad types",
                                   f"give a list out of {', '.join(map(repr, DYAD_TYPES))}, e.g. [\"RR\"]")
            types = tuple(types)
        size = data.get("max_size")
        if size is not None:
            size = _number(size, "'max_size'")
        return validate_problem(cls(positions=positions, mixed_constraints=mic, motion_constraints=moc, **text,
                                    dyad_types=types, max_size=size))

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


# -- validation ------------------------------------------------------------------------
def validate_problem(problem: Any) -> Problem:
    """Check a problem however it was built (loader or by hand); return it unchanged.

    Besides the types and finiteness of every number, it refuses what no
    synthesis can use: more than ``MAX_POSITIONS`` positions, all positions at
    one point, a position repeating the one before it (or the last repeating
    the first: a closed path is listed once around), and malformed MIC or MOC.
    Collinear positions are accepted: a straight path is a task for a slider
    or a straight-line linkage, and poses along a line with changing angles
    are an ordinary motion task. Too few positions for a cell of Table 1 is
    left to :func:`linkage_lab.synthesis.classify`, which says what to add.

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
    for key in ("name", "description", "source"):
        if not isinstance(getattr(problem, key), str):
            raise ProblemError(f"'{key}'", f"is {_show(getattr(problem, key))}, not a string", f"give a text {key}")
    pos = problem.positions
    if not isinstance(pos, (tuple, list)):  # empty is left to classify, which says how many to add
        raise ProblemError("'positions'", f"is {_show(pos)}, not a sequence of Position",
                           "give the positions along the path, e.g. (Position(x, y, angle), Position(x, y))")
    if len(pos) > MAX_POSITIONS:
        raise ProblemError("'positions'", f"has {len(pos)} entries, more than the cap of {MAX_POSITIONS}",
                           f"thin the path to at most {MAX_POSITIONS} positions")
    for i, p in enumerate(pos):
        if not isinstance(p, Position):
            raise ProblemError(f"positions[{i}]", f"is {_show(p)}, not a Position", "give Position(x, y) or Position(x, y, angle)")
        _coordinate(p.x, f"positions[{i}].x")
        _coordinate(p.y, f"positions[{i}].y")
        if p.angle is not None:
            _real(p.angle, f"positions[{i}].angle")
    z = problem.z if len(pos) else np.array([], dtype=complex)  # every coordinate is a real number by now
    extent = float(np.max(np.abs(z - z[0]))) if len(z) else 0.0
    magnitude = float(np.max(np.abs(z))) if len(z) else 0.0
    if len(z) > 1 and extent <= SAME_POINT * magnitude:
        raise ProblemError("'positions'", f"are all at one point ({_xy(z[0])})",
                           "give positions spread along the path: a coupler turning about one point is a "
                           "single revolute joint, not a four-bar task")
    size = _rms_radius(z) if len(z) else 0.0
    if len(z) > 1 and size < 1 / COORD_MAX:
        raise ProblemError("'positions'", f"span only {size:.3g} (RMS radius)",
                           f"give them in a smaller unit: the spread must be at least {1 / COORD_MAX:g}")
    if len(z) > 1:
        tol = max(REPEAT * size, SAME_POINT * magnitude)
        step = np.abs(np.diff(z))
        for i in np.flatnonzero(step <= tol):
            raise ProblemError(f"positions[{i + 1}]", f"repeats positions[{i}] ({_xy(z[i])})",
                               "remove the duplicate: positions are ordered along the path, each listed once")
        if len(z) > 2 and abs(z[-1] - z[0]) <= tol:
            raise ProblemError(f"positions[{len(z) - 1}]", f"repeats positions[0] ({_xy(z[0])})",
                               "drop the last position: a closed path is listed once around, the closing chord is implied")
    _check_mixed(problem.mixed_constraints)
    mocs = problem.motion_constraints
    if not isinstance(mocs, (tuple, list)):
        raise ProblemError("motion_constraints", f"is {_show(mocs)}, not a sequence", "give a tuple of MotionConstraint")
    for i, c in enumerate(mocs):
        _check_motion(c, i)
    _check_bounds(problem.dyad_types, problem.max_size)
    return problem


def _check_bounds(types: Any, max_size: Any) -> None:
    """The search bounds: ``dyad_types`` (a non-empty set out of DYAD_TYPES) and ``max_size`` (> 0)."""
    if types is not None:
        if not isinstance(types, (tuple, list)) or not types:
            raise ProblemError("dyad_types", f"is {_show(types)}",
                               f"give a non-empty list out of {', '.join(DYAD_TYPES)} (or leave it out: all)")
        for k, t in enumerate(types):
            if t not in DYAD_TYPES:
                raise ProblemError(f"dyad_types[{k}]", f"is {_show(t)}, not a dyad type",
                                   f"use {', '.join(DYAD_TYPES)} (RR: two revolute joints; PR, RP: a slider)")
        if "RR" not in types:
            raise ProblemError("dyad_types", f"is {_show(list(types))}: no RR dyad",
                               "include \"RR\": the input link of a four-bar is an RR dyad (a crank or rocker)")
    if max_size is not None:
        size = _real(max_size, "max_size")
        if size <= 0:
            raise ProblemError("max_size", f"is {_show(size)}",
                               "give a positive largest link over the task's extent (e.g. 3), or leave it out")


def _check_mixed(mic: Any) -> None:
    field = "mixed_constraints"
    if not isinstance(mic, MixedConstraints):
        raise ProblemError(field, f"is {_show(mic)}, not MixedConstraints", "give MixedConstraints(fixed_pivot=..., crank=..., coupler=...)")
    if mic.fixed_pivot is not None:
        if not isinstance(mic.fixed_pivot, (tuple, list)) or len(mic.fixed_pivot) != 2:
            raise ProblemError(f"{field}.fixed_pivot", f"is {_show(mic.fixed_pivot)}, not a point", "give (x0, y0)")
        for k, v in enumerate(mic.fixed_pivot):
            _coordinate(v, f"{field}.fixed_pivot[{k}]")
    for name, cls, size_key, angles in (("crank", Crank, "length", ("theta1", "phi0")),
                                        ("coupler", Coupler, "r", ("alpha", "delta"))):
        value = getattr(mic, name)
        if value is None:
            continue
        if not isinstance(value, cls):
            raise ProblemError(f"{field}.{name}", f"is {_show(value)}, not a {cls.__name__}", f"give {cls.__name__}(...)")
        size = _coordinate(getattr(value, size_key), f"{field}.{name}.{size_key}")
        if size < 1 / COORD_MAX:
            raise ProblemError(f"{field}.{name}.{size_key}", f"is {_show(size)}",
                               f"give a positive {'crank length' if name == 'crank' else 'coupler distance r'}"
                               f" of at least {1 / COORD_MAX:g}")
        for a in angles:
            _real(getattr(value, a), f"{field}.{name}.{a}")


def _check_motion(c: Any, i: int) -> None:
    field = f"motion_constraints[{i}]"
    if not isinstance(c, MotionConstraint):
        raise ProblemError(field, f"is {_show(c)}, not a MotionConstraint", "give MotionConstraint(type, through=... or point=...)")
    if c.type not in MOTION_CONSTRAINT_TYPES:
        raise ProblemError(f"{field}.type", f"is {_show(c.type)}, not a known motion constraint",
                           f"use one of {', '.join(MOTION_CONSTRAINT_TYPES)}")
    (key,) = MOTION_CONSTRAINT_TYPES[c.type]
    other = "point" if key == "through" else "through"
    if getattr(c, other) is not None:
        raise ProblemError(f"{field}.{other}", f"is not a key of {c.type}", f"give 'type' and '{key}'")
    expected = "moving" if c.type.startswith("moving") else "fixed"
    # the loader's dataclass default is "fixed"; a hand-built moving constraint may leave it so
    if c.frame not in (expected, "fixed"):
        raise ProblemError(f"{field}.frame", f"is {_show(c.frame)}",
                           f"{c.type} is given in the {expected} frame; write \"frame\": \"{expected}\" or leave it out")
    if key == "through":
        pts = c.through
        if not isinstance(pts, (tuple, list)) or len(pts) != 2:
            raise ProblemError(f"{field}.through", f"is {_show(pts)}", "give two distinct points [[x, y], [x, y]]")
        a = _real_point(pts[0], f"{field}.through[0]", _coordinate)
        b = _real_point(pts[1], f"{field}.through[1]", _coordinate)
        if math.hypot(a[0] - b[0], a[1] - b[1]) <= SAME_POINT * max(math.hypot(*a), math.hypot(*b)):
            raise ProblemError(f"{field}.through", "has two equal points", "give two distinct points of the line")
    else:
        if c.point is None:
            raise ProblemError(f"{field}.point", "is missing", "give [x, y]")
        _real_point(c.point, f"{field}.point", _coordinate)
    _check_applies_to(c.applies_to, c.type, field)


def _check_applies_to(value: Any, kind: str, field: str) -> None:
    """``applies_to`` out of APPLIES_TO; a point constraint binds one dyad only."""
    if value not in APPLIES_TO:
        raise ProblemError(f"{field}.applies_to", f"is {_show(value)}",
                           "give \"input\", \"output\" or \"both\" (the dyad the constraint binds)")
    if value == "both" and kind.endswith("_at"):
        raise ProblemError(f"{field}.applies_to", f"is \"both\" (the default) for {kind}",
                           "give \"applies_to\": \"input\" or \"output\": on both dyads the point would be a "
                           "pivot of each, a link of zero length")


# -- helpers -----------------------------------------------------------------------------
def _show(value: Any, limit: int = 40) -> str:
    """A short repr for messages: one short paragraph, whatever the input."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _xy(z: complex) -> str:
    return f"x = {z.real:.6g}, y = {z.imag:.6g}"


def _first(keys) -> str:
    return _show(sorted(keys, key=str)[0])


def _key(keys) -> str:
    key = str(sorted(keys, key=str)[0])
    return key if len(key) <= 40 else key[:37] + "..."


def _real(value: Any, field: str) -> float:
    """A finite real number from Python or numpy (not bool), else ProblemError."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (numbers.Real, np.floating, np.integer)):
        raise ProblemError(field, f"is {_show(value)}, not a number", "give a finite number")
    try:
        out = float(value)
    except (OverflowError, ValueError):
        raise ProblemError(field, f"is {_show(value)}, too large", "give a finite number") from None
    if not math.isfinite(out):
        raise ProblemError(field, f"is {_show(out)}", "give a finite number")
    return out


def _rms_radius(z: np.ndarray) -> float:
    """RMS distance from the centroid, computed without overflow or underflow of the squares."""
    d = np.abs(z - z.mean())
    top = float(d.max())
    return top * float(np.sqrt(np.mean((d / top) ** 2))) if top > 0 else 0.0


def _coordinate(value: Any, field: str) -> float:
    """A finite number within ±COORD_MAX (a coordinate or a length)."""
    out = _real(value, field)
    if abs(out) > COORD_MAX:
        raise ProblemError(field, f"is {out:.3g}, beyond the {COORD_MAX:g} that computations can square",
                           "give the problem in a larger unit (smaller numbers)")
    return out


def _real_point(value: Any, field: str, number=_real) -> tuple[float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ProblemError(field, f"is {_show(value)}, not a point", "give [x, y]")
    return number(value[0], f"{field}[0]"), number(value[1], f"{field}[1]")


_number = _real
_point = _real_point


def _position(value: Any, i: int) -> Position:
    field = f"positions[{i}]"
    if not isinstance(value, dict):
        raise ProblemError(field, f"is {_show(value)}", "give an object {\"x\": .., \"y\": ..} with an optional \"angle\"")
    unknown = set(value) - {"x", "y", "angle"}
    if unknown:
        raise ProblemError(f"{field}.{_key(unknown)}", "is not a position key", "use x, y and (for a pose) angle in radians")
    for key in ("x", "y"):
        if key not in value:
            raise ProblemError(f"{field}.{key}", "is missing", "give both x and y")
    angle = value.get("angle")
    return Position(_number(value["x"], f"{field}.x"), _number(value["y"], f"{field}.y"),
                    None if angle is None else _number(angle, f"{field}.angle"))


def _fields(value: Any, field: str, required: tuple[str, ...], optional: tuple[str, ...]) -> dict[str, float]:
    if not isinstance(value, dict):
        raise ProblemError(field, f"is {_show(value)}", f"give an object with keys {', '.join(required + optional)}")
    unknown = set(value) - set(required) - set(optional)
    if unknown:
        raise ProblemError(f"{field}.{_key(unknown)}", "is not a known key", f"use {', '.join(required + optional)}")
    out = {}
    for key in required + optional:
        if key in value:
            out[key] = _number(value[key], f"{field}.{key}")
        elif key in required:
            raise ProblemError(f"{field}.{key}", "is missing", f"give {', '.join(required)}")
    return out


def _mixed(value: Any) -> MixedConstraints:
    field = "mixed_constraints"
    if not isinstance(value, dict):
        raise ProblemError(field, f"is {_show(value)}", "give an object with fixed_pivot, crank and/or coupler")
    unknown = set(value) - {"fixed_pivot", "crank", "coupler"}
    if unknown:
        raise ProblemError(f"{field}.{_key(unknown)}", "is not a mixed constraint",
                           "use fixed_pivot [x, y], crank {length, theta1, phi0} or coupler {r, alpha, delta}")
    fixed = _point(value["fixed_pivot"], f"{field}.fixed_pivot") if value.get("fixed_pivot") is not None else None
    crank = coupler = None
    if value.get("crank") is not None:
        c = _fields(value["crank"], f"{field}.crank", ("length",), ("theta1", "phi0"))
        if c["length"] <= 0:
            raise ProblemError(f"{field}.crank.length", f"is {c['length']}", "give a positive crank length")
        crank = Crank(**c)
    if value.get("coupler") is not None:
        c = _fields(value["coupler"], f"{field}.coupler", ("r",), ("alpha", "delta"))
        if c["r"] <= 0:
            raise ProblemError(f"{field}.coupler.r", f"is {c['r']}", "give a positive coupler distance r")
        coupler = Coupler(**c)
    return MixedConstraints(fixed_pivot=fixed, crank=crank, coupler=coupler)


def _motion(value: Any, i: int) -> MotionConstraint:
    field = f"motion_constraints[{i}]"
    if not isinstance(value, dict) or "type" not in value:
        raise ProblemError(field, f"is {_show(value)}", f"give an object with a 'type' among {', '.join(MOTION_CONSTRAINT_TYPES)}")
    kind = value["type"]
    if not isinstance(kind, str) or kind not in MOTION_CONSTRAINT_TYPES:
        raise ProblemError(f"{field}.type", f"is {_show(kind)}, not a known motion constraint",
                           f"use one of {', '.join(MOTION_CONSTRAINT_TYPES)}")
    (key,) = MOTION_CONSTRAINT_TYPES[kind]
    unknown = set(value) - {"type", key, "frame", "applies_to"}
    if unknown:
        raise ProblemError(f"{field}.{_key(unknown)}", f"is not a key of {kind}", f"give 'type' and '{key}'")
    expected_frame = "moving" if kind.startswith("moving") else "fixed"
    frame = value.get("frame", expected_frame)
    if frame != expected_frame:
        raise ProblemError(f"{field}.frame", f"is {_show(frame)}",
                           f"{kind} is given in the {expected_frame} frame; write \"frame\": \"{expected_frame}\" or leave it out")
    if key not in value:
        raise ProblemError(f"{field}.{key}", "is missing", "give two points [[x, y], [x, y]]" if key == "through" else "give [x, y]")
    if key == "through":
        pts = value["through"]
        if not isinstance(pts, (list, tuple)) or len(pts) != 2:
            raise ProblemError(f"{field}.through", f"is {_show(pts)}", "give two distinct points [[x, y], [x, y]]")
        a, b = _point(pts[0], f"{field}.through[0]"), _point(pts[1], f"{field}.through[1]")
        if math.hypot(a[0] - b[0], a[1] - b[1]) <= SAME_POINT * max(math.hypot(*a), math.hypot(*b)):
            raise ProblemError(f"{field}.through", "has two equal points", "give two distinct points of the line")
        return MotionConstraint(kind, through=(a, b), frame=frame, applies_to=value.get("applies_to", "both"))
    return MotionConstraint(kind, point=_point(value["point"], f"{field}.point"), frame=frame,
                            applies_to=value.get("applies_to", "both"))
