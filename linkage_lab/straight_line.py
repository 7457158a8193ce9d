"""Hoekens' straight-line linkage placed on a segment: a start for collinear path points.

Pure path synthesis of a few collinear points may find no real dyad at all:
six points on a line give no MSP input link (Eq. 16 has no consistent
solution for a task curve that is a segment), so neither the algebra nor the
refinement has a linkage to start from. The classical answer to that task is
a straight-line linkage. Hoekens' (1926) is a crank-rocker, a cognate of
Chebyshev's: ground 2, crank 1, coupler 2.5, rocker 2.5, and the coupler point
on the coupler's line at 5 from the crank pin. With the fixed pivots at 0 and
2 and the crank at φ = π the joints are at integer points (crank pin -1,
rocker pin 0.5 + 2j, coupler point 2 + 4j). Over the half turn φ in
[π/2, 3π/2] (``STROKE``, the working stroke, symmetric about φ = π; the
point returns over the other half) the coupler point runs from 4 + 4j to 4j,
within 2.5e-3 of that length of the chord, at nearly constant speed (within
-22 % and +5 % of its mean).

:func:`placed_on_segment` scales, rotates and translates it so that the
stroke's chord is the segment from the first point to the last (in their
direction), and reads off the crank angle at which the coupler point is as far
along the chord as each point is along the segment: a start whose coupler
points miss the points by at most 2.5e-3 of the segment, in their order, for any
spacing. Four placements: the linkage and its mirror image (the pivots on
either side of the line), each with the crank pivot near the first point's
end or near the last's (the stroke run backwards, the crank turning the
other way). The refinement (:mod:`linkage_lab.refine`) carries them on.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .dyads import Dyad, q_from_dyad
from .fourbar import FourBar

__all__ = ["STRAIGHT", "STROKE", "hoekens_linkage", "straight_segment", "straight_line_task", "placed_on_segment"]

#: Points are a straight-line task where every one lies within this fraction of the segment's length from
#: their line: the straightness of a line drawn or digitized by hand. A target bent more than that is a curve,
#: for which a straight-line linkage is no better a start than the algebra's own candidates.
STRAIGHT = 0.01
#: The crank angles of Hoekens' working stroke (:func:`hoekens_linkage`): the half turn about φ = π.
STROKE = (np.pi / 2, 3 * np.pi / 2)


def _rr(fixed: complex, moving: complex, point: complex) -> Dyad:
    """An RR dyad from its fixed pivot and its moving pivot and the coupler point in one configuration
    (moving frame: origin at the coupler point, angle 0 there)."""
    return _with_q(Dyad("RR", None, complex(fixed), complex(moving - point), float(abs(moving - fixed))))


def _with_q(d: Dyad) -> Dyad:
    """The dyad with its unit G-manifold coefficients."""
    q = q_from_dyad(d)
    return replace(d, q=q / np.linalg.norm(q))


def hoekens_linkage(mirror: bool = False) -> tuple[FourBar, int]:
    """Hoekens' straight-line linkage and the assembly sign of the circuit of its straight stroke.

    Parameters
    ----------
    mirror : bool
        Its mirror image in the ground line (the coupler point at 2 - 4j at φ = π).

    Returns
    -------
    FourBar, int
        Fixed pivots 0 and 2, crank 1, coupler 2.5, rocker 2.5, the coupler point on the coupler's line
        at 5 from the crank pin; the sign of its circuit through that configuration.

    Examples
    --------
    Over the stroke the coupler point runs from 4 + 4j to 4j, within 2.5e-3 of that length of the chord:

    >>> fb, sign = hoekens_linkage()
    >>> fb.grashof(), {k: float(v) for k, v in fb.link_lengths().items()}
    ('crank-rocker', {'ground': 2.0, 'input': 1.0, 'coupler': 2.5, 'output': 2.5})
    >>> point, _ = fb.coupler_pose(np.linspace(*STROKE, 400), sign)
    >>> chord = point[-1] - point[0]
    >>> complex(point[0].round(9)), complex(point[-1].round(9)), bool(np.abs(((point - point[0]) / chord).imag).max() < 2.5e-3)
    ((4+4j), 4j, True)
    """
    pins = np.array([0, -1, 2, 0.5 + 2j, 2 + 4j])  # crank pivot and pin, rocker pivot and pin, coupler point
    if mirror:
        pins = pins.conj()
    fb = FourBar(_rr(pins[0], pins[1], pins[4]), _rr(pins[2], pins[3], pins[4]))
    sign = min((1, -1), key=lambda s: abs(fb.coupler_pose(np.array([np.pi]), s)[0][0] - pins[4]))
    return fb, sign


def straight_segment(z, tolerance: float = STRAIGHT) -> bool:
    """Whether points are a straight-line task: within ``tolerance`` of the segment's length from their line,
    running along it one way from the first point to the last.

    The line is their least-squares (principal) line; the segment is from the first point's foot on it to
    the last's.

    Parameters
    ----------
    z : array of complex
        The points, in order.
    tolerance : float
        The largest distance from the line, in lengths of the segment.

    Returns
    -------
    bool

    Examples
    --------
    >>> straight_segment(np.array([0, 1 + 1j, 2.5 + 2.5j, 3 + 3j]))
    True
    >>> straight_segment(np.array([0, 2 + 2j, 1 + 1j, 3 + 3j]))   # back and forth along the line
    False
    >>> straight_segment(np.array([0, 1 + 0.1j, 2, 3]))           # bent by 3 % of the length
    False
    """
    z = np.asarray(z, dtype=complex)
    if len(z) < 3:
        return False
    c = z - z.mean()
    u = complex(*np.linalg.svd(np.c_[c.real, c.imag], full_matrices=False)[2][0])
    along, across = (c * np.conj(u)).real, (c * np.conj(u)).imag
    length = abs(along[-1] - along[0])
    steps = np.diff(along) * np.sign(along[-1] - along[0])
    return bool(length > 0 and np.abs(across).max() <= tolerance * length and np.all(steps > 0))


def straight_line_task(problem) -> bool:
    """Whether a problem is one the straight-line start serves: pure path synthesis of collinear points
    (:func:`straight_segment`). Every problem allows RR dyads (its input link is one), and Hoekens'
    linkage is RR-RR.

    Parameters
    ----------
    problem : Problem

    Returns
    -------
    bool

    Examples
    --------
    >>> from linkage_lab.problem import Problem
    >>> line = [{"x": x, "y": 0.5 * x} for x in range(6)]
    >>> straight_line_task(Problem.from_dict({"positions": line, "dyad_types": ["RR"]}))
    True
    >>> straight_line_task(Problem.from_dict({"positions": [{**line[0], "angle": 0.3}, *line[1:]]}))
    False
    """
    return problem.m == 0 and straight_segment(problem.z)


def placed_on_segment(z) -> list[tuple[FourBar, np.ndarray, int]]:
    """Hoekens' linkage placed so that its stroke meets collinear points in order (the module text).

    Parameters
    ----------
    z : array of complex
        The points, in order along a segment (:func:`straight_segment`).

    Returns
    -------
    list of (FourBar, ndarray, int)
        Four placements: the four-bar, its crank angle at each point, the assembly sign.

    Examples
    --------
    Six points, unevenly spaced, on a segment anywhere: every placement's coupler points are within
    2.5e-3 of the segment's length of them, in order.

    >>> z = 1 - 2j + (3 + 4j) * np.array([0, 0.1, 0.35, 0.5, 0.8, 1])
    >>> for fb, phi, sign in placed_on_segment(z):
    ...     point, _ = fb.coupler_pose(phi, sign)
    ...     print(bool(np.abs(point - z).max() < 2.5e-3 * 5), bool(np.all(np.diff(np.abs(point - z[0])) > 0)))
    True True
    True True
    True True
    True True
    """
    z = np.asarray(z, dtype=complex)
    a, b = z[0], z[-1]
    fraction = ((z - a) / (b - a)).real  # how far along the segment each point is
    phi = np.linspace(*STROKE, 2001)
    out = []
    for mirror in (False, True):
        fb, sign = hoekens_linkage(mirror)
        point, _ = fb.coupler_pose(phi, sign)
        for stroke, angles in ((point, phi), (point[::-1], phi[::-1])):  # the stroke one way or the other
            p, q = stroke[0], stroke[-1]
            k = (b - a) / (q - p)  # the similarity w -> a + k (w - p): the stroke's chord onto the segment
            along = ((stroke - p) / (q - p)).real  # increasing along the stroke (its speed never changes sign)
            at = np.interp(fraction, along, angles)
            # the fixed frame maps by the similarity; the moving frame turns with it (by arg k, as the crank
            # angles do), so moving-frame coordinates only scale
            placed = FourBar(*(_with_q(Dyad("RR", None, a + k * (d.fixed_pivot - p), abs(k) * d.moving_pivot,
                                            abs(k) * d.length)) for d in (fb.input, fb.output)))
            out.append((placed, at + np.angle(k), sign))
    return out

