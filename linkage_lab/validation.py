"""The checks every problem passes, however it was built, and the reading of its JSON.

A problem (:class:`linkage_lab.problem.Problem`) is checked where it enters:
:func:`linkage_lab.problem.validate_problem` (which the loader, the savers,
:func:`~linkage_lab.synthesis.synthesize` and :func:`~linkage_lab.batch.stack_problems`
call) runs :func:`check_problem`; :meth:`Problem.from_dict
<linkage_lab.problem.Problem.from_dict>` reads the README's JSON format with
:func:`problem_fields` first. Besides the types and finiteness of every number,
the checks refuse what no synthesis can use: more than ``MAX_POSITIONS``
positions, all positions at one point, a position repeating the one before it
(or the last repeating the first: a closed path is listed once around), and
malformed MIC or MOC. Collinear positions are accepted: a straight path is a
task for a slider or a straight-line linkage, and poses along a line with
changing angles are an ordinary motion task. Too few positions for a cell of
Table 1 is left to :func:`linkage_lab.synthesis.classify`, which says what to add.

The rules on where the positions lie (:func:`spread_faults`) take leading batch
axes: :func:`check_arrays` applies them, and the finiteness of every
coordinate, to the stacked arrays of :func:`linkage_lab.batch.solve_batch` at
once, naming the entry (``z[3, 1]``) as the batch's arrays index it.

Every refusal is a :class:`~linkage_lab.errors.ProblemError` that names the
field as the problem file names it and the fix.

This module knows the problem's records (:mod:`linkage_lab.records`), not the
:class:`~linkage_lab.problem.Problem` class: ``problem`` imports it, not the
other way round.
"""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np

from .errors import ProblemError
from .records import Coupler, Crank, MixedConstraints, MotionConstraint, Position

__all__ = ["MAX_POSITIONS", "SAME_POINT", "REPEAT", "COORD_MAX", "PROBLEM_KEYS", "APPLIES_TO", "DYAD_TYPES",
           "MOTION_CONSTRAINT_TYPES", "problem_fields", "check_problem", "spread_faults", "check_arrays"]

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



def problem_fields(data: Any) -> dict:
    """The fields of a problem read from the JSON structure of the README, each type-checked.

    What :meth:`Problem.from_dict <linkage_lab.problem.Problem.from_dict>`
    builds the problem from (and then validates with :func:`check_problem`).

    Parameters
    ----------
    data : dict
        The parsed JSON of a problem file.

    Returns
    -------
    dict
        Keyword arguments of :class:`~linkage_lab.problem.Problem`.

    Raises
    ------
    ProblemError
        Naming the offending key and the fix.

    Examples
    --------
    >>> fields = problem_fields({"name": "two", "positions": [{"x": 0, "y": 0, "angle": 0.1}, {"x": 1, "y": 0}]})
    >>> fields["name"], fields["positions"][0]
    ('two', Position(x=0.0, y=0.0, angle=0.1))
    >>> problem_fields({"positions": [{"x": 0, "y": "1"}]})
    Traceback (most recent call last):
    ...
    linkage_lab.errors.ProblemError: positions[0].y is '1', not a number: give a finite number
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
    return {"positions": positions, "mixed_constraints": mic, "motion_constraints": moc, **text,
            "dyad_types": types, "max_size": size}


def check_problem(problem: Any) -> None:
    """Every check of :func:`linkage_lab.problem.validate_problem` on a problem's fields (module docstring).

    Parameters
    ----------
    problem : Problem
        However it was built (``validate_problem`` has checked that it is one).

    Raises
    ------
    ProblemError
        Naming the field (``positions[3]``, ``mixed_constraints.crank.length``,
        ``motion_constraints[0].through`` ...) and the fix.

    Examples
    --------
    >>> from linkage_lab.problem import Problem
    >>> check_problem(Problem((Position(0, 0), Position(1, 0), Position(0, 0))))
    Traceback (most recent call last):
    ...
    linkage_lab.errors.ProblemError: positions[2] repeats positions[0] (x = 0, y = 0): drop the last position: a closed path is listed once around, the closing chord is implied
    """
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
    if len(pos) > 1:  # every coordinate is a real number by now
        z = problem.z
        one_point, tiny, size, repeats = spread_faults(z)
        if one_point:
            raise ProblemError("'positions'", f"are all at one point ({_xy(z[0])})", _ONE_POINT_FIX)
        if tiny:
            raise ProblemError("'positions'", f"span only {size:.3g} (RMS radius)", _TINY_FIX)
        for i in np.flatnonzero(repeats):
            if i < len(z) - 1:
                raise ProblemError(f"positions[{i + 1}]", f"repeats positions[{i}] ({_xy(z[i])})", _REPEAT_FIX)
            raise ProblemError(f"positions[{i}]", f"repeats positions[0] ({_xy(z[0])})", _CLOSED_FIX)
    _check_mixed(problem.mixed_constraints)
    mocs = problem.motion_constraints
    if not isinstance(mocs, (tuple, list)):
        raise ProblemError("motion_constraints", f"is {_show(mocs)}, not a sequence", "give a tuple of MotionConstraint")
    for i, c in enumerate(mocs):
        _check_motion(c, i)
    _check_bounds(problem.dyad_types, problem.max_size)


_ONE_POINT_FIX = ("give positions spread along the path: a coupler turning about one point is a single revolute "
                 "joint, not a four-bar task")
_TINY_FIX = f"give them in a smaller unit: the spread must be at least {1 / COORD_MAX:g}"
_REPEAT_FIX = "remove the duplicate: positions are ordered along the path, each listed once"
_CLOSED_FIX = "drop the last position: a closed path is listed once around, the closing chord is implied"


def spread_faults(z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Where positions lie that no synthesis can use, with leading batch axes: the rules of :func:`check_problem`.

    Positions are all at one point when none is farther from the first than
    ``SAME_POINT`` times the largest coordinate's magnitude (rounding); they
    span too little when their RMS radius is below 1 / ``COORD_MAX`` (its
    square would underflow); position j + 1 repeats position j when they are no
    farther apart than ``REPEAT`` times the RMS radius (or ``SAME_POINT`` times
    the magnitude, whichever is larger), and the last repeats the first by the
    same rule (a closed path is listed once around; with two positions that is
    the one pair already compared).

    Parameters
    ----------
    z : ndarray of complex (..., N)
        Finite positions, N >= 2, in path order.

    Returns
    -------
    one_point, tiny : ndarray of bool (...)
        All at one point; spanning too little (and not at one point).
    size : ndarray (...)
        The RMS radius about the centroid.
    repeats : ndarray of bool (..., N)
        Entry j < N - 1: position j + 1 repeats position j; entry N - 1: the last repeats the first.

    Examples
    --------
    >>> one_point, tiny, size, repeats = spread_faults(np.array([[0, 1, 1, 2], [0, 1, 2, 0], [3, 3, 3, 3]], complex))
    >>> one_point.tolist(), tiny.tolist(), repeats.tolist()
    ([False, False, True], [False, False, False], [[False, True, False, False], [False, False, False, True], [True, True, True, True]])
    """
    z = np.asarray(z, dtype=complex)
    magnitude = np.abs(z).max(axis=-1)
    one_point = np.abs(z - z[..., :1]).max(axis=-1) <= SAME_POINT * magnitude
    size = _rms_radius(z)
    tiny = ~one_point & (size < 1 / COORD_MAX)
    tol = np.maximum(REPEAT * size, SAME_POINT * magnitude)
    repeats = np.abs(np.diff(z, axis=-1, append=z[..., :1])) <= tol[..., None]
    if z.shape[-1] < 3:
        repeats[..., -1] = False  # no closing chord apart from the first
    return one_point, tiny, size, repeats


def check_arrays(z: np.ndarray, angles: np.ndarray) -> None:
    """The checks of :func:`check_problem` on the stacked arrays of :func:`linkage_lab.batch.solve_batch`.

    Every coordinate finite and within ±``COORD_MAX`` (as for a problem's
    positions), no infinite angle (NaN marks a path point), and the rules of
    :func:`spread_faults` on every row at once. The first problem that fails is
    named, by its entries in the arrays (``z[i, j]``).

    Parameters
    ----------
    z : ndarray of complex (B, N)
    angles : ndarray (B, N)

    Raises
    ------
    ProblemError
        Naming the entry and the fix.

    Examples
    --------
    >>> check_arrays(np.array([[0, 1, 2], [0, 1, 1]], complex), np.full((2, 3), np.nan))
    Traceback (most recent call last):
    ...
    linkage_lab.errors.ProblemError: z[1, 2] repeats z[1, 1]: remove the duplicate: positions are ordered along the path, each listed once
    """
    coordinate = ~np.isfinite(z) | (np.abs(z.real) > COORD_MAX) | (np.abs(z.imag) > COORD_MAX)
    angle = np.isinf(angles)
    entry = coordinate | angle
    spread = np.zeros(len(z), dtype=bool)
    if z.shape[1] > 1:  # as for a problem: one position lies nowhere wrong
        with np.errstate(invalid="ignore", over="ignore"):  # rows with a bad entry are named by that entry
            one_point, tiny, size, repeats = spread_faults(z)
        spread = one_point | tiny | repeats.any(axis=1)
    bad = entry.any(axis=1) | spread
    if not bad.any():
        return
    # the first problem that fails, with the fault a check of that problem alone finds first: its
    # positions' numbers in order, then where they lie
    i = int(np.flatnonzero(bad)[0])
    if entry[i].any():
        j = int(np.flatnonzero(entry[i])[0])
        if coordinate[i, j]:
            raise ProblemError(f"z[{i}, {j}]", f"is {z[i, j]}", f"give finite positions within ±{COORD_MAX:g}")
        raise ProblemError(f"angles[{i}, {j}]", f"is {angles[i, j]}", "give a finite angle, or NaN at a path point")
    if one_point[i]:
        raise ProblemError(f"z[{i}]", "has all its positions at one point", _ONE_POINT_FIX)
    if tiny[i]:
        raise ProblemError(f"z[{i}]", f"spans only {size[i]:.3g} (RMS radius)", _TINY_FIX)
    j = int(np.flatnonzero(repeats[i])[0])
    N = z.shape[1]
    raise ProblemError(f"z[{i}, {(j + 1) % N}]", f"repeats z[{i}, {j}]", _REPEAT_FIX if j < N - 1 else _CLOSED_FIX)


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


def _rms_radius(z: np.ndarray) -> np.ndarray:
    """RMS distance from the centroid of positions (..., N), without overflow or underflow of the squares."""
    d = np.abs(z - z.mean(axis=-1, keepdims=True))
    top = d.max(axis=-1)
    scaled = d / np.where(top > 0, top, 1.0)[..., None]
    return top * np.sqrt(np.mean(scaled ** 2, axis=-1))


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
