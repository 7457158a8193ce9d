"""The path strategy: the refinement of pure path synthesis (no pose, m = 0).

With no pose to hold the coupler, the least squares crawl along flat valleys
and a few evaluations say little of where a start ends: every start is run to
convergence in turn (the reference iteration,
:func:`~linkage_lab.least_squares.levenberg_marquardt`), within the budget
:data:`budget.PATH`, and the ranking puts *sane* linkages first
(:func:`~linkage_lab.refine.ranking.ranking`). :func:`refine` runs the stages:
re-parametrize and refine (:func:`refine_result`), alternate solves at the
refined crank angles with refinements (:func:`alternate`), a fallback over
every candidate and orientation set where no good linkage (or only a poor
one, :func:`poor_path`) was found, solves at other parameters t_i
(:func:`other_parameters`), and for collinear points Hoekens' straight-line
linkage placed on their segment (:func:`straight_line`).
:func:`refit` is the polish of one linkage towards the paper's mean distance.
"""

from __future__ import annotations

import numpy as np

from ..gmanifold import fit_manifold, manifold_rows
from ..parameters import open_chord_parameters, uniform_parameters
from ..problem import Problem
from ..quaternion import to_quaternion
from ..results import OrientationSet
from ..straight_line import placed_on_segment, straight_line_task
from . import budget
from .budget import EXACT, MAX_NFEV
from .fit import Fit, Start, fits_of, refine_linkage, refine_starts
from .stack import fit_results, run_stacked
from .ranking import Kept, add_dyads, as_linkage, good, ranked, ranking, resorted, settled
from .reparametrize import crank_parameters, reparametrize

#: Starts run ahead first where they are stacked (:func:`refine_result`): a settled linkage ends the loop
#: (in 1 of the 6 fallbacks of the (0, 40) timing set, after 10 of 56 starts), and a stack costs about
#: 0.7 ms a round besides its fits' 0.1 ms each; the others run ahead together after them.
STACKED_FIRST = 16

__all__ = ["refine", "refine_result", "alternate", "other_parameters", "poor_path", "straight_line", "refit"]


def refine_result(problem: Problem, result, candidates: int = 4, all_sets: bool = False,
                  finalists: int | None = None, msp: bool = True, stacked: bool = False):
    """Refine the best ``candidates`` linkages of a result, and the MSP starts, each in turn; keep what ranks better.

    No screening: each start is run to convergence (``MAX_NFEV``) in the order
    of the starts, at most ``finalists`` (duplicates dropped), until a good
    linkage meets the points exactly. The MSP starts are the best linkage's
    orientation set's (``budget.PATH.msp_starts`` of them), or every set's
    where ``all_sets`` or MIC are given. A refined linkage replaces its start
    where it ranks better, or where it fits worse but made an insane start sane
    (:class:`~linkage_lab.refine.ranking.Kept`).

    With ``stacked``, the starts' least squares run ahead many at once
    (:func:`~linkage_lab.refine.stack.run_stacked`: the same iteration and
    options, one numpy call a round for all of them), the first
    ``STACKED_FIRST`` of them, then all the others if none settled it, and are
    scored at once (:func:`~linkage_lab.refine.stack.fit_results`); the loop
    reads them in the same order, so a start that it would not have run
    (after a settled linkage, or a duplicate) may be run but is not used.
    This is the fast form of the loop (the fallback over every start uses
    it); ``tests/test_refine_stacked.py`` checks that the two end at the same
    linkages.

    Parameters
    ----------
    problem : Problem
        Pure path synthesis.
    result : SynthesisResult
        The linkages to start from (ranked).
    candidates : int
        Best RR-RR linkages refined.
    all_sets : bool
        MSP starts of every orientation set (else the best linkage's set's, ``budget.PATH.msp_starts``).
    finalists : int, optional
        At most this many starts run (``budget.PATH.finalists``).
    msp : bool
        Whether MSP starts are refined at all.
    stacked : bool
        Run the starts at once (see above), not one by one.

    Returns
    -------
    SynthesisResult
        The result with its refined linkages, ranked as ``result`` asked, the starts counted in its notes.

    Examples
    --------
    Twelve exact points of a random crank-rocker: the refined best ranks at least as well as the algebraic one.

    >>> from linkage_lab.mechanisms import random_problems
    >>> from linkage_lab.synthesis import synthesize
    >>> _, p = next(iter(random_problems(0, 12, 1, np.random.default_rng(3))))
    >>> solve = lambda q, senses, t: synthesize(q, senses=senses, parameters=t, rank_by="error")
    >>> key = ranking(p)
    >>> result = synthesize(p, rank_by="error")
    >>> refined = refine_result(p, result, candidates=1)
    >>> key(refined.best) <= key(result.best), refined.notes[-1][:30]
    (True, 'refined 3 start(s) by nonlinea')
    """
    if finalists is None:
        finalists = budget.PATH.finalists
    size = result.frame.scale if result.frame is not None else 1.0
    starts = refine_starts(problem, result, candidates, msp, all_sets, scored=True,
                           msp_count=None if all_sets else budget.PATH.msp_starts)
    kept = Kept(problem, result, sane_exception=True)
    fits = fits_of(problem, starts, size)
    links = [fit.model.full(fit.x)[:10] for _, _, fit in fits]  # each start's four-bar
    outcomes: list = []  # stacked: (result, defects) of the starts run ahead
    done: list[np.ndarray] = []
    for i, ((k, link, fit), f) in enumerate(zip(fits, links)):
        if kept.settled() or len(done) >= finalists:
            break
        if any(np.abs(f - g).max() < 1e-6 * size for g in done):
            continue  # the same four-bar as one carried on already
        if stacked:
            if i >= len(outcomes):  # run the next starts ahead at once, and score them at once
                stop = len(fits) if outcomes else i + STACKED_FIRST  # the first STACKED_FIRST, then the rest
                ahead = [fit for _, _, fit in fits[len(outcomes):stop]]
                run_stacked(ahead, MAX_NFEV, structured=True)
                outcomes += fit_results(ahead, size)
            refined, defects = outcomes[i]
        else:
            refined, defects = fit.run(MAX_NFEV).result(), None
        done.append(fit.model.full(fit.x)[:10])
        kept.take(k, link, fit, refined, defects)
    return kept.close(len(starts))


def refine(problem: Problem, solve, result, candidates: int | None = None, rounds: int | None = None,
           exact: float = EXACT, reparametrize_rounds: int | None = None, stacked: bool = True):
    """The path strategy's stages (see the module text); ``None`` settings are ``budget.PATH``'s.

    Parameters
    ----------
    problem : Problem
        Pure path synthesis.
    solve : callable
        ``solve(problem, senses, parameters)``: the synthesis without refinement.
    result : SynthesisResult
        The algebraic solve.
    candidates, rounds, reparametrize_rounds : int, optional
        Candidates of the first refinement, rounds of :func:`alternate`, re-solves of the
        re-parametrization.
    exact : float
        The score below which a linkage meets the points exactly.
    stacked : bool
        The fallback's starts run at once (:func:`refine_result`'s ``stacked``), else one by one.

    Returns
    -------
    SynthesisResult
        Refined, not yet polished (:func:`linkage_lab.refine.driver.polish`).

    Examples
    --------
    >>> from linkage_lab.mechanisms import random_problems
    >>> from linkage_lab.synthesis import synthesize
    >>> _, p = next(iter(random_problems(0, 12, 1, np.random.default_rng(3))))
    >>> solve = lambda q, senses, t: synthesize(q, senses=senses, parameters=t, rank_by="error")
    >>> key = ranking(p)
    >>> result = synthesize(p, rank_by="error")
    >>> best = refine(p, solve, result).best
    >>> bool(best.score < result.best.score / 10), good(best, p)
    (True, True)
    """
    if candidates is None:
        candidates = budget.PATH.candidates
    if rounds is None:
        rounds = budget.PATH.rounds
    if reparametrize_rounds is None:
        reparametrize_rounds = budget.PATH.reparametrize_rounds
    first = refine_result(problem, reparametrize(problem, result, solve, reparametrize_rounds), candidates)
    best = alternate(problem, solve, first, rounds, exact)
    if best.linkages and (not good(best.best, problem) or poor_path(best.best, problem)):
        # no good linkage yet, or a poor one: start from every candidate and every orientation set's input link
        best = refine_result(problem, best, candidates=len(best.linkages), all_sets=True, stacked=stacked)
    if not (best.linkages and good(best.best, problem) and best.best.score <= budget.PATH.other_poor):
        best = other_parameters(problem, solve, best)
    if not (best.linkages and settled(best.best, problem, exact)):
        best = straight_line(problem, best)
    return best


def poor_path(linkage, problem: Problem) -> bool:
    """Pure path synthesis: whether a good linkage is still poor, so that the fallback over every start runs.

    Poor is a score above ``budget.PATH.poor``, or a near pair of points that the fit does not follow: met
    the other way round (``Defects.reversed_pairs``, no order defect) while the step between the points
    themselves runs across the step between the coupler points that meet them, or against it (more than 45
    degrees off: more across the curve than along it). A faithful fit of a pair that the data has slightly
    backwards (a digitizer's slip) meets it backwards along the data's own step; one that crosses the pair
    passes it within about its distance, coarser than the data's finest spacing (a seeded exact (0, 12)
    problem: path errors 1.4e-3 and 2.6e-3 diagonals at a pair 4.3e-3 apart, the steps 67 degrees apart;
    the fallback refines it to the source mechanism).

    Parameters
    ----------
    linkage : Linkage
        A good linkage (:func:`~linkage_lab.refine.ranking.good`) of pure path synthesis.
    problem : Problem

    Returns
    -------
    bool

    Examples
    --------
    Exact points of a random crank-rocker, met by its own coupler curve: not poor.

    >>> from linkage_lab.mechanisms import random_problems
    >>> from linkage_lab.synthesis import synthesize
    >>> fb, p = next(iter(random_problems(0, 12, 1, np.random.default_rng(3))))
    >>> best = synthesize(p, refine=True).best
    >>> bool(best.score < 1e-9), poor_path(best, p)
    (True, False)
    """
    if linkage.score > budget.PATH.poor:
        return True
    if linkage.defects is None or not linkage.defects.reversed_pairs:
        return False
    k = np.array(linkage.defects.reversed_pairs)
    met, z = linkage.errors.points, problem.z
    step, met_step = z[k + 1] - z[k], met[k + 1] - met[k]
    return bool(np.any((step * np.conj(met_step)).real <= np.abs(step) * np.abs(met_step) * np.sqrt(0.5)))


def straight_line(problem: Problem, result):
    """Pure path synthesis of collinear points: refine Hoekens' straight-line linkage placed on their segment.

    Six collinear points give no MSP input link, so no linkage at all to start from, and with more points the
    algebra's candidates need not be the best starts either. Where the points are a straight-line task
    (:func:`linkage_lab.straight_line.straight_line_task`), the four placements of
    :func:`linkage_lab.straight_line.placed_on_segment` are refined (``MAX_NFEV`` evaluations each, from their
    own crank angles); each refined linkage comes with an orientation set of its own (the coupler angles it
    meets the points at, no MSP or task curve) and joins the result, which is ranked again.

    Parameters
    ----------
    problem : Problem
        Pure path synthesis.
    result : SynthesisResult
        The result so far (it may have no linkage).

    Returns
    -------
    SynthesisResult
        ``result``, with the refined straight-line linkages where the points are collinear.

    Examples
    --------
    Six points on a line (no real dyad, so no linkage without this start):

    >>> from linkage_lab.problem import Problem
    >>> from linkage_lab.synthesis import synthesize
    >>> p = Problem.from_dict({"positions": [{"x": x, "y": 0.5 * x} for x in range(6)], "dyad_types": ["RR"]})
    >>> result = synthesize(p)
    >>> len(result.linkages)
    0
    >>> best = straight_line(p, result).best
    >>> bool(best.mean_path_error < 1e-9), best.defects.defect_free, best.fourbar.output.type
    (True, True, 'RR')
    """
    z = problem.z
    if not straight_line_task(problem):
        return result
    size = result.frame.scale
    out = list(result.linkages)
    for fb, phi, sign in placed_on_segment(z):
        k = len(result.orientation_sets)
        start = Start(fb, 0, None, k, phi, sign)
        fit = Fit.of(problem, start, size)
        refined = fit.run(MAX_NFEV).result() if fit is not None else None
        if refined is None:
            continue
        new = as_linkage(result, start, *refined)
        if new is None:
            continue
        zeta = new.errors.angles
        local = result.frame.point_in(new.errors.points)
        sense = "ccw" if fit.model.sense > 0 else "cw"
        result.orientation_sets.append(OrientationSet(sense, None, None, zeta, np.ones(len(z)),
                                                      fit_manifold(manifold_rows(to_quaternion(local.real, local.imag,
                                                                                               zeta)))))
        out.append(new)
        add_dyads(result, new)
    result.notes.append("collinear points: refined Hoekens' straight-line linkage placed on their segment "
                        "(4 placements)")
    result.linkages = ranked(out, problem, result.frame, result.notes, result.rank_by)
    return result


def alternate(problem: Problem, solve, best, rounds: int, exact: float = EXACT):
    """Solve again at the best linkage's crank angles and refine, at most ``rounds`` times while it improves.

    A best linkage at a least-squares minimum ends it: solved again at its
    crank angles, it is refined back to itself. Each round refines
    ``budget.PATH.alt_candidates`` candidates (MSP starts only if
    ``budget.PATH.alt_msp``).

    Parameters
    ----------
    problem : Problem
    solve : callable
        ``solve(problem, senses, parameters)``: the synthesis without refinement.
    best : SynthesisResult
        A refined result.
    rounds : int
        At most this many solves.
    exact : float
        A best linkage scoring below this ends it.

    Returns
    -------
    SynthesisResult
        ``best``, or the result of the last round that ranked better.

    Examples
    --------
    >>> from linkage_lab.mechanisms import random_problems
    >>> from linkage_lab.synthesis import synthesize
    >>> _, p = next(iter(random_problems(0, 12, 1, np.random.default_rng(3))))
    >>> solve = lambda q, senses, t: synthesize(q, senses=senses, parameters=t, rank_by="error")
    >>> key = ranking(p)
    >>> first = refine_result(p, synthesize(p, rank_by="error"), candidates=1)
    >>> again = alternate(p, solve, first, 1)
    >>> key(again.best) <= key(first.best), bool(again.best.score < first.best.score)
    (True, True)
    """
    key = ranking(problem)
    for _ in range(rounds if problem.n else 0):
        if not best.linkages or best.best.score < exact:
            break
        if any(l is best.best for l in best.refinement.converged):
            break
        start = crank_parameters(best.best)
        if start is None:
            break
        sense, t = start
        try:
            new = resorted(solve(problem, (sense,), {sense: t}))
        except Exception:  # no solve at these parameters: keep what we have
            break
        if not new.linkages:
            break
        new = refine_result(problem, new, budget.PATH.alt_candidates, msp=budget.PATH.alt_msp)
        if key(new.best) >= key(best.best):
            break
        new.notes.append("solved again at the crank angles of the refined linkage, and refined")
        best = new
    return best


def other_parameters(problem: Problem, solve, result):
    """No good linkage (or a poor one, or none): solve at other parameters, refine the best.

    Chord length (Eq. 19's t_i here) can be far from the crank's own
    parameters; uniform steps and chord length scaled so that the points span
    each fraction of a turn in ``budget.PATH.spans`` give other task curves (both
    senses), and the ``budget.PATH.other_solves`` solves whose best linkage ranks best by
    :func:`ranking` are refined. The best result is kept.

    Parameters
    ----------
    problem : Problem
    solve : callable
        ``solve(problem, senses, parameters)``: the synthesis without refinement.
    result : SynthesisResult
        The result so far (it may have no linkage).

    Returns
    -------
    SynthesisResult
        ``result``, or a refined solve at other parameters whose best ranks better.

    Examples
    --------
    >>> from linkage_lab.mechanisms import random_problems
    >>> from linkage_lab.synthesis import synthesize
    >>> _, p = next(iter(random_problems(0, 12, 1, np.random.default_rng(3))))
    >>> solve = lambda q, senses, t: synthesize(q, senses=senses, parameters=t, rank_by="error")
    >>> key = ranking(p)
    >>> result = synthesize(p, rank_by="error")
    >>> other = other_parameters(p, solve, result)
    >>> key(other.best) <= key(result.best), other.notes[-1][:40]
    (True, 'solved again at other parameters t_i (un')
    """
    key = ranking(problem)
    z = problem.z
    solves = []
    for span in budget.PATH.spans:
        for t in (uniform_parameters(len(z), span), open_chord_parameters(z, span)):
            try:
                new = resorted(solve(problem, ("ccw", "cw"), {"ccw": t, "cw": t}))
            except Exception:  # no solve at these parameters
                continue
            if new.linkages:
                solves.append(new)
    solves.sort(key=lambda r: key(r.best))
    best = result
    for new in solves[:budget.PATH.other_solves]:
        new = refine_result(problem, new, budget.PATH.alt_candidates, msp=False)
        if not best.linkages or key(new.best) < key(best.best):
            new.notes.append("solved again at other parameters t_i (uniform, chord length over part of a turn), "
                             "and refined")
            best = new
        if good(best.best, problem):
            break
    return best


def refit(problem: Problem, result, link, size: float):
    """The polish of one linkage (:func:`linkage_lab.refine.driver.polish`): refined again from it,
    with ``budget.PATH.irls_rounds`` reweighted rounds (towards the paper's mean distance).

    Parameters
    ----------
    problem : Problem
    result : SynthesisResult
        The result the linkage belongs to (not changed).
    link : Linkage
        The linkage to polish.
    size : float
        The points' RMS radius (the residuals are relative to it).

    Returns
    -------
    tuple (FourBar, int, list of CircuitErrors) or None
        :meth:`~linkage_lab.refine.fit.Fit.result`: the four-bar, its circuit and its errors on every
        circuit; None where it cannot be refined.

    Examples
    --------
    Twelve noisy points: the polished linkage meets them closer on average.

    >>> from linkage_lab.mechanisms import random_problems
    >>> from linkage_lab.synthesis import synthesize
    >>> _, p = next(iter(random_problems(0, 12, 1, np.random.default_rng(5), noise=0.01)))
    >>> result = synthesize(p, rank_by="error")
    >>> fourbar, circuit, errors = refit(p, result, result.best, result.frame.scale)
    >>> bool(errors[circuit].mean_path_error < result.best.mean_path_error)
    True
    """
    return refine_linkage(problem, link, size, irls_rounds=budget.PATH.irls_rounds)
