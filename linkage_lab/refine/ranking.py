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
from ..input_link import carried_mic, given_mic
from ..metrics import read_at_crank
from ..problem import Problem
from ..quality import assess_fourbar, task_extent
from dataclasses import replace

from ..results import Linkage, keeps_mic, rank_key, rank_linkages, score
from .budget import EXACT, SANE_SIZE, SIZE_LIMIT

__all__ = ["diagonal", "extent", "ranking", "sane", "ranked", "resorted", "as_linkage", "good", "settled",
           "add_dyads", "better_on_both", "rejoin", "Kept"]


def diagonal(z) -> float:
    """The diagonal of the points' bounding box.

    Parameters
    ----------
    z : ndarray of complex

    Returns
    -------
    float
        0 without points.

    Examples
    --------
    >>> diagonal(np.array([0, 3 + 0j, 3 + 4j]))
    5.0
    """
    return abs(complex(np.ptp(z.real), np.ptp(z.imag))) if len(z) else 0.0


def ranking(problem: Problem):
    """The sort key of the refinement: :func:`linkage_lab.results.rank_key` (defect-free, then keeping
    every given MIC, then the score), and in pure path synthesis first whether the linkage is *sane*: meets
    the points in input order and is at most ``SANE_SIZE`` diagonals of their bounding box large
    (:func:`extent`). The refinement seeks accuracy: it compares linkages by their errors
    (``rank_by="error"``); :func:`ranked` orders the result as it was asked.

    Parameters
    ----------
    problem : Problem

    Returns
    -------
    callable
        ``key(linkage) -> tuple``, smaller is better.

    Examples
    --------
    In pure path synthesis the key's first element says whether a linkage is
    insane; 16 of the 36 candidates of these 8 points are (met out of order):

    >>> import numpy as np
    >>> from linkage_lab import synthesize
    >>> from linkage_lab.mechanisms import random_problems
    >>> _, problem = next(random_problems(0, 8, 1, np.random.default_rng(3)))  # 8 path points, no pose
    >>> key = ranking(problem)
    >>> sum(key(lk)[0] for lk in synthesize(problem).linkages)
    16
    """
    given = given_mic(problem.mixed_constraints)
    if problem.m:
        return lambda linkage: rank_key(linkage, "error", given=given)
    limit = SANE_SIZE * diagonal(problem.z)

    def key(linkage) -> tuple:
        return (not sane(linkage, limit), *rank_key(linkage, "error", given=given))

    return key


def sane(linkage, limit: float) -> bool:
    """In input order (:mod:`linkage_lab.defects`) and no larger than ``limit`` (:func:`extent`).

    Parameters
    ----------
    linkage : Linkage
    limit : float
        The largest :func:`extent` allowed (``SANE_SIZE`` diagonals of the points).

    Returns
    -------
    bool

    Examples
    --------
    >>> import numpy as np
    >>> from linkage_lab import synthesize
    >>> from linkage_lab.mechanisms import random_problems
    >>> _, problem = next(random_problems(0, 8, 1, np.random.default_rng(3)))  # 8 path points, no pose
    >>> from linkage_lab.refine.budget import SANE_SIZE
    >>> best = synthesize(problem).best
    >>> sane(best, SANE_SIZE * diagonal(problem.z)), sane(best, 0.5 * extent(best.fourbar))
    (True, False)
    """
    return linkage.defects is not None and linkage.defects.in_order and extent(linkage.fourbar) <= limit


def ranked(linkages, problem: Problem, frame, notes, rank_by: str = "quality") -> list:
    """:func:`linkage_lab.results.rank_linkages` (by ``rank_by``), then (pure path synthesis) sane linkages first,
    in that order.

    Parameters
    ----------
    linkages : list of Linkage
    problem : Problem
    frame : Frame
        The result's computation frame.
    notes : list of str
        Where the ranking notes what it dropped.
    rank_by : {"quality", "error"}

    Returns
    -------
    list of Linkage

    Examples
    --------
    Example 2's linkages, given in reverse, come back in the result's own order:

    >>> from linkage_lab import load_problem, synthesize
    >>> problem = load_problem("data/examples/example2.json")
    >>> result = synthesize(problem)
    >>> again = ranked(result.linkages[::-1], problem, result.frame, [], result.rank_by)
    >>> [lk.dyads for lk in again] == [lk.dyads for lk in result.linkages]
    True
    """
    out = rank_linkages(linkages, problem, frame, notes, rank_by)
    return out if problem.m else _sane_first(out, problem)


def _sane_first(linkages, problem: Problem) -> list:
    key = ranking(problem)
    return sorted(linkages, key=lambda l: key(l)[0])  # stable: the order within each kind is kept


def resorted(result):
    """A plain solve's linkages in the order of :func:`ranking` (pure path synthesis: sane ones first).

    Parameters
    ----------
    result : SynthesisResult
        Changed in place.

    Returns
    -------
    SynthesisResult
        The same result.

    Examples
    --------
    The 20 sane candidates of these 8 points first, then the 16 insane ones:

    >>> import numpy as np
    >>> from linkage_lab import synthesize
    >>> from linkage_lab.mechanisms import random_problems
    >>> _, problem = next(random_problems(0, 8, 1, np.random.default_rng(3)))  # 8 path points, no pose
    >>> key = ranking(problem)
    >>> insane = [key(lk)[0] for lk in resorted(synthesize(problem)).linkages]
    >>> insane == [False] * 20 + [True] * 16
    True
    """
    if result.linkages and not result.problem.m:
        result.linkages = _sane_first(result.linkages, result.problem)
    return result



def extent(fourbar: FourBar) -> float:
    """Largest link of a four-bar (with a prismatic output: its crank), or distance of its coupler point from a
    moving pivot (the size of ``SANE_SIZE``).

    Parameters
    ----------
    fourbar : FourBar

    Returns
    -------
    float

    Examples
    --------
    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> round(extent(example1_mechanism()), 3)   # Table 2: coupler point (1, -1) to output moving pivot (-1, 4)
    5.385
    """
    L = fourbar.link_lengths()  # empty with a prismatic output, whose RP dyad has no moving pivot either
    pins = [abs(d.moving_pivot) for d in (fourbar.input, fourbar.output) if d.moving_pivot is not None]
    return float(max(list(L.values()) + [fourbar.input.length] + pins))


def as_linkage(result, start, fb: FourBar, ci: int, errs, defects=None, task: float | None = None):
    """A refined four-bar as a ranked Linkage (None if it grew out of all proportion); ``defects`` if known.

    Parameters
    ----------
    result : SynthesisResult
        The result the linkage joins (its dyads are appended at the end, :func:`add_dyads`).
    start : Linkage
        The linkage the refinement started from (its orientation set, its size).
    fb : FourBar
        The refined four-bar.
    ci : int
        Its circuit.
    errs : list of CircuitErrors
        The errors of each of its circuits; with a crank MIC read again at position 1 where the crank
        points at its direction (:func:`~linkage_lab.metrics.read_at_crank`), as the synthesis reads it.
    defects : Defects, optional
        Computed when not given (and with a crank MIC, from the errors read again).
    task : float, optional
        The task's extent (:func:`~linkage_lab.quality.task_extent` of the positions), computed when not given.

    Returns
    -------
    Linkage or None

    Examples
    --------
    Example 2's best linkage, read again as if refined: same errors, marked refined,
    its dyads numbered after the result's four:

    >>> from linkage_lab import load_problem, synthesize
    >>> problem = load_problem("data/examples/example2.json")
    >>> result = synthesize(problem)
    >>> from linkage_lab.metrics import circuit_errors
    >>> best = result.best
    >>> errs = [circuit_errors(c, problem.z, problem.angles) for c in best.fourbar.circuits()]
    >>> again = as_linkage(result, best, best.fourbar, best.circuit, errs)
    >>> again.refined, again.dyads, bool(abs(again.score - best.score) < 1e-12)
    (True, (4, 5), True)
    """
    size = result.frame.scale
    if extent(fb) > SIZE_LIMIT * max(extent(start.fourbar), diagonal(result.problem.z)):
        return None
    problem, crank = result.problem, result.problem.mixed_constraints.crank
    if crank is not None:
        errs = read_at_crank(fb.circuits(), errs, problem.z, problem.angles, crank.theta1 + crank.phi0)
        defects = None
    err = errs[ci]
    circuit = fb.circuits()[ci]
    conf = fb.pivots(*[v[0] for v in circuit.parameters(np.array([err.parameters[0]]))])
    i = len(result.dyads)
    error = score(err, size)
    defects = defects if defects is not None else linkage_defects(fb, ci, errs, size)
    return Linkage((i, i + 1), start.orientation_set, fb, ci, err, fb.grashof(), conf, error, defects, refined=True,
                   quality=assess_fourbar(fb, error, defects.transmission_angle,
                                          task_extent(problem.z) if task is None else task),
                   mic=carried_mic(fb.input, problem.mixed_constraints, 1e-9 * size, conf["moving"][0]))


def _defect_free(linkage) -> bool:
    return linkage.defects is not None and linkage.defects.defect_free


def good(linkage, problem: Problem) -> bool:
    """Defect-free, and in pure path synthesis sane too (:func:`ranking`).

    Parameters
    ----------
    linkage : Linkage
    problem : Problem

    Returns
    -------
    bool

    Examples
    --------
    >>> from linkage_lab import load_problem, synthesize
    >>> problem = load_problem("data/examples/example2.json")
    >>> result = synthesize(problem)
    >>> good(result.best, problem)
    True
    """
    return _defect_free(linkage) and (problem.m > 0 or sane(linkage, SANE_SIZE * diagonal(problem.z)))


def settled(linkage, problem: Problem, exact: float = EXACT) -> bool:
    """Met exactly and :func:`good`: nothing left to gain.

    Parameters
    ----------
    linkage : Linkage
    problem : Problem
    exact : float
        The error score below which a linkage meets the positions exactly.

    Returns
    -------
    bool

    Examples
    --------
    Example 2's best linkage is good but not exact (its score is 0.021):

    >>> from linkage_lab import load_problem, synthesize
    >>> problem = load_problem("data/examples/example2.json")
    >>> result = synthesize(problem)
    >>> settled(result.best, problem), settled(result.best, problem, exact=0.05)
    (False, True)
    """
    return linkage.score < exact and good(linkage, problem)


def add_dyads(result, linkage) -> None:
    """Append a refined linkage's dyads to the result (its ``dyads`` indices point there), with their roles.

    Parameters
    ----------
    result : SynthesisResult
        Changed in place.
    linkage : Linkage

    Examples
    --------
    >>> from linkage_lab import load_problem, synthesize
    >>> problem = load_problem("data/examples/example2.json")
    >>> result = synthesize(problem)
    >>> before = len(result.dyads)
    >>> add_dyads(result, result.best)
    >>> len(result.dyads) - before, result.dyad_roles[-2:]
    (2, ['input', 'output'])
    """
    result.dyads += [linkage.fourbar.input, linkage.fourbar.output]
    result.dyad_sets += [linkage.orientation_set, linkage.orientation_set]
    # the dyads are this linkage's alone: "mic" only where it keeps every given MIC (with the crank MIC, a
    # circuit that never points the crank at its direction keeps the fixed pivot at most)
    keeps = linkage.mic and keeps_mic(linkage, given_mic(result.problem.mixed_constraints))
    result.dyad_roles += ["mic" if keeps else "input", "output"]


def better_on_both(a, b, given: tuple[str, ...]) -> bool:
    """Whether linkage ``a`` ranks before ``b`` by the design score and by the errors alike.

    Each comparison is :func:`linkage_lab.results.rank_key`'s: defect-free
    first, then keeping every given MIC, then the score. The refinement
    compares by errors alone; a linkage better on both counts is better
    whatever the result's ranking.

    Parameters
    ----------
    a, b : Linkage
    given : tuple of str
        The MIC the problem gives (:func:`linkage_lab.input_link.given_mic`).

    Returns
    -------
    bool

    Examples
    --------
    >>> from linkage_lab import load_problem, synthesize
    >>> result = synthesize(load_problem("data/examples/example2.json"))
    >>> better_on_both(result.best, result.best, ()), better_on_both(result.best, result.linkages[-1], ())
    (False, True)
    """
    return all(rank_key(a, by, given=given) < rank_key(b, by, given=given) for by in ("quality", "error"))


def rejoin(result, linkage, source) -> bool:
    """Put an unrefined linkage back among a refined result's linkages, unless it is there already.

    The refinement compares linkages by their errors, so a refined linkage can
    replace an algebraic one that was better on every count than the linkage
    the refinement ends with (:func:`better_on_both`); putting that one back
    lets the final ranking choose it.

    Parameters
    ----------
    result : SynthesisResult
        The refined result; changed in place (the linkage's dyads are appended, :func:`add_dyads`).
    linkage : Linkage
        A linkage of the unrefined result.
    source : SynthesisResult
        The result ``linkage`` belongs to (its orientation set joins too where the
        refined result is another solve's).

    Returns
    -------
    bool
        Whether it joined (False: it was there already).

    Examples
    --------
    >>> from linkage_lab import load_problem, synthesize
    >>> problem = load_problem("data/examples/example2.json")
    >>> result, other = synthesize(problem), synthesize(problem)
    >>> before = len(result.linkages)
    >>> rejoin(result, result.best, result)                  # there already: nothing changes
    False
    >>> rejoin(result, other.linkages[3], other)             # another solve's linkage joins with its dyads
    True
    >>> joined = result.linkages[-1]
    >>> len(result.linkages) - before, result.dyads[joined.dyads[1]] is other.linkages[3].fourbar.output
    (1, True)
    >>> result.orientation_sets[joined.orientation_set] is other.orientation_sets[other.linkages[3].orientation_set]
    True
    """
    if any(l is linkage for l in result.linkages):
        return False
    own = source.orientation_sets[linkage.orientation_set]
    k = next((i for i, o in enumerate(result.orientation_sets) if o is own), None)
    if k is None:
        k = len(result.orientation_sets)
        result.orientation_sets.append(own)
    n = len(result.dyads)
    linkage = replace(linkage, dyads=(n, n + 1), orientation_set=k)
    add_dyads(result, linkage)
    result.linkages.append(linkage)
    return True


class Kept:
    """A result's linkages while refinements arrive: a refined linkage is kept only where it ranks better.

    It replaces its start where it ranks better by :func:`ranking` (one from an
    MSP start, ``k`` None, joins the list where it ranks better than all), and
    never where it fits worse than its start, unless ``sane_exception`` (pure
    path synthesis) and the refinement made an insane start sane. :meth:`close`
    ranks the list as the result asked and records the fits.

    Parameters
    ----------
    problem : Problem
    result : SynthesisResult
        The result being refined (its linkages are the starting list).
    sane_exception : bool
        Keep a refinement that fits worse but made an insane start sane (pure path synthesis).

    Examples
    --------
    Nothing refined yet: Example 2's nine linkages, not settled (none is exact);
    closing it ranks them and says so:

    >>> from linkage_lab import load_problem, synthesize
    >>> problem = load_problem("data/examples/example2.json")
    >>> result = synthesize(problem)
    >>> kept = Kept(problem, result)
    >>> len(kept.out), kept.settled()
    (9, False)
    >>> kept.close(0).notes[-1]
    'refined 0 start(s) by nonlinear least squares (input order, one circuit, MIC and MOC kept)'
    """

    def __init__(self, problem: Problem, result, sane_exception: bool = False):
        self.problem, self.result, self.sane_exception = problem, result, sane_exception
        self.key = ranking(problem)
        self.size = result.frame.scale if result.frame is not None else 1.0
        self.task = task_extent(result.problem.z)  # once for every refined linkage (as_linkage)
        self.out = list(result.linkages)
        # refined linkages at a least-squares minimum (kept as objects, not by id: the id of a linkage dropped
        # meanwhile may be reused by a new one), and each refined linkage with its fit (the polish continues it)
        self.converged, self.fits = list(result.refinement.converged), list(result.refinement.fits)

    def settled(self) -> bool:
        """Whether the best linkage so far (by :func:`ranking`) is :func:`settled`: nothing left to gain.

        Returns
        -------
        bool
            True where the best kept linkage meets the positions to ``EXACT`` and is :func:`good`.

        Examples
        --------
        Five exact poses of a random crank-rocker: the algebraic best meets them exactly already:

        >>> import numpy as np
        >>> from linkage_lab import synthesize
        >>> from linkage_lab.mechanisms import random_problems
        >>> _, p = next(random_problems(5, 0, 1, np.random.default_rng(1)))
        >>> Kept(p, synthesize(p)).settled()
        True
        """
        top = min(self.out, key=self.key) if self.out else None
        return top is not None and settled(top, self.problem)

    def take(self, k, link, fit, refined, defects=None) -> None:
        """Keep a refined linkage where it ranks better than its start (or than all, from an MSP start).

        The refined four-bar becomes a linkage of the result (:func:`as_linkage`); it is dropped
        where it grew out of proportion, or fits worse than its start (unless ``sane_exception``
        and it made an insane start sane). A kept one replaces the start ``k`` (``k`` None: joins
        the list), its dyads are appended (:func:`add_dyads`) and its fit recorded, as converged
        where the least squares converged.

        Parameters
        ----------
        k : int or None
            The start's index in the result's linkages; None for an MSP start.
        link : Linkage
            The start.
        fit : Fit
            Its least-squares refinement (:class:`~linkage_lab.refine.fit.Fit`).
        refined : tuple (FourBar, int, list of CircuitErrors) or None
            :meth:`~linkage_lab.refine.fit.Fit.result` of the fit; None: nothing to keep.
        defects : Defects, optional
            The refined linkage's defects, where computed already.

        Examples
        --------
        Example 2's best linkage refined from its own start fits better, and replaces it:

        >>> from linkage_lab import load_problem, synthesize
        >>> from linkage_lab.refine.fit import Fit
        >>> problem = load_problem("data/examples/example2.json")
        >>> result = synthesize(problem, rank_by="error")
        >>> kept = Kept(problem, result)
        >>> start = result.linkages[0]
        >>> fit = Fit.of(problem, start, result.frame.scale).run(60)
        >>> kept.take(0, start, fit, fit.result())
        >>> kept.out[0] is not start, kept.out[0].refined, bool(kept.out[0].score < start.score)
        (True, True, True)
        """
        if refined is None:
            return
        key = self.key
        new = as_linkage(self.result, link, *refined, defects=defects, task=self.task)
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
        """The result with the kept linkages ranked as it asked (:func:`ranked`), the fits recorded, a note.

        Parameters
        ----------
        starts : int
            Starts refined, for the note.

        Returns
        -------
        SynthesisResult
            The result given to :class:`Kept` (changed in place): its linkages, its refinement's
            converged linkages and fits, a note of the starts refined.

        Examples
        --------
        >>> from linkage_lab import load_problem, synthesize
        >>> problem = load_problem("data/examples/example2.json")
        >>> result = Kept(problem, synthesize(problem)).close(3)
        >>> result.notes[-1]
        'refined 3 start(s) by nonlinear least squares (input order, one circuit, MIC and MOC kept)'
        """
        result = self.result
        result.linkages = ranked(self.out, self.problem, result.frame, result.notes, result.rank_by)
        result.refinement = replace(result.refinement, converged=tuple(self.converged), fits=tuple(self.fits))
        result.notes.append(f"refined {starts} start(s) by nonlinear least squares "
                            "(input order, one circuit, MIC and MOC kept)")
        return result
