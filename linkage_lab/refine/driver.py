"""The refinement's driver: the strategy of the problem, then the polish and the notes.

:func:`refine_problem` dispatches once, on whether the positions carry poses:
the pose strategy (:mod:`linkage_lab.refine.pose`) or the path strategy
(:mod:`linkage_lab.refine.path`) refines the result; the best linkage is then
polished towards the paper's mean distance (:func:`polish`, with the
strategy's own ``refit``), and the notes say why where the refined best fits
worse than the unrefined best (:func:`said_against`).
"""

from __future__ import annotations

import numpy as np

from ..problem import Problem
from . import budget, path, pose
from .budget import EXACT, POLISH_COUNT
from .ranking import add_dyads, as_linkage, good, ranked, ranking, resorted, settled

__all__ = ["refine_problem", "polish", "said_against"]


def refine_problem(problem: Problem, solve, result, candidates: int | None = None, rounds: int | None = None,
                   exact: float = EXACT, reparametrize_rounds: int | None = None):
    """The whole refinement: the strategy of the problem (:func:`pose.refine` or :func:`path.refine`), the polish.

    The strategy re-parametrizes, refines, and alternately solves at the
    refined best linkage's crank angles and refines again, for at most
    ``rounds`` rounds while the best linkage improves (and has not met the
    positions to ``exact``, relative); ``None`` settings are the strategy's
    budget's (:data:`budget.POSE`, :data:`budget.PATH`). ``solve(problem,
    senses, parameters)`` is the synthesis without refinement. A result whose
    algebraic best linkage is exact and defect-free already is returned as it is.

    The refinement runs with BLAS on one thread (:func:`threadpoolctl.threadpool_limits`): its matrix
    products (J^T J, J M) have a few tens of columns, far below the size where threads pay, and where other
    work shares the cores the threads spin while they wait for each other. Pure path (0, 40) problems on a
    loaded machine (2 cores, load 6-7): 8.0 s CPU a problem (median) with OpenBLAS's default threads, 0.4-0.5 s
    on one thread, with the same linkages.

    Parameters
    ----------
    problem : Problem
    solve : callable
        ``solve(problem, senses, parameters)``: the synthesis without refinement.
    result : SynthesisResult
        The algebraic solve.
    candidates, rounds, reparametrize_rounds : int, optional
        The strategy's settings (its budget's where None).
    exact : float
        The score below which a linkage meets the positions exactly.

    Returns
    -------
    SynthesisResult
        The refined, polished result, ranked as ``result`` asked.

    Examples
    --------
    Three exact poses and five path points of a random crank-rocker:

    >>> from linkage_lab.mechanisms import random_grashof_fourbar, sample_problem
    >>> from linkage_lab.synthesis import synthesize
    >>> rng = np.random.default_rng(2)
    >>> p = sample_problem(random_grashof_fourbar(rng), 3, 5, rng)
    >>> before, after = synthesize(p).best, synthesize(p, refine=True).best   # calls this function
    >>> round(before.mean_path_error, 3), after.mean_path_error < 1e-12, after.defects.defect_free
    (0.047, True, True)
    """
    if result.linkages and settled(resorted(result).best, problem, exact):
        return result  # the algebraic solve is exact already (five exact poses, say)
    key = ranking(problem)
    unrefined = min(result.linkages, key=key) if result.linkages else None
    strategy = pose if problem.m else path
    # imported here: threadpoolctl sets KMP_DUPLICATE_LIB_OK in os.environ when imported, and importing the
    # package must not change the process's state (tests/test_structure.py)
    from threadpoolctl import threadpool_limits

    with threadpool_limits(1, user_api="blas"):
        best = strategy.refine(problem, solve, result, candidates, rounds, exact, reparametrize_rounds)
        return said_against(polish(problem, best, strategy.refit), unrefined, problem)


def polish(problem: Problem, result, refit, count: int | None = None):
    """Refit the best ``count`` RR-RR linkages to the paper's mean distance (IRLS), where not exact.

    ``refit(problem, result, linkage, size)`` is the strategy's (:func:`pose.refit`,
    :func:`path.refit`): a refined four-bar, its circuit and errors, or None. A
    refit linkage replaces its linkage where it ranks better.

    Parameters
    ----------
    problem : Problem
    result : SynthesisResult
        Changed in place and returned.
    refit : callable
        The strategy's polish of one linkage.
    count : int, optional
        Best linkages polished (``POLISH_COUNT``).

    Returns
    -------
    SynthesisResult

    Examples
    --------
    >>> from linkage_lab.mechanisms import random_problems
    >>> from linkage_lab.synthesis import synthesize
    >>> _, p = next(random_problems(5, 7, 1, np.random.default_rng(19), noise=0.02))
    >>> r = pose.refine_result(p, synthesize(p), candidates=2)
    >>> before = r.best.mean_path_error
    >>> bool(polish(p, r, pose.refit).best.mean_path_error <= before)   # towards the mean distance
    True
    """
    key = ranking(problem)
    size = result.frame.scale
    for k, link in enumerate(result.linkages[:POLISH_COUNT if count is None else count]):
        if link.score < 1e-9 or link.fourbar.output.type != "RR":
            continue
        refined = refit(problem, result, link, size)
        if refined is None:
            continue
        new = as_linkage(result, link, *refined)
        if new is not None and key(new) < key(link):
            result.linkages[k] = new
            add_dyads(result, new)
    result.linkages = ranked(result.linkages, problem, result.frame, result.notes, result.rank_by)
    return result


def said_against(result, unrefined, problem: Problem | None = None):
    """The refined result, its notes saying why where its best fits worse than the unrefined best.

    The refinement keeps a linkage only where it ranks better (defect-free first, then by error), so its best
    fits worse than the algebraic best only where that one has a defect the refined best lacks; the note names
    the defects.

    Parameters
    ----------
    result : SynthesisResult
        The refined result (its notes gain the reason).
    unrefined : Linkage or None
        The algebraic best linkage.
    problem : Problem, optional
        For the size test of pure path synthesis.

    Returns
    -------
    SynthesisResult
        ``result``.

    Examples
    --------
    >>> from linkage_lab.mechanisms import random_problems
    >>> from linkage_lab.synthesis import synthesize
    >>> _, p = next(random_problems(3, 5, 1, np.random.default_rng(1)))
    >>> r = synthesize(p)
    >>> len(said_against(r, r.best, p).notes) == len(synthesize(p).notes)   # no worse: nothing to say
    True
    """
    if unrefined is None or not result.linkages:
        return result
    best = result.best
    if best.score <= unrefined.score:
        return result
    d = unrefined.defects
    lacks = [name for name, has in (("circuit defect", d is not None and not d.one_circuit),
                                    ("branch defect", d is not None and d.branch_defect),
                                    ("order defect", d is not None and not d.in_order)) if has]
    if not lacks and problem is not None and not good(unrefined, problem):
        lacks = [f"more than {budget.SANE_SIZE:g} diagonals of the points large"]
    why = ", ".join(lacks) if lacks else "no defect"
    result.notes.append(f"the refined best linkage fits worse than the unrefined best (score {best.score:.3g} "
                        f"against {unrefined.score:.3g}), which has: {why}")
    return result
