"""Reading and writing: problems and results as JSON files, results as JSON data.

Problem files follow the README's problem format (:meth:`Problem.from_dict`
parses and validates them); results are written as what
:meth:`SynthesisResult.to_dict <linkage_lab.results.SynthesisResult.to_dict>`
returns, atomically (a failure never leaves a half-written file).

JSON contract of a result (keys other tools read; see README "Result format"):

* ``orientations`` -- one angle per position: given at poses, computed at path
  points, for the orientation set of the best linkage;
* ``dyads`` -- each with ``type`` and its pivots in the fixed frame at the
  configuration of position 1 (coupler point at position 1, moving-frame angle
  the set's orientation of position 1), as the paper's Tables 4, 6, 8 and 10;
  prismatic dyads carry a ``line`` (two points it passes through) instead of
  the pivot at infinity;
* ``linkages`` -- best first (``rank_by``: "quality" or "error"), each stating
  one assembled configuration of itself at position 1 (on its circuit, nearest to
  it, or with the crank at a carried crank MIC's direction),
  its errors, its ``score`` and ``quality`` terms (:mod:`linkage_lab.quality`) and
  the ``mic`` it carries; each dyad says its ``role`` ("mic": it carries every
  given MIC in each linkage it drives; "input", "output" or "both").
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from .dyads import Dyad
from .errors import ProblemError
from .input_link import given_mic
from .problem import MAX_POSITIONS, Position, Problem, validate_problem  # noqa: F401 (Position: the doctests)

__all__ = ["MAX_FILE_BYTES", "RESULT_KEYS", "load_problem", "save_problem", "save_result", "load_result",
           "write_json_atomic", "result_to_dict", "point_xy", "dyad_to_dict", "line_points", "moving_line_in_fixed_frame"]

#: Largest problem file read (bytes): ample for MAX_POSITIONS positions with pretty-printing.
MAX_FILE_BYTES = 16 * 2**20
RESULT_KEYS = ("orientations", "dyads", "linkages", "notes")


def load_problem(source: str | os.PathLike | dict | bytes) -> Problem:
    """Read a problem from a JSON file (or an already parsed dict, or raw bytes) and validate it.

    Parameters
    ----------
    source : str, path, dict or bytes
        A file in the README's problem format, its contents, or the parsed JSON.

    Returns
    -------
    Problem

    Raises
    ------
    ProblemError
        For a file that cannot be read, is not UTF-8 text or not JSON, and for
        every invalid field (see :func:`validate_problem`).

    Examples
    --------
    >>> p = load_problem({"name": "tiny", "positions": [{"x": 1, "y": 2}]})
    >>> p.positions[0].z
    (1+2j)
    >>> load_problem(b'{"positions": [{"x": 1, "y": NaN}]}')
    Traceback (most recent call last):
    ...
    linkage_lab.errors.ProblemError: positions[0].y is nan: give a finite number
    """
    if not isinstance(source, (str, os.PathLike, bytes, bytearray)):
        return Problem.from_dict(source)  # already parsed: a dict (anything else is refused there)
    if isinstance(source, (bytes, bytearray)):
        where, raw = "the document", bytes(source)
    else:
        path = Path(source)
        where = f"file {str(path)!r}"
        try:
            raw = path.read_bytes()
        except OSError as exc:
            raise ProblemError(where, f"cannot be read ({exc.strerror or type(exc).__name__})", "check the path") from None
    if len(raw) > MAX_FILE_BYTES:
        raise ProblemError(where, f"has {len(raw)} bytes, more than the cap of {MAX_FILE_BYTES}",
                           f"give at most {MAX_POSITIONS} positions")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ProblemError(where, f"is not UTF-8 text (byte {exc.start})", "save the problem as UTF-8 JSON") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ProblemError(where, f"is not JSON (line {exc.lineno}, column {exc.colno}: {exc.msg})",
                           "fix the JSON syntax") from None
    except RecursionError:
        raise ProblemError(where, "is nested too deeply to be a problem", "give the structure of the README") from None
    return Problem.from_dict(data)


def save_problem(problem: Problem, path: str | os.PathLike) -> None:
    """Write a problem as JSON; the file is written beside and renamed, never truncated.

    Parameters
    ----------
    problem : Problem
        Validated first, so what is saved loads back equal.
    path : str or path

    Returns
    -------
    None

    Examples
    --------

    >>> import tempfile, pathlib
    >>> p = Problem((Position(0.1, 0.2, 0.3), Position(1.0, 2.0)), name="two")
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "p.json"
    >>> save_problem(p, f); load_problem(f) == p
    True
    """
    write_json_atomic(validate_problem(problem).to_dict(), path)


def save_result(result: Any, path: str | os.PathLike) -> None:
    """Write a synthesis result (its ``to_dict()``, the ``--json`` object) atomically.

    Every number must be finite: a NaN or infinity raises ``ValueError`` and
    leaves any existing file untouched. :func:`load_result` reads it back equal.

    Parameters
    ----------
    result : SynthesisResult or dict
        A result, or its ``to_dict()``.
    path : str or path

    Returns
    -------
    None

    Examples
    --------
    >>> import tempfile, pathlib
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "r.json"
    >>> data = {"orientations": [0.5], "dyads": [], "linkages": [], "notes": ["none"]}
    >>> save_result(data, f); load_result(f) == data
    True
    """
    data = result.to_dict() if hasattr(result, "to_dict") else result
    if not isinstance(data, dict):
        raise ProblemError("result", f"is a {type(data).__name__}", "pass a SynthesisResult or its to_dict()")
    write_json_atomic(data, path)


def load_result(path: str | os.PathLike) -> dict:
    """Read a result written by :func:`save_result` (or ``--json``): the same dict as ``to_dict()``.

    Parameters
    ----------
    path : str or path

    Returns
    -------
    dict
        The result's JSON data (see the README's "Result format").

    Examples
    --------
    >>> import tempfile, pathlib
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "r.json"
    >>> _ = f.write_text('{"orientations": [], "dyads": [], "linkages": [], "notes": []}')
    >>> sorted(load_result(f))
    ['dyads', 'linkages', 'notes', 'orientations']

    Raises
    ------
    ProblemError
        If the file cannot be read, is not JSON, or lacks the result keys.
    """
    path = Path(path)
    where = f"file {str(path)!r}"
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ProblemError(where, f"cannot be read ({exc.strerror or type(exc).__name__})", "check the path") from None
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError) as exc:
        raise ProblemError(where, f"is not a JSON result ({type(exc).__name__})", "give a file written by save_result or --json") from None
    missing = [k for k in RESULT_KEYS if not isinstance(data, dict) or k not in data]
    if missing:
        raise ProblemError(where, f"has no {missing[0]!r}", "give a file written by save_result or --json")
    return data


def write_json_atomic(data: Any, path: str | os.PathLike) -> None:
    """Write ``data`` as JSON to ``path`` through a temporary file and a rename.

    The temporary file sits beside ``path``, is flushed to disk and renamed over
    it, so a failure at any point (a value that is not JSON, a NaN, a full disk)
    leaves an existing file as it was and no temporary file behind. The new file
    gets the mode an ordinary write would give it (the existing file's, or 0666
    less the umask).

    Parameters
    ----------
    data : JSON-serializable
        Every number finite (``allow_nan=False``).
    path : str or path

    Returns
    -------
    None

    Examples
    --------
    >>> import tempfile, pathlib, json
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "d.json"
    >>> write_json_atomic({"a": [1, 2]}, f); json.loads(f.read_text())
    {'a': [1, 2]}
    >>> write_json_atomic({"a": float("nan")}, f)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: Out of range float values are not JSON compliant...
    >>> json.loads(f.read_text())   # untouched
    {'a': [1, 2]}
    """
    path = Path(path)
    try:
        mode = os.stat(path).st_mode & 0o7777
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        mode = 0o666 & ~umask
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            json.dump(data, fh, indent=2, allow_nan=False)
            fh.write("\n")
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise



# -- results as JSON data ------------------------------------------------------
def point_xy(p) -> list[float] | None:
    """A complex point as ``[x, y]`` (None stays None).

    Parameters
    ----------
    p : complex or None

    Returns
    -------
    list of float, or None

    Examples
    --------
    >>> point_xy(1 - 2j), point_xy(None)
    ([1.0, -2.0], None)
    """
    return None if p is None else [float(np.real(p)), float(np.imag(p))]


def _c(z) -> list[float]:
    return [float(z.real), float(z.imag)]


def _opt(v):
    return None if v is None else float(v)


def line_points(line, near: complex) -> list[list[float]]:
    """Two points of the line L1 X + L2 Y + L3 = 0: the foot of ``near`` and one unit along it.

    Parameters
    ----------
    line : (float, float, float)
        L1, L2, L3 with (L1, L2) a unit normal.
    near : complex

    Returns
    -------
    list of [x, y]

    Examples
    --------
    >>> line_points((0.0, 1.0, -2.0), 3 + 5j)   # the line y = 2
    [[3.0, 2.0], [2.0, 2.0]]
    """
    L1, L2, L3 = line
    n = complex(L1, L2)
    foot = near - (L1 * near.real + L2 * near.imag + L3) * n
    return [point_xy(foot), point_xy(foot + 1j * n)]


def moving_line_in_fixed_frame(line, point: complex, angle: float) -> tuple[float, float, float]:
    """A moving-frame line M1 u + M2 v + M3 = 0 placed by the pose (point, angle).

    Parameters
    ----------
    line : (float, float, float)
        M1, M2, M3 in the moving frame, (M1, M2) a unit normal.
    point : complex
        The coupler point (origin of the moving frame) in the fixed frame.
    angle : float
        The moving frame's angle.

    Returns
    -------
    (float, float, float)
        The same line in the fixed frame.

    Examples
    --------
    >>> [round(float(v), 12) + 0.0 for v in moving_line_in_fixed_frame((1.0, 0.0, 0.0), 2 + 0j, np.pi / 2)]
    [0.0, 1.0, 0.0]
    """
    M1, M2, M3 = line
    n = complex(M1, M2) * np.exp(1j * angle)
    return n.real, n.imag, M3 - (n.real * point.real + n.imag * point.imag)


def dyad_to_dict(d: Dyad, point: complex, angle: float) -> dict:
    """A dyad's JSON entry, its pivots placed with the coupler frame at (point, angle).

    Parameters
    ----------
    d : Dyad
    point : complex
        The coupler point at the configuration shown (position 1 in a result).
    angle : float
        The moving frame's angle there.

    Returns
    -------
    dict
        ``type``, the pivots in the fixed frame (a ``line`` of two points for a
        prismatic joint), their moving-frame coordinates and ``q``.

    Examples
    --------
    >>> from linkage_lab.dyads import dyad_from_q, q_from_rr
    >>> entry = dyad_to_dict(dyad_from_q(q_from_rr(-3 + 0j, -1 + 2j, 2.0)), 1 + 0j, 0.0)
    >>> entry["type"], entry["fixed_pivot"], entry["moving_pivot"], round(entry["length"], 12)
    ('RR', [-3.0, 0.0], [0.0, 2.0], 2.0)
    """
    rot = np.exp(1j * angle)
    out: dict = {"type": d.type}
    if d.type == "RR":
        out.update(fixed_pivot=point_xy(d.fixed_pivot), moving_pivot=point_xy(point + rot * d.moving_pivot),
                   length=float(d.length), moving_pivot_local=point_xy(d.moving_pivot))
    elif d.type == "PR":
        out.update(line=line_points(d.line, point + rot * d.moving_pivot),
                   moving_pivot=point_xy(point + rot * d.moving_pivot), moving_pivot_local=point_xy(d.moving_pivot))
    else:
        fixed_line = moving_line_in_fixed_frame(d.line, point, angle)
        out.update(fixed_pivot=point_xy(d.fixed_pivot), line=line_points(fixed_line, d.fixed_pivot),
                   line_local=[float(v) for v in d.line])
    out["q"] = [float(v) for v in d.q]
    return out


def result_to_dict(result) -> dict:
    """The whole result as plain JSON data (what ``linkage-lab solve --json`` prints).

    Parameters
    ----------
    result : SynthesisResult

    Returns
    -------
    dict
        The keys of the module text: ``orientations``, ``dyads``, ``linkages``,
        ``notes``, and ``name``, ``case``, ``orientation_sets``.

    Examples
    --------
    >>> from linkage_lab.mechanisms import random_grashof_fourbar, sample_problem
    >>> from linkage_lab.synthesis import synthesize
    >>> rng = np.random.default_rng(2)
    >>> data = result_to_dict(synthesize(sample_problem(random_grashof_fourbar(rng), 3, 5, rng)))
    >>> len(data["orientations"]), data["linkages"][0]["mean_path_error"] < 0.1
    (8, True)
    """
    problem = result.problem
    z = problem.z
    frame = result.frame
    sets = []
    for s in result.orientation_sets:
        msp = None
        if s.msp is not None:
            k, c = frame.scale, frame.center
            msp = {"z1": _c(s.msp.z1 / k), "z2": _c(s.msp.z2 * k - c), "z3": _c(s.msp.z3 * k),
                   "case": s.msp.case, "residual": float(s.msp.residual)}
        sets.append({"sense": s.sense, "orientations": [float(v) for v in s.orientations],
                     "modulus": [float(v) for v in s.modulus], "msp": msp,
                     "singular_values": [float(v) for v in s.fit.singular_values], "reached_by": s.reached_by})
    dyads = []
    # a dyad fitted to carry the MIC that drives a linkage missing part of it (with a crank MIC: a circuit that
    # never points the crank at its direction) does not carry it there: its role says so
    given = set(given_mic(problem.mixed_constraints))
    lost = {l.dyads[0] for l in result.linkages if not given <= set(l.mic)}
    for i, (d, k, role) in enumerate(zip(result.dyads, result.dyad_sets, result.dyad_roles)):
        entry = dyad_to_dict(d, z[0], float(result.orientation_sets[k].orientations[0]))
        entry["orientation_set"] = k
        entry["sense"] = result.orientation_sets[k].sense
        entry["role"] = "input" if role == "mic" and i in lost else role
        dyads.append(entry)
    linkages = []
    for l in result.linkages:
        conf = l.configuration
        fb = l.fourbar
        item = {"dyads": list(l.dyads), "orientation_set": l.orientation_set,
                "sense": result.orientation_sets[l.orientation_set].sense,
                "mean_path_error": l.mean_path_error, "max_angle_error": _opt(l.max_angle_error),
                "circuit": l.circuit, "grashof": l.grashof,
                "fixed_pivots": [point_xy(p) for p in conf["fixed"]],
                "moving_pivots": [point_xy(p) for p in conf["moving"]],
                "coupler_point": point_xy(conf["point"]), "coupler_angle": float(conf["angle"]),
                "link_lengths": {k: float(v) for k, v in fb.link_lengths().items()},
                "path_errors": [float(v) for v in l.errors.path_errors],
                "angle_errors": [None if np.isnan(v) else float(v) for v in l.errors.angle_errors],
                "refined": bool(l.refined), "mic": list(l.mic), "score": float(l.score),
                "quality": l.quality.to_dict()}
        if l.defects is not None:
            item["defects"] = l.defects.to_dict()
        if fb.output.type == "PR":
            item["output_line"] = line_points(fb.output.line, conf["moving"][1])
        elif fb.output.type == "RP":
            item["output_line"] = line_points(moving_line_in_fixed_frame(fb.output.line, conf["point"], conf["angle"]),
                                              fb.output.fixed_pivot)
        linkages.append(item)
    best = result.best_set if result.linkages else 0
    return {"name": problem.name, "case": result.case.to_dict(),
            "orientations": [float(v) for v in result.orientation_sets[best].orientations] if result.orientation_sets else [],
            "orientation_sets": sets, "dyads": dyads, "linkages": linkages, "rank_by": result.rank_by,
            "notes": list(result.notes)}


