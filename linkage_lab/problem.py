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
coupler point, x axis along the pose angle).
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .errors import ProblemError

MOTION_CONSTRAINT_TYPES = {
    "fixed_pivot_on_line": ("through",),
    "fixed_pivot_at": ("point",),
    "moving_pivot_on_line": ("through",),
    "moving_pivot_at": ("point",),
}


@dataclass(frozen=True)
class Position:
    """One position of the task: a path point (``angle is None``) or a pose."""

    x: float
    y: float
    angle: float | None = None

    @property
    def is_pose(self) -> bool:
        return self.angle is not None

    @property
    def z(self) -> complex:
        """The position as a complex number x + j y, as the paper writes it."""
        return complex(self.x, self.y)


@dataclass(frozen=True)
class Crank:
    """Crank MIC: input link length l2 and its direction θ1 + φ0 at position 1 (Eq. 15)."""

    length: float
    theta1: float = 0.0
    phi0: float = 0.0

    @property
    def z3(self) -> complex:
        return -self.length * complex(math.cos(self.theta1 + self.phi0), math.sin(self.theta1 + self.phi0))


@dataclass(frozen=True)
class Coupler:
    """Coupler MIC: coupler-point distance r from the input moving pivot, angles α, δ (Eq. 13)."""

    r: float
    alpha: float = 0.0
    delta: float = 0.0

    @property
    def z1(self) -> complex:
        return complex(math.cos(self.delta - self.alpha), math.sin(self.delta - self.alpha)) / self.r


@dataclass(frozen=True)
class MixedConstraints:
    """The MIC of Sec. 3; each given one fixes one of z1, z2, z3."""

    fixed_pivot: tuple[float, float] | None = None
    crank: Crank | None = None
    coupler: Coupler | None = None

    @property
    def z1(self) -> complex | None:
        return None if self.coupler is None else self.coupler.z1

    @property
    def z2(self) -> complex | None:
        return None if self.fixed_pivot is None else -complex(*self.fixed_pivot)

    @property
    def z3(self) -> complex | None:
        return None if self.crank is None else self.crank.z3

    @property
    def count(self) -> int:
        return sum(c is not None for c in (self.fixed_pivot, self.crank, self.coupler))

    def to_dict(self) -> dict:
        out: dict[str, Any] = {}
        if self.fixed_pivot is not None:
            out["fixed_pivot"] = list(self.fixed_pivot)
        if self.crank is not None:
            out["crank"] = {"length": self.crank.length, "theta1": self.crank.theta1, "phi0": self.crank.phi0}
        if self.coupler is not None:
            out["coupler"] = {"r": self.coupler.r, "alpha": self.coupler.alpha, "delta": self.coupler.delta}
        return out


@dataclass(frozen=True)
class MotionConstraint:
    """One MOC. ``through`` holds two points of a line, ``point`` a single point."""

    type: str
    through: tuple[tuple[float, float], tuple[float, float]] | None = None
    point: tuple[float, float] | None = None
    frame: str = "fixed"

    @property
    def rows(self) -> int:
        """How many scalar conditions this constraint imposes."""
        return 2 if self.point is not None else 1

    def line(self) -> tuple[float, float, float]:
        """Coefficients (L1, L2, L3), unit normal, of the line L1 X + L2 Y + L3 = 0."""
        (x1, y1), (x2, y2) = self.through
        n1, n2 = y2 - y1, x1 - x2
        norm = math.hypot(n1, n2)
        n1, n2 = n1 / norm, n2 / norm
        return n1, n2, -(n1 * x1 + n2 * y1)

    def to_dict(self) -> dict:
        out: dict[str, Any] = {"type": self.type}
        if self.type.startswith("moving"):
            out["frame"] = "moving"
        if self.through is not None:
            out["through"] = [list(p) for p in self.through]
        if self.point is not None:
            out["point"] = list(self.point)
        return out


@dataclass(frozen=True)
class Problem:
    """An m-pose, n-path-point mixed synthesis problem (Sec. 3).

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

    @property
    def m(self) -> int:
        """Number of poses."""
        return sum(p.is_pose for p in self.positions)

    @property
    def n(self) -> int:
        """Number of path points."""
        return len(self.positions) - self.m

    @property
    def z(self) -> np.ndarray:
        """All positions as complex numbers, in order."""
        return np.array([p.z for p in self.positions], dtype=complex)

    @property
    def pose_mask(self) -> np.ndarray:
        return np.array([p.is_pose for p in self.positions], dtype=bool)

    @property
    def angles(self) -> np.ndarray:
        """Pose angles, NaN for path points."""
        return np.array([np.nan if p.angle is None else p.angle for p in self.positions])

    @property
    def motion_rows(self) -> int:
        return sum(c.rows for c in self.motion_constraints)

    # -- JSON ---------------------------------------------------------------
    @classmethod
    def from_dict(cls, data: Any) -> "Problem":
        """Build and validate a problem from the JSON structure of the README."""
        if not isinstance(data, dict):
            raise ProblemError("the problem", f"is a {type(data).__name__}", "give a JSON object with a 'positions' list")
        unknown = set(data) - {"name", "positions", "mixed_constraints", "motion_constraints", "description", "source"}
        if unknown:
            raise ProblemError(f"key {sorted(unknown)[0]!r}", "is not a problem key",
                               "use name, positions, mixed_constraints, motion_constraints (and description, source)")
        if "positions" not in data:
            raise ProblemError("'positions'", "is missing", "give a list of {\"x\", \"y\"[, \"angle\"]} objects")
        raw = data["positions"]
        if not isinstance(raw, list) or not raw:
            raise ProblemError("'positions'", "is not a non-empty list", "give a list of {\"x\", \"y\"[, \"angle\"]} objects")
        positions = tuple(_position(p, i) for i, p in enumerate(raw))
        name = data.get("name", "")
        if not isinstance(name, str):
            raise ProblemError("'name'", "is not a string", "give a text name or leave it out")
        mic = _mixed(data.get("mixed_constraints", {}) or {})
        moc_raw = data.get("motion_constraints", []) or []
        if not isinstance(moc_raw, list):
            raise ProblemError("'motion_constraints'", "is not a list", "give a list of constraint objects")
        moc = tuple(_motion(c, i) for i, c in enumerate(moc_raw))
        return cls(positions=positions, name=name, mixed_constraints=mic, motion_constraints=moc)

    def to_dict(self) -> dict:
        out: dict[str, Any] = {"name": self.name, "positions": []}
        for p in self.positions:
            item = {"x": p.x, "y": p.y}
            if p.angle is not None:
                item["angle"] = p.angle
            out["positions"].append(item)
        if self.mixed_constraints.count:
            out["mixed_constraints"] = self.mixed_constraints.to_dict()
        if self.motion_constraints:
            out["motion_constraints"] = [c.to_dict() for c in self.motion_constraints]
        return out


def load_problem(source: str | os.PathLike | dict) -> Problem:
    """Read a problem from a JSON file (or an already parsed dict) and validate it.

    Examples
    --------
    >>> p = load_problem({"name": "tiny", "positions": [{"x": 1, "y": 2}]})
    >>> p.positions[0].z
    (1+2j)
    """
    if isinstance(source, dict):
        return Problem.from_dict(source)
    path = Path(source)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ProblemError(f"file {str(path)!r}", f"cannot be read ({exc.strerror})", "check the path") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ProblemError(f"file {str(path)!r}", f"is not JSON (line {exc.lineno}, column {exc.colno}: {exc.msg})",
                           "fix the JSON syntax") from None
    return Problem.from_dict(data)


def save_problem(problem: Problem, path: str | os.PathLike) -> None:
    """Write a problem as JSON; the file is written beside and renamed, never truncated."""
    write_json_atomic(problem.to_dict(), path)


def write_json_atomic(data: Any, path: str | os.PathLike) -> None:
    """Write ``data`` as JSON to ``path`` through a temporary file and a rename."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent or ".", prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as fh:
            json.dump(data, fh, indent=2)
            fh.write("\n")
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


# -- validation helpers --------------------------------------------------------
def _number(value: Any, field: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ProblemError(field, f"is {value!r}, not a number", "give a finite number")
    if not math.isfinite(value):
        raise ProblemError(field, f"is {value!r}", "give a finite number")
    return float(value)


def _point(value: Any, field: str) -> tuple[float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ProblemError(field, f"is {value!r}, not a point", "give [x, y]")
    return _number(value[0], f"{field}[0]"), _number(value[1], f"{field}[1]")


def _position(value: Any, i: int) -> Position:
    field = f"positions[{i}]"
    if not isinstance(value, dict):
        raise ProblemError(field, f"is {value!r}", "give an object {\"x\": .., \"y\": ..} with an optional \"angle\"")
    unknown = set(value) - {"x", "y", "angle"}
    if unknown:
        raise ProblemError(f"{field}.{sorted(unknown)[0]}", "is not a position key", "use x, y and (for a pose) angle in radians")
    for key in ("x", "y"):
        if key not in value:
            raise ProblemError(f"{field}.{key}", "is missing", "give both x and y")
    angle = value.get("angle")
    return Position(_number(value["x"], f"{field}.x"), _number(value["y"], f"{field}.y"),
                    None if angle is None else _number(angle, f"{field}.angle"))


def _fields(value: Any, field: str, required: tuple[str, ...], optional: tuple[str, ...]) -> dict[str, float]:
    if not isinstance(value, dict):
        raise ProblemError(field, f"is {value!r}", f"give an object with keys {', '.join(required + optional)}")
    unknown = set(value) - set(required) - set(optional)
    if unknown:
        raise ProblemError(f"{field}.{sorted(unknown)[0]}", "is not a known key", f"use {', '.join(required + optional)}")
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
        raise ProblemError(field, f"is {value!r}", "give an object with fixed_pivot, crank and/or coupler")
    unknown = set(value) - {"fixed_pivot", "crank", "coupler"}
    if unknown:
        raise ProblemError(f"{field}.{sorted(unknown)[0]}", "is not a mixed constraint",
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
        raise ProblemError(field, f"is {value!r}", f"give an object with a 'type' among {', '.join(MOTION_CONSTRAINT_TYPES)}")
    kind = value["type"]
    if kind not in MOTION_CONSTRAINT_TYPES:
        raise ProblemError(f"{field}.type", f"is {kind!r}, not a known motion constraint",
                           f"use one of {', '.join(MOTION_CONSTRAINT_TYPES)}")
    (key,) = MOTION_CONSTRAINT_TYPES[kind]
    unknown = set(value) - {"type", key, "frame"}
    if unknown:
        raise ProblemError(f"{field}.{sorted(unknown)[0]}", f"is not a key of {kind}", f"give 'type' and '{key}'")
    expected_frame = "moving" if kind.startswith("moving") else "fixed"
    frame = value.get("frame", expected_frame)
    if frame != expected_frame:
        raise ProblemError(f"{field}.frame", f"is {frame!r}",
                           f"{kind} is given in the {expected_frame} frame; write \"frame\": \"{expected_frame}\" or leave it out")
    if key not in value:
        raise ProblemError(f"{field}.{key}", "is missing", "give two points [[x, y], [x, y]]" if key == "through" else "give [x, y]")
    if key == "through":
        pts = value["through"]
        if not isinstance(pts, (list, tuple)) or len(pts) != 2:
            raise ProblemError(f"{field}.through", f"is {pts!r}", "give two distinct points [[x, y], [x, y]]")
        a, b = _point(pts[0], f"{field}.through[0]"), _point(pts[1], f"{field}.through[1]")
        if math.hypot(a[0] - b[0], a[1] - b[1]) <= 1e-12 * (1 + math.hypot(*a)):
            raise ProblemError(f"{field}.through", "has two equal points", "give two distinct points of the line")
        return MotionConstraint(kind, through=(a, b), frame=frame)
    return MotionConstraint(kind, point=_point(value["point"], f"{field}.point"), frame=frame)
