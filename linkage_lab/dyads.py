"""Dyads from G-manifold coefficients and back (notes, sec. 1), and MOC rows (sec. 2).

* RR: fixed pivot (a, b), moving pivot (u, v) in the moving frame, length l:
  q = [1, -v, u, -b, a, a v - b u, (a u + b v)/2, (u²+v²+a²+b²-l²)/4].
* PR: moving point (u, v) slides on the fixed line L1 X + L2 Y + L3 = 0:
  q = [0, 0, 0, 2 L2, -2 L1, 2(L2 u - L1 v), -(L1 u + L2 v), L3].
* RP: fixed point (c1, c2) lies on the moving-frame line M1 u + M2 v + M3 = 0:
  q = [0, 2 M2, -2 M1, 0, 0, 2(M1 c2 - M2 c1), -(M1 c1 + M2 c2), M3].

q1 = 0 marks a prismatic joint; which pair of (q2, q3), (q4, q5) vanishes tells
PR from RP.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .problem import MotionConstraint

__all__ = ["PRISMATIC_TOL", "Dyad", "dyad_from_q", "rr_from_q", "q_rr", "q_rr_values", "q_pr_values", "q_rp_values", "q_from_rr",
           "q_from_pr", "q_from_rp", "q_from_dyad", "motion_constraint_rows", "meets_constraint"]

PRISMATIC_TOL = 1e-9  # |q1| / |q| below this is a prismatic dyad


@dataclass(frozen=True)
class Dyad:
    """One dyad of a four-bar, in the fixed frame and the moving (coupler) frame.

    Attributes
    ----------
    type : str
        "RR", "PR" (slider on a fixed line) or "RP" (moving line through a fixed point).
    q : ndarray (8,)
        Its G-manifold coefficients (Eq. 30), unit norm.
    fixed_pivot : complex or None
        RR: the fixed pivot; RP: the fixed point the moving line passes through.
    moving_pivot : complex or None
        RR: the moving pivot in the moving frame; PR: the sliding point (moving frame).
    length : float or None
        RR: link length.
    line : tuple or None
        PR: (L1, L2, L3) of the fixed line; RP: (M1, M2, M3) of the moving-frame line,
        with (L1, L2) (or (M1, M2)) of unit length.

    Examples
    --------
    >>> d = dyad_from_q(q_from_rr(-3 + 0j, 1 + 2j, 2.0))
    >>> d.type, d.is_revolute, d.fixed_pivot, round(d.length, 12)
    ('RR', True, (-3+0j), 2.0)
    """

    type: str
    q: np.ndarray
    fixed_pivot: complex | None = None
    moving_pivot: complex | None = None
    length: float | None = None
    line: tuple[float, float, float] | None = None

    @property
    def is_revolute(self) -> bool:
        return self.type == "RR"


def dyad_from_q(q: np.ndarray, tol: float = PRISMATIC_TOL) -> Dyad | None:
    """Read a dyad off G-manifold coefficients; None if q is no real dyad.

    Parameters
    ----------
    q : array (8,)
        G-manifold coefficients of any scale.
    tol : float
        |q1| / |q| at or below this is a prismatic dyad.

    Returns
    -------
    Dyad or None
        An RR, PR or RP dyad (q normalized, q1 >= 0), or None where q is no real dyad.

    Examples
    --------
    >>> d = dyad_from_q(q_from_rr(0.5 + 1j, 2 - 1j, 3.0))
    >>> d.type, d.fixed_pivot, d.moving_pivot, round(d.length, 12)
    ('RR', (0.5+1j), (2-1j), 3.0)
    """
    # 8 numbers: plain floats (numpy's cost per call on arrays this small is many times the arithmetic)
    if not isinstance(q, list):
        q = np.asarray(q, dtype=float).tolist()
    if not all(map(math.isfinite, q)):
        return None
    norm = math.hypot(*q)
    if norm == 0 or norm == math.inf:
        return None
    q = [v / norm for v in q]
    q1, q2, q3, q4, q5, q6, q7, q8 = q
    if abs(q1) > tol:
        u, v, a, b = q3 / q1, -q2 / q1, q5 / q1, -q4 / q1
        l2 = u * u + v * v + a * a + b * b - 4 * (q8 / q1)
        if l2 <= 0:
            return None
        return Dyad("RR", np.array(q if q1 > 0 else [-v for v in q]), complex(a, b), complex(u, v), math.sqrt(l2))
    s23, s45 = math.hypot(q2, q3), math.hypot(q4, q5)
    if max(s23, s45) <= tol:
        return None  # only an orientation condition: no dyad
    if s23 <= s45:  # PR: [[2 L2, -2 L1], [-L1, -L2]] (u, v) = (q6, q7), by Cramer's rule
        L1, L2, L3 = -q5 / 2, q4 / 2, q8
        det = -2 * (L1 * L1 + L2 * L2)
        u, v = (2 * L1 * q7 - L2 * q6) / det, (2 * L2 * q7 + L1 * q6) / det
        k = math.hypot(L1, L2)
        return Dyad("PR", np.array(q), moving_pivot=complex(u, v), line=(L1 / k, L2 / k, L3 / k))
    # RP: [[-2 M2, 2 M1], [-M1, -M2]] (c1, c2) = (q6, q7)
    M1, M2, M3 = -q3 / 2, q2 / 2, q8
    det = 2 * (M1 * M1 + M2 * M2)
    c1, c2 = (-M2 * q6 - 2 * M1 * q7) / det, (M1 * q6 - 2 * M2 * q7) / det
    k = math.hypot(M1, M2)
    return Dyad("RP", np.array(q), fixed_pivot=complex(c1, c2), line=(M1 / k, M2 / k, M3 / k))


def rr_from_q(q: np.ndarray, tol: float = PRISMATIC_TOL):
    """RR dyads read off unit G-manifold coefficients with leading batch axes (notes, sec. 1).

    The readable, stacked form of :func:`dyad_from_q`'s RR case: with q1 != 0,
    the moving pivot is u + j v = (q3 - j q2) / q1, the fixed pivot
    a + j b = (q5 - j q4) / q1 and the squared length u² + v² + a² + b² - 4 q8 / q1.

    Parameters
    ----------
    q : ndarray (..., 8)
        Unit coefficient vectors.
    tol : float
        |q1| at or below this is a prismatic dyad (as in :func:`dyad_from_q`).

    Returns
    -------
    fixed_pivot, moving_pivot : ndarray of complex (...)
    length : ndarray (...)
        0 where the squared length is not positive.
    revolute, real : ndarray of bool (...)
        |q1| > tol; and revolute with a positive squared length (a real RR dyad).

    Examples
    --------
    >>> q = q_from_rr(0.5 + 1j, 2 - 1j, 3.0)
    >>> fixed, moving, length, revolute, real = rr_from_q(np.stack([q, -q]) / np.linalg.norm(q))
    >>> fixed.round(12).tolist(), moving.round(12).tolist(), length.round(12).tolist(), real.tolist()
    ([(0.5+1j), (0.5+1j)], [(2-1j), (2-1j)], [3.0, 3.0], [True, True])
    """
    q1 = q[..., 0]
    revolute = np.abs(q1) > tol
    p = q / np.where(revolute, q1, 1.0)[..., None]
    u, v, a, b = p[..., 2], -p[..., 1], p[..., 4], -p[..., 3]
    l2 = u * u + v * v + a * a + b * b - 4 * p[..., 7]
    return a + 1j * b, u + 1j * v, np.sqrt(np.where(l2 > 0, l2, 0.0)), revolute, revolute & (l2 > 0)


def q_rr(fixed_pivot: np.ndarray, moving_pivot: np.ndarray, length: np.ndarray) -> np.ndarray:
    """G-manifold coefficients of RR dyads with leading batch axes, q1 = 1: :func:`q_rr_values` stacked.

    Parameters
    ----------
    fixed_pivot, moving_pivot : array of complex (...)
        Fixed frame, and moving frame (relative to the coupler point).
    length : array (...)

    Returns
    -------
    ndarray (..., 8)

    Examples
    --------
    >>> bool(np.allclose(q_rr(np.array([0.5 + 1j]), np.array([2 - 1j]), np.array([3.0]))[0],
    ...                  q_rr_values(0.5 + 1j, 2 - 1j, 3.0)))
    True
    """
    a, b = np.real(fixed_pivot), np.imag(fixed_pivot)
    u, v = np.real(moving_pivot), np.imag(moving_pivot)
    return np.stack([np.ones_like(a), -v, u, -b, a, a * v - b * u, (a * u + b * v) / 2,
                     (u * u + v * v + a * a + b * b - length ** 2) / 4], axis=-1)


def q_rr_values(fixed_pivot: complex, moving_pivot: complex, length: float) -> list[float]:
    """:func:`q_from_rr` as a list of floats (the one-dyad fast form; :func:`q_rr` stacks it).

    Parameters
    ----------
    fixed_pivot, moving_pivot : complex
        Fixed frame, and moving frame.
    length : float

    Returns
    -------
    list of 8 float

    Examples
    --------
    >>> q_rr_values(1 + 0j, 1j, 1.0)
    [1.0, -1.0, 0.0, -0.0, 1.0, 1.0, 0.0, 0.25]
    """
    a, b = fixed_pivot.real, fixed_pivot.imag
    u, v = moving_pivot.real, moving_pivot.imag
    return [1.0, -v, u, -b, a, a * v - b * u, (a * u + b * v) / 2, (u * u + v * v + a * a + b * b - length**2) / 4]


def q_pr_values(line: tuple[float, float, float], moving_pivot: complex) -> list[float]:
    """:func:`q_from_pr` as a list of floats.

    Parameters
    ----------
    line : (float, float, float)
        L1 x + L2 y + L3 = 0, (L1, L2) a unit normal, fixed frame.
    moving_pivot : complex
        Moving frame.

    Returns
    -------
    list of 8 float

    Examples
    --------
    >>> q_pr_values((0.0, 1.0, 0.0), 2 + 0j)[:5]
    [0.0, 0.0, 0.0, 2.0, -0.0]
    """
    L1, L2, L3 = line
    u, v = moving_pivot.real, moving_pivot.imag
    return [0.0, 0.0, 0.0, 2 * L2, -2 * L1, 2 * (L2 * u - L1 * v), -(L1 * u + L2 * v), L3]


def q_rp_values(fixed_pivot: complex, line: tuple[float, float, float]) -> list[float]:
    """:func:`q_from_rp` as a list of floats.

    Parameters
    ----------
    fixed_pivot : complex
    line : (float, float, float)
        M1 u + M2 v + M3 = 0 in the moving frame, (M1, M2) a unit normal.

    Returns
    -------
    list of 8 float

    Examples
    --------
    >>> q_rp_values(1 + 0j, (1.0, 0.0, 0.0))[:3]
    [0.0, 0.0, -2.0]
    """
    M1, M2, M3 = line
    c1, c2 = fixed_pivot.real, fixed_pivot.imag
    return [0.0, 2 * M2, -2 * M1, 0.0, 0.0, 2 * (M1 * c2 - M2 * c1), -(M1 * c1 + M2 * c2), M3]


def q_from_rr(fixed_pivot: complex, moving_pivot: complex, length: float) -> np.ndarray:
    """G-manifold coefficients of an RR dyad, q1 = 1 (notes, sec. 1).

    Parameters
    ----------
    fixed_pivot, moving_pivot : complex
        Fixed frame, and moving frame (relative to the coupler point).
    length : float

    Returns
    -------
    ndarray (8,)

    Examples
    --------
    >>> dyad_from_q(q_from_rr(1 + 0j, 1j, 1.0)).fixed_pivot
    (1+0j)
    """
    return np.array(q_rr_values(fixed_pivot, moving_pivot, length))


def q_from_pr(line: tuple[float, float, float], moving_pivot: complex) -> np.ndarray:
    """Coefficients of a PR dyad: moving point ``moving_pivot`` on the fixed ``line``.

    Parameters
    ----------
    line : (float, float, float)
        Unit normal and offset, fixed frame.
    moving_pivot : complex
        Moving frame.

    Returns
    -------
    ndarray (8,)

    Examples
    --------
    >>> dyad_from_q(q_from_pr((0.0, 1.0, -1.0), 2 + 0j)).type
    'PR'
    """
    return np.array(q_pr_values(line, moving_pivot))


def q_from_rp(fixed_pivot: complex, line: tuple[float, float, float]) -> np.ndarray:
    """Coefficients of an RP dyad: the moving-frame ``line`` passes through ``fixed_pivot``.

    Parameters
    ----------
    fixed_pivot : complex
    line : (float, float, float)
        Unit normal and offset, moving frame.

    Returns
    -------
    ndarray (8,)

    Examples
    --------
    >>> dyad_from_q(q_from_rp(1 + 0j, (1.0, 0.0, 0.5))).type
    'RP'
    """
    return np.array(q_rp_values(fixed_pivot, line))


def q_from_dyad(dyad: Dyad) -> np.ndarray:
    """Coefficients of any dyad (inverse of :func:`dyad_from_q`, up to scale).

    Parameters
    ----------
    dyad : Dyad

    Returns
    -------
    ndarray (8,)

    Examples
    --------
    >>> q = q_from_rr(0.5 + 1j, 2 - 1j, 3.0)
    >>> bool(np.allclose(q_from_dyad(dyad_from_q(q)), q))
    True
    """
    if dyad.type == "RR":
        return q_from_rr(dyad.fixed_pivot, dyad.moving_pivot, dyad.length)
    if dyad.type == "PR":
        return q_from_pr(dyad.line, dyad.moving_pivot)
    return q_from_rp(dyad.fixed_pivot, dyad.line)


def motion_constraint_rows(constraints) -> np.ndarray:
    """Linear rows C with C q = 0 for the MOC (notes, sec. 2); shape (rows, 8).

    Parameters
    ----------
    constraints : sequence of MotionConstraint

    Returns
    -------
    ndarray (rows, 8)

    Examples
    --------
    >>> from linkage_lab.problem import MotionConstraint
    >>> C = motion_constraint_rows([MotionConstraint("fixed_pivot_at", point=(2.0, 3.0))])
    >>> bool(np.allclose(C @ q_from_rr(2 + 3j, 1j, 1.0), 0))
    True
    """
    rows = []
    for c in constraints:
        r = np.zeros(8)
        if c.type == "fixed_pivot_on_line":
            L1, L2, L3 = c.line()
            r[[4, 3, 0]] = L1, -L2, L3
            rows.append(r)
        elif c.type == "fixed_pivot_at":
            X0, Y0 = c.point
            r1, r2 = np.zeros(8), np.zeros(8)
            r1[[4, 0]] = 1, -X0
            r2[[3, 0]] = 1, Y0
            rows += [r1, r2]
        elif c.type == "moving_pivot_on_line":
            M1, M2, M3 = c.line()
            r[[2, 1, 0]] = M1, -M2, M3
            rows.append(r)
        elif c.type == "moving_pivot_at":
            U0, V0 = c.point
            r1, r2 = np.zeros(8), np.zeros(8)
            r1[[2, 0]] = 1, -U0
            r2[[1, 0]] = 1, V0
            rows += [r1, r2]
    return np.array(rows).reshape(-1, 8)


def meets_constraint(dyad: Dyad, constraint: MotionConstraint, tol: float) -> bool:
    """Whether a dyad meets a MOC geometrically, not only through a vanishing row.

    A prismatic dyad makes some MOC rows vanish identically (its pivot lies at
    infinity): a fixed-pivot line lets through every RP dyad and PR dyads
    perpendicular to it. Such a dyad meets the row but not the constraint.

    Parameters
    ----------
    dyad : Dyad
    constraint : MotionConstraint
    tol : float
        Largest distance of the pivot from the constraint's point or line.

    Returns
    -------
    bool

    Examples
    --------
    >>> from linkage_lab.problem import MotionConstraint
    >>> on_x_axis = MotionConstraint("fixed_pivot_on_line", through=((0.0, 0.0), (1.0, 0.0)))
    >>> d = Dyad("RR", None, 2 + 0j, 1j, 1.0)
    >>> meets_constraint(d, on_x_axis, 1e-9), meets_constraint(Dyad("PR", None, moving_pivot=0j,
    ...                                                          line=(0.0, 1.0, 0.0)), on_x_axis, 1e-9)
    (True, False)
    """
    kind = constraint.type
    if kind.startswith("fixed"):
        if dyad.type == "PR":
            return False
        p = dyad.fixed_pivot
    else:
        if dyad.type == "RP":
            return False
        p = dyad.moving_pivot
    if kind.endswith("_at"):
        return abs(p - complex(*constraint.point)) <= tol
    L1, L2, L3 = constraint.line()
    return abs(L1 * p.real + L2 * p.imag + L3) <= tol
