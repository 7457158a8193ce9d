"""The chosen linkage kept by its identity: its geometry, which survives re-synthesis.

Every edit re-synthesizes the problem, and the new result numbers its dyads,
circuits and linkages afresh. The studio keeps the designer's choice as a
:class:`LinkageIdentity` (where its pivots and coupler point are at position 1)
and finds it again in the new result with :func:`find_linkage`, or says that
it is gone.

Examples
--------
>>> a = LinkageIdentity((0j, 4 + 0j, 1j, 4 + 2j, 2 + 3j))
>>> find_linkage([], a, 1.0) is None
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["KEEP_REACH", "KEEP_RATIO", "LinkageIdentity", "find_linkage"]

#: A kept choice may have moved by at most this fraction of the task's RMS radius: the
#: pivots of a linkage that moved further no longer sit where the designer put them.
KEEP_REACH = 0.25
#: ... and must be unambiguous: at most this fraction of the distance to the next candidate.
KEEP_RATIO = 0.5


@dataclass(frozen=True)
class LinkageIdentity:
    """A linkage told apart by its geometry, which survives re-synthesis.

    ``points`` are the fixed pivots, moving pivots and coupler point where the
    linkage's own circuit passes nearest to position 1, so the two circuits
    (assembly modes) of one dyad pair differ in the output's moving pivot; a
    prismatic joint's missing pivot is None. Dyad numbers, circuit numbers and
    ranks are not part of it: they change whenever the problem does.

    Attributes
    ----------
    points : tuple of complex or None
        Input and output fixed pivots, input and output moving pivots, coupler
        point (fixed frame), at position 1 on the linkage's circuit.

    Examples
    --------
    >>> a = LinkageIdentity((0j, 4 + 0j, 1j, 4 + 2j, 2 + 3j))
    >>> b = LinkageIdentity((0.1 + 0j, 4 + 0j, 1j, 4 + 2j, 2 + 3j))
    >>> round(a.distance(b), 6), a.distance(LinkageIdentity((0j, None, 1j, 4 + 2j, 2 + 3j)))
    (0.02, inf)
    """

    points: tuple

    @classmethod
    def of(cls, linkage) -> "LinkageIdentity":
        """The identity of a :class:`~linkage_lab.synthesis.Linkage`, at the loop parameter nearest position 1.

        Parameters
        ----------
        linkage : Linkage
            A linkage of a synthesis result (its four-bar, its circuit and the
            loop parameters of its errors, the first being position 1's).

        Returns
        -------
        LinkageIdentity
            Its pivots and coupler point there (:meth:`FourBar.pivots`).

        Examples
        --------
        >>> from linkage_lab import load_problem
        >>> from linkage_lab.studio import EXAMPLE1
        >>> from linkage_lab.synthesis import synthesize
        >>> best = synthesize(load_problem(EXAMPLE1)).best
        >>> ident = LinkageIdentity.of(best)
        >>> ident.points[0] == best.fourbar.input.fixed_pivot, len(ident.points)
        (True, 5)
        """
        circuit = linkage.fourbar.circuits()[linkage.circuit]
        phi, sign = circuit.parameters(np.array([linkage.errors.parameters[0]]))
        conf = linkage.fourbar.pivots(phi, sign)
        first = lambda v: None if v is None else complex(np.atleast_1d(v)[0])
        pts = tuple(first(v) for v in (*conf["fixed"], *conf["moving"], conf["point"]))
        return cls(pts)

    def distance(self, other: "LinkageIdentity") -> float:
        """The mean distance between corresponding points; infinite for different joint types.

        Parameters
        ----------
        other : LinkageIdentity
            The linkage to compare with.

        Returns
        -------
        float
            The mean of |p - q| over the points both have (fixed frame units);
            ``inf`` where one has a pivot the other lacks (a prismatic joint).

        Examples
        --------
        >>> a = LinkageIdentity((0j, 4 + 0j, 1j, 4 + 2j, 2 + 3j))
        >>> a.distance(LinkageIdentity((0j, 4 + 0j, 1j, 4 + 2j, 2 + 3.5j)))
        0.1
        """
        if [p is None for p in self.points] != [q is None for q in other.points]:
            return math.inf
        d = [abs(p - q) for p, q in zip(self.points, other.points) if p is not None]
        return sum(d) / len(d)

    def fixed_bound(self, linkage) -> float:
        """A lower bound of ``distance(LinkageIdentity.of(linkage))`` from the fixed pivots alone (no circuit work).

        The fixed pivots do not move with the configuration, so their share of
        the mean distance needs no circuit; the moving points add to it.

        Parameters
        ----------
        linkage : Linkage
            A candidate of the new result.

        Returns
        -------
        float
            The fixed pivots' distances summed over the count of all points, or
            ``inf`` for a different joint type of a fixed pivot.

        Examples
        --------
        >>> from linkage_lab import load_problem
        >>> from linkage_lab.studio import EXAMPLE1
        >>> from linkage_lab.synthesis import synthesize
        >>> result = synthesize(load_problem(EXAMPLE1))
        >>> a, b = LinkageIdentity.of(result.linkages[0]), result.linkages[1]
        >>> a.fixed_bound(b) <= a.distance(LinkageIdentity.of(b)), a.fixed_bound(result.linkages[0])
        (True, 0.0)
        """
        fixed = linkage.configuration["fixed"]
        if [p is None for p in self.points[:2]] != [q is None for q in fixed]:
            return math.inf
        count = sum(p is not None for p in self.points)
        return sum(abs(p - complex(q)) for p, q in zip(self.points[:2], fixed) if p is not None) / count


def find_linkage(linkages, identity: LinkageIdentity, size: float) -> int | None:
    """Index of the linkage that is ``identity`` after a re-synthesis, or None when it is gone.

    It is the nearest linkage (:meth:`LinkageIdentity.distance`), if it lies
    within ``KEEP_REACH * size`` and at most ``KEEP_RATIO`` times as far as the
    next nearest. Linkages whose fixed pivots alone are too far are not placed
    on their circuits (:meth:`LinkageIdentity.fixed_bound`).

    Parameters
    ----------
    linkages : sequence of Linkage
        The new result's linkages.
    identity : LinkageIdentity
        The chosen linkage before the re-synthesis.
    size : float
        The task's size (RMS radius of the positions), the unit of the reach.

    Returns
    -------
    int or None
        Index into ``linkages``; None when no linkage is near enough and unambiguous.

    Examples
    --------
    >>> from linkage_lab import load_problem
    >>> from linkage_lab.studio import EXAMPLE1
    >>> from linkage_lab.synthesis import synthesize
    >>> result = synthesize(load_problem(EXAMPLE1))
    >>> find_linkage(result.linkages, LinkageIdentity.of(result.linkages[3]), 1.8)
    3
    """
    reach = KEEP_REACH * size
    d = np.array([identity.fixed_bound(lk) for lk in linkages], dtype=float)
    near = np.flatnonzero(d <= reach)
    if len(near) == 0:
        return None
    for k in near:
        d[k] = identity.distance(LinkageIdentity.of(linkages[k]))
    order = np.argsort(d, kind="stable")
    k = int(order[0])
    if d[k] > reach or (len(d) > 1 and d[k] > KEEP_RATIO * d[order[1]]):
        return None
    return k
