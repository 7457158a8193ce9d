"""The refinement's ranking: the synthesis's own, and in pure path synthesis sane linkages first.

With no pose to hold the coupler, least squares may fit the points by a
near-straight stretch of the coupler curve of an outsized linkage. The ranking
of pure path synthesis (:func:`ranking`) puts *sane* linkages first: met in
input order and at most ``SANE_SIZE`` diagonals of the points' bounding box
large (:func:`extent`).
"""

from __future__ import annotations

import numpy as np

from ..defects import linkage_defects
from ..fourbar import FourBar
from ..input_link import carried_mic
from ..problem import Problem
from ..quality import assess_fourbar, task_extent
from dataclasses import replace

from ..results import Linkage, rank_key, rank_linkages, score
from .budget import EXACT, SANE_SIZE, SIZE_LIMIT

__all__ = ["diagonal", "extent", "ranking", "sane", "ranked", "resorted", "as_linkage", "good", "settled",
           "add_dyads", "Kept"]


def diagonal(z) -> float:
    """The diagonal of the points' bounding box."""
    return abs(complex(np.ptp(z.real), np.ptp(z.imag))) if len(z) else 0.0


def ranking(problem: Problem):
    """The sort key of the refinement: :func:`linkage_lab.results.rank_key`, and in pure path synthesis
    first whether the linkage is *sane*: meets the points in input order and is at most ``SANE_SIZE``
    diagonals of their bounding box large (:func:`extent`). The refinement seeks accuracy: it compares
    linkages by their errors (``rank_by="error"``); :func:`ranked` orders the result as it was asked."""
    if problem.m:
        return error_key
    limit = SANE_SIZE * diagonal(problem.z)

    def key(linkage) -> tuple:
        return (not sane(linkage, limit), *error_key(linkage))

    return key


def error_key(linkage) -> tuple:
    """:func:`linkage_lab.results.rank_key` by the errors: defect-free first, then by score."""
    return rank_key(linkage, "error")


def sane(linkage, limit: float) -> bool:
    """In input order (:mod:`linkage_lab.defects`) and no larger than ``limit`` (:func:`extent`)."""
    return linkage.defects is not None and linkage.defects.in_order and extent(linkage.fourbar) <= limit


def ranked(linkages, problem: Problem, frame, notes, rank_by: str = "quality") -> list:
    """:func:`linkage_lab.results.rank_linkages` (by ``rank_by``), then (pure path synthesis) sane linkages first,
    in that order."""
    out = rank_linkages(linkages, problem, frame, notes, rank_by)
    return out if problem.m else sane_first(out, problem)


def sane_first(linkages, problem: Problem) -> list:
    key = ranking(problem)
    return sorted(linkages, key=lambda l: key(l)[0])  # stable: the order within each kind is kept


def resorted(result):
    """A plain solve's linkages in the order of :func:`ranking` (pure path synthesis: sane ones first)."""
    if result.linkages and not result.problem.m:
        result.linkages = sane_first(result.linkages, result.problem)
    return result



def extent(fourbar: FourBar) -> float:
    """Largest link of a four-bar, or distance of its coupler point from a moving pivot (the size of ``SANE_SIZE``).

    Examples
    --------
    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> round(extent(example1_mechanism()), 3)   # Table 2: coupler point (1, -1) to output moving pivot (-1, 4)
    5.385
    """
    L = fourbar.link_lengths()
    return float(max(list(L.values()) + [abs(fourbar.input.moving_pivot), abs(fourbar.output.moving_pivot)]))


def as_linkage(result, start, fb: FourBar, ci: int, errs, defects=None):
    """A refined four-bar as a ranked Linkage (None if it grew out of all proportion); ``defects`` if known."""
    size = result.frame.scale
    if extent(fb) > SIZE_LIMIT * max(extent(start.fourbar), diagonal(result.problem.z)):
        return None
    err = errs[ci]
    circuit = fb.circuits()[ci]
    conf = fb.pivots(*[v[0] for v in circuit.parameters(np.array([err.parameters[0]]))])
    i = len(result.dyads)
    error = score(err, size)
    defects = defects if defects is not None else linkage_defects(fb, ci, errs, size)
    return Linkage((i, i + 1), start.orientation_set, fb, ci, err, fb.grashof(), conf, error, defects, refined=True,
                   quality=assess_fourbar(fb, error, defects.transmission_angle, task_extent(result.problem.z)),
                   mic=carried_mic(fb.input, result.problem.mixed_constraints, 1e-9 * size))


def defect_free(linkage) -> bool:
    return linkage.defects is not None and linkage.defects.defect_free


def good(linkage, problem: Problem) -> bool:
    """Defect-free, and in pure path synthesis sane too (:func:`ranking`)."""
    return defect_free(linkage) and (problem.m > 0 or sane(linkage, SANE_SIZE * diagonal(problem.z)))


def settled(linkage, problem: Problem, exact: float = EXACT) -> bool:
    """Met exactly and :func:`good`: nothing left to gain."""
    return linkage.score < exact and good(linkage, problem)


def add_dyads(result, linkage) -> None:
    """Append a refined linkage's dyads to the result (its ``dyads`` indices point there), with their roles."""
    result.dyads += [linkage.fourbar.input, linkage.fourbar.output]
    result.dyad_sets += [linkage.orientation_set, linkage.orientation_set]
    result.dyad_roles += ["mic" if linkage.mic else "input", "output"]


class Kept:
    """A result's linkages while refinements arrive: a refined linkage is kept only where it ranks better.

    It replaces its start where it ranks better by :func:`ranking` (one from an
    MSP start, ``k`` None, joins the list where it ranks better than all), and
    never where it fits worse than its start, unless ``sane_exception`` (pure
    path synthesis) and the refinement made an insane start sane. :meth:`close`
    ranks the list as the result asked and records the fits.
    """

    def __init__(self, problem: Problem, result, sane_exception: bool = False):
        self.problem, self.result, self.sane_exception = problem, result, sane_exception
        self.key = ranking(problem)
        self.size = result.frame.scale if result.frame is not None else 1.0
        self.out = list(result.linkages)
        # refined linkages at a least-squares minimum (kept as objects, not by id: the id of a linkage dropped
        # meanwhile may be reused by a new one), and each refined linkage with its fit (the polish continues it)
        self.converged, self.fits = list(result.refinement.converged), list(result.refinement.fits)

    def settled(self) -> bool:
        """The best linkage so far is met exactly, without defects: nothing left to gain."""
        top = min(self.out, key=self.key) if self.out else None
        return top is not None and settled(top, self.problem)

    def take(self, k, link, fit, refined, defects=None) -> None:
        """Keep a refined linkage (``refined``: :meth:`Fit.result`) where it ranks better than its start."""
        if refined is None:
            return
        key = self.key
        new = as_linkage(self.result, link, *refined, defects=defects)
        e = link.errors
        start_score = score(e, self.size) if e is not None else np.inf
        if new is None or (new.score > start_score
                           and not (self.sane_exception and k is not None and key(new)[0] < key(link)[0])):
            return  # a refinement that fits worse than its start failed (unless it made a path linkage sane)
        if k is not None and key(new) < key(link):
            self.out[k] = new
        elif k is None and (not self.out or key(new) < min(key(l) for l in self.out)):
            self.out.append(new)
        else:
            return
        add_dyads(self.result, new)
        self.fits.append((new, fit))
        if fit.converged:
            self.converged.append(new)

    def close(self, starts: int):
        """The result, its linkages ranked, the fits recorded, a note of the ``starts`` refined."""
        result = self.result
        result.linkages = ranked(self.out, self.problem, result.frame, result.notes, result.rank_by)
        result.refinement = replace(result.refinement, converged=tuple(self.converged), fits=tuple(self.fits))
        result.notes.append(f"refined {starts} start(s) by nonlinear least squares "
                            "(input order, one circuit, MIC and MOC kept)")
        return result
