"""Design quality of a synthesized four-bar: the score that ranks linkages by default.

The paper ranks by its errors alone (Sec. 6). A designer asks more of a
linkage that meets the task: that it moves well (its worst transmission angle
stays away from a dead centre) and that it is not many times larger than the
task. Where the errors leave a choice -- five exact poses leave up to six
Burmester pairs of equal, zero error -- these decide. :func:`quality_score`
puts the three into one dimensionless number:

    score = error + W_TRANSMISSION * (1 - sin μ_min) + W_SIZE * log(max(1, size / extent))

* ``error``: the paper's errors as the error ranking weighs them (mean path
  error over the positions' RMS radius plus the max angle error in radians,
  :func:`linkage_lab.results.score`);
* ``μ_min``: the worst transmission angle over the motion, min(μ, π - μ), from
  the first position to the last (:mod:`linkage_lab.defects`). 1 - sin μ_min
  is 0 at μ = 90° (the coupler pushes square to the output link), 0.36 at Alt's
  classical limit of 40°, 0.66 at 20° and 1 at a dead centre;
* ``size / extent``: the linkage's largest link (or the coupler point's
  offset from a moving pivot, :func:`linkage_size`) over the task's extent
  (the largest distance between two positions, :func:`task_extent`). Its
  logarithm counts how many times the linkage doubles past the task's own
  size; a linkage no larger than the task pays nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from .fourbar import FourBar

__all__ = ["W_TRANSMISSION", "W_SIZE", "SHORT_LINK", "Quality", "task_extent", "linkage_size", "shortest_link",
           "worst_transmission", "quality_score", "is_degenerate", "assess_fourbar"]

#: Weight of the transmission term: a linkage that passes a dead centre of its output (1 - sin μ_min = 1) is
#: worth 5 % of the positions' RMS radius in mean path error, or 0.05 rad (2.9°) of angle error. Less, and a
#: linkage at 5° ranks above a well transmitting one of 1 % more error; more, and a 1° gain of μ outweighs an
#: error a designer can see on the drawing (1 % of the task's size is about the width of a drawn line at
#: print scale).
W_TRANSMISSION = 0.05
#: Weight of the size term: each doubling of the linkage past the task's extent (log 2 = 0.69) costs 0.69 W_SIZE,
#: about what a fall of μ_min from 90° to 40° costs (0.36 W_TRANSMISSION), so size and transmission trade
#: one doubling against that fall.
W_SIZE = 0.025
#: Links shorter than this times the task's extent are no links: two dyads sharing a pivot (or a crank of
#: zero length) are one joint, not a four-bar. Far below any length a designer draws, far above rounding (1e-16).
SHORT_LINK = 1e-6


@dataclass(frozen=True)
class Quality:
    """The terms of :func:`quality_score` for one linkage.

    Attributes
    ----------
    score : float
        The design score (lower is better).
    error : float
        Mean path error / RMS radius + max angle error (the error ranking's score).
    transmission_min : float or None
        Worst transmission angle min(μ, π - μ) over the motion, radians (None where μ
        is not defined: an RP output, or no defects computed).
    size_ratio : float
        Largest link (or coupler-point offset) over the task's extent.
    transmission_term, size_term : float
        Their contributions W (1 - sin μ_min) and W log(max(1, size_ratio)).

    Examples
    --------
    The score is the error plus the two terms:

    >>> q = quality_score(0.01, math.radians(45), 2.0)
    >>> bool(q.score == q.error + q.transmission_term + q.size_term), round(q.size_term, 4)
    (True, 0.0173)
    """

    score: float
    error: float
    transmission_min: float | None
    size_ratio: float
    transmission_term: float
    size_term: float

    def to_dict(self) -> dict:
        """The terms as plain data (a linkage's ``quality`` in the result file).

        Returns
        -------
        dict

        Examples
        --------
        >>> sorted(quality_score(0.01, math.radians(45), 2.0).to_dict())
        ['error', 'score', 'size_ratio', 'size_term', 'transmission_min', 'transmission_term']
        """
        return dict(self.__dict__)


def task_extent(z) -> float:
    """The task's extent: the largest distance between two positions (the diameter of the point set).

    The diameter is found among the vertices of the convex hull, by rotating
    calipers (the farthest vertex from each edge, moving once around); collinear
    positions (no hull) span their range along the line.

    Parameters
    ----------
    z : array_like of complex
        The positions.

    Returns
    -------
    float
        The extent (0 for fewer than two distinct positions).

    Examples
    --------
    >>> task_extent(np.array([0, 1, 1 + 1j, 0.5 + 0.2j]))
    1.4142135623730951
    >>> task_extent(np.array([0, 1 + 1j, 3 + 3j]))
    4.242640687119285
    """
    z = np.asarray(z, dtype=complex)
    if len(z) < 2:
        return 0.0
    pts = np.column_stack([z.real, z.imag])
    try:
        z = z[ConvexHull(pts).vertices]
    except QhullError:  # collinear (or fewer than 3 distinct) positions: their range along the line
        d = z - z.mean()
        k = int(np.argmax(np.abs(d)))
        if abs(d[k]) == 0:
            return 0.0
        along = (d * np.conj(d[k] / abs(d[k]))).real
        return float(np.ptp(along))
    return _hull_diameter(z.tolist())


def _hull_diameter(p: list[complex]) -> float:
    """Largest distance between two vertices of a convex polygon ``p`` (counter-clockwise), in O(len(p)).

    For each edge (p_i, p_i+1) the vertex p_j farthest from its line advances
    monotonically around the polygon; the diameter is an antipodal pair of them.
    """
    n = len(p)
    if n <= 3:
        return max(abs(a - b) for a in p for b in p)

    def area(a: complex, b: complex, c: complex) -> float:  # twice the signed area of the triangle abc
        u, v = b - a, c - a
        return u.real * v.imag - u.imag * v.real

    best, j = 0.0, 1
    for i in range(n):
        a, b = p[i], p[(i + 1) % n]
        while area(a, b, p[(j + 1) % n]) > area(a, b, p[j]):
            j = (j + 1) % n
        best = max(best, abs(a - p[j]), abs(b - p[j]))
    return best


def linkage_size(fourbar: FourBar) -> float:
    """The largest dimension of a four-bar: its links and the coupler point's offsets from the moving pivots.

    RR-RR: ground, input, coupler and output lengths and |a_m|, |b_m| (the
    coupler point's distances from the moving pivots, a rigid part of the
    coupler). PR output: the slider line's distance from the input fixed pivot
    stands for the ground link. RP output: the ground is the input fixed pivot's
    distance from the output's fixed point.

    Parameters
    ----------
    fourbar : FourBar

    Returns
    -------
    float
        The largest dimension, in the problem's units.

    Examples
    --------
    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> round(linkage_size(example1_mechanism()), 3)  # coupler point (1, -1) to output moving pivot (-1, 4)
    5.385
    """
    i, o = fourbar.input, fourbar.output
    sizes = [i.length, abs(i.moving_pivot)]
    if o.type == "RR":
        sizes += [abs(o.fixed_pivot - i.fixed_pivot), abs(o.moving_pivot - i.moving_pivot), o.length,
                  abs(o.moving_pivot)]
    elif o.type == "PR":
        L1, L2, L3 = o.line
        sizes += [abs(L1 * i.fixed_pivot.real + L2 * i.fixed_pivot.imag + L3), abs(o.moving_pivot - i.moving_pivot),
                  abs(o.moving_pivot)]
    else:
        sizes.append(abs(o.fixed_pivot - i.fixed_pivot))
    return float(max(sizes))


def shortest_link(fourbar: FourBar) -> float:
    """The shortest link of a four-bar: 0 where two dyads share a fixed or a moving pivot.

    RR-RR: ground, input, coupler and output lengths. PR output: input and
    coupler (the slider's pin off the crank pin). RP output: input and ground.

    Parameters
    ----------
    fourbar : FourBar

    Returns
    -------
    float
        The shortest link's length.

    Examples
    --------
    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> round(shortest_link(example1_mechanism()), 4)
    1.4142
    """
    i, o = fourbar.input, fourbar.output
    links = [i.length]
    if o.type == "RR":
        links += [abs(o.fixed_pivot - i.fixed_pivot), abs(o.moving_pivot - i.moving_pivot), o.length]
    elif o.type == "PR":
        links.append(abs(o.moving_pivot - i.moving_pivot))
    else:
        links.append(abs(o.fixed_pivot - i.fixed_pivot))
    return float(min(links))


def worst_transmission(transmission_angle) -> float | None:
    """min(μ, π - μ) over a range (μ_lo, μ_hi) of transmission angles; None if the range is.

    Parameters
    ----------
    transmission_angle : (float, float) or None
        The smallest and largest transmission angle μ over the motion, radians.

    Returns
    -------
    float or None
        The worst angle from a dead centre, radians.

    Examples
    --------
    >>> round(math.degrees(worst_transmission((math.radians(50), math.radians(160)))), 6)
    20.0
    """
    if transmission_angle is None:
        return None
    lo, hi = transmission_angle
    return float(min(lo, math.pi - hi))


def quality_score(error: float, transmission_min: float | None, size_ratio: float) -> Quality:
    """The design score of a linkage from its error score, worst transmission angle and size ratio.

    Parameters
    ----------
    error : float
        Mean path error / RMS radius + max angle error (dimensionless).
    transmission_min : float or None
        min(μ, π - μ) over the motion, radians; None (μ undefined) adds nothing.
    size_ratio : float
        :func:`linkage_size` over :func:`task_extent`.

    Returns
    -------
    Quality

    Examples
    --------
    A linkage of equal error that passes 5° from a dead centre scores worse than one at 45°, and one
    four times the task's size worse than one of its size:

    >>> good = quality_score(0.0, math.radians(45), 1.0)
    >>> good.score < quality_score(0.0, math.radians(5), 1.0).score
    True
    >>> good.score < quality_score(0.0, math.radians(45), 4.0).score
    True
    >>> round(good.transmission_term, 4), good.size_term
    (0.0146, 0.0)
    """
    t = 0.0 if transmission_min is None else W_TRANSMISSION * (1.0 - math.sin(min(max(transmission_min, 0.0),
                                                                                   math.pi / 2)))
    s = W_SIZE * math.log(max(1.0, size_ratio)) if math.isfinite(size_ratio) else math.inf
    return Quality(float(error + t + s), float(error), transmission_min, float(size_ratio), t, s)


def is_degenerate(fourbar: FourBar, extent: float) -> bool:
    """Whether a four-bar is no linkage: two dyads sharing a pivot, or a link shorter than ``SHORT_LINK`` extents.

    Parameters
    ----------
    fourbar : FourBar
    extent : float
        The task's extent (:func:`task_extent`): a link's length is judged against it.

    Returns
    -------
    bool

    Examples
    --------
    Two dyads on one fixed pivot make no four-bar; Example 1's mechanism is one:

    >>> from linkage_lab.mechanisms import example1_mechanism, fourbar_from_points
    >>> shared = fourbar_from_points((0, 0), (1, 0), (0, 0), (2, 2), (1, 1))
    >>> is_degenerate(shared, 3.0), is_degenerate(example1_mechanism(), 3.0)
    (True, False)
    """
    return shortest_link(fourbar) < SHORT_LINK * extent


def assess_fourbar(fourbar: FourBar, error: float, transmission_angle, extent: float) -> Quality:
    """:func:`quality_score` of a four-bar with error score ``error`` and transmission-angle range
    ``transmission_angle`` ((min, max) over the motion, or None) on a task of ``extent``.

    Parameters
    ----------
    fourbar : FourBar
    error : float
        Its error score (:func:`linkage_lab.results.score`).
    transmission_angle : (float, float) or None
        Smallest and largest transmission angle over the motion, radians.
    extent : float
        The task's extent (:func:`task_extent`); 0 makes the size ratio infinite.

    Returns
    -------
    Quality

    Examples
    --------
    Example 1's mechanism (transmission angle 57.5° to 122.5°, largest dimension 5.385)
    on a task 4 across:

    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> q = assess_fourbar(example1_mechanism(), 0.01, (math.radians(57.5), math.radians(122.5)), 4.0)
    >>> round(math.degrees(q.transmission_min), 1), round(q.size_ratio, 4), round(q.score, 4)
    (57.5, 1.3463, 0.0253)
    """
    ratio = linkage_size(fourbar) / extent if extent > 0 else math.inf  # one position: no extent to compare with
    return quality_score(error, worst_transmission(transmission_angle), ratio)
