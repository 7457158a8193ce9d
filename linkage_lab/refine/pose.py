"""The pose strategy: the refinement of problems whose positions carry poses (m > 0).

Poses fix the moving frame, so a few evaluations of least squares tell which
start ends best: every start is screened together (:func:`lm_stack`), the most
promising carried on together, within the budget :data:`budget.POSE`.
:func:`refine` runs the stages: re-parametrize and refine
(:func:`refine_result`), alternate solves at the refined crank angles with
refinements (:func:`alternate`), a fallback over every candidate where no
defect-free linkage was found, and where the positions are not met exactly
yet, solves over part of a turn (:func:`partial_turns`) and the best
linkage's least squares run on to convergence (:func:`finish`).
:func:`refit` is the polish of one linkage towards the paper's mean distance.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..parameters import open_chord_parameters, uniform_parameters
from ..problem import Problem
from . import budget
from .budget import EXACT, MAX_NFEV
from .fit import Fit, fits_of, refine_starts
from ..least_squares import sum_squares
from .stack import Stack, fit_results, run_stacked
from .ranking import Kept, add_dyads, as_linkage, good, ranked, ranking, resorted, settled
from .reparametrize import crank_parameters, reparametrize

__all__ = ["refine", "refine_result", "alternate", "partial_turns", "finish", "refit", "decimals", "precision",
           "met"]


def refine_result(problem: Problem, result, candidates: int = 4, all_sets: bool = False,
                  finalists: int | None = None, msp: bool = True, bar: float = np.inf, nfev: int | None = None):
    """Refine the best ``candidates`` linkages of a result, and the MSP starts; keep what ranks better.

    Every start is screened with ``budget.POSE.screen_nfev`` evaluations, all
    of them in one stacked computation (:func:`run_stacked`); the most
    promising ``finalists`` (by cost, duplicates dropped; none whose cost is
    not below ``bar`` or more than ``budget.POSE.race`` times the best's) are
    carried on together to ``nfev`` evaluations in all, screening included (by
    default ``MAX_NFEV`` over every set, ``budget.POSE.nfev`` otherwise), and
    their circuits, errors and defects computed in one stacked computation
    (:func:`fit_results`).

    A refined linkage replaces its start where it ranks better; one refined from
    an MSP start (:func:`~linkage_lab.refine.fit.msp_starts`, all orientation
    sets when MIC are given or ``all_sets``, the best linkage's otherwise) joins
    the list where it ranks better than the best (:class:`~linkage_lab.refine.ranking.Kept`).

    Parameters
    ----------
    problem : Problem
    result : SynthesisResult
        The solve to refine (changed in place and returned).
    candidates : int
        Best RR-RR linkages refined, besides the MSP starts.
    all_sets : bool
        MSP starts of every orientation set (the best linkage's set only otherwise, unless MIC are given).
    finalists : int, optional
        Starts carried on after screening (``budget.POSE.finalists``).
    msp : bool
        Whether the MSP starts are refined.
    bar : float
        A start whose cost after screening is not below it is not carried on.
    nfev : int, optional
        Evaluations of each finalist, screening included.

    Returns
    -------
    SynthesisResult
        ``result``, its linkages ranked again, refined ones where they rank better.

    Examples
    --------
    Noisy positions (5 poses, 7 path points) of a random crank-rocker:

    >>> from linkage_lab.mechanisms import random_problems
    >>> from linkage_lab.synthesis import synthesize
    >>> _, p = next(random_problems(5, 7, 1, np.random.default_rng(19), noise=0.02))
    >>> before = synthesize(p).best.score
    >>> after = refine_result(p, synthesize(p), candidates=2).best.score
    >>> round(before, 4), round(after, 4)
    (0.1187, 0.1122)
    """
    kept, count, chosen = _screened(problem, result, candidates, all_sets, finalists, msp, bar)
    if chosen and not kept.settled():
        # the fallback over every candidate and set (no defect-free linkage yet) gets the whole MAX_NFEV
        if nfev is None:
            nfev = MAX_NFEV if all_sets else budget.POSE.nfev
        run_stacked([fit for _, _, fit in chosen], nfev - budget.POSE.screen_nfev)
        _carried(kept, chosen)
    return kept.close(count)


def _screened(problem: Problem, result, candidates: int, all_sets: bool = False, finalists: int | None = None,
              msp: bool = True, bar: float = np.inf):
    """The screening of :func:`refine_result` (its arguments): ``(kept, starts screened, finalists)``, each
    finalist ``(k, start, its Fit after screening)`` (``k`` None for an MSP start), ``kept`` a :class:`Kept`."""
    if finalists is None:
        finalists = budget.POSE.finalists
    size = result.frame.scale if result.frame is not None else 1.0
    starts = refine_starts(problem, result, candidates, msp, all_sets, scored=False)
    fits = fits_of(problem, starts, size)
    if not all_sets and not problem.mixed_constraints.count:
        # the MSP starts (no MIC to meet) that start nearest to the positions, by their residuals at the start
        msp_fits = [e for e in fits if e[0] is None]
        if len(msp_fits) > budget.POSE.msp_starts:
            stack = Stack([fit for _, _, fit in msp_fits])
            r = stack.residuals(np.arange(len(msp_fits)), np.array([fit.x for _, _, fit in msp_fits]))
            cost = np.where(np.isfinite(r).all(axis=1), sum_squares(r), np.inf)
            keep = {id(msp_fits[j][2]) for j in np.argsort(cost, kind="stable")[:budget.POSE.msp_starts]}
            fits = [e for e in fits if e[0] is not None or id(e[2]) in keep]
    run_stacked([fit for _, _, fit in fits], budget.POSE.screen_nfev)
    fits.sort(key=lambda e: e[2].cost)
    done: list[np.ndarray] = []
    chosen = []
    for k, link, fit in fits:
        if len(done) >= finalists or fit.failed or fit.cost > budget.POSE.race * fits[0][2].cost or fit.cost >= bar:
            break
        f = fit.model.full(fit.x)[:10]
        if any(np.abs(f - g).max() < 1e-6 * size for g in done):
            continue  # the same four-bar as one carried on already
        done.append(f)
        chosen.append((k, link, fit))
    return Kept(problem, result), len(starts), chosen


def _carried(kept: Kept, chosen) -> None:
    """Keep the finalists of :func:`_screened`, run on, where they rank better (until one settles it); their
    circuits, errors and defects in one stacked computation (:func:`fit_results`); record their least cost."""
    result = kept.result
    if not chosen:
        return
    size = result.frame.scale if result.frame is not None else 1.0
    cost = min([fit.cost for _, _, fit in chosen if not fit.failed] + [result.refinement.cost])
    result.refinement = replace(result.refinement, cost=cost)
    for (k, link, fit), (refined, defects) in zip(chosen, fit_results([fit for _, _, fit in chosen], size)):
        if kept.settled():
            break
        kept.take(k, link, fit, refined, defects)


def refine(problem: Problem, solve, result, candidates: int | None = None, rounds: int | None = None,
           exact: float = EXACT, reparametrize_rounds: int | None = None):
    """The pose strategy's stages (see the module text); ``None`` settings are ``budget.POSE``'s.

    Parameters
    ----------
    problem : Problem
    solve : callable
        ``solve(problem, senses, parameters)``: the synthesis without refinement.
    result : SynthesisResult
        The algebraic solve to start from.
    candidates, rounds, reparametrize_rounds : int, optional
        Candidates refined in each refinement, rounds of :func:`alternate`, re-solves of
        :func:`~linkage_lab.refine.reparametrize.reparametrize`.
    exact : float
        The score below which a linkage meets the positions exactly.

    Returns
    -------
    SynthesisResult
        The best refined result (before the polish of :func:`linkage_lab.refine.driver.polish`).

    Examples
    --------
    >>> from linkage_lab.mechanisms import random_grashof_fourbar, sample_problem
    >>> from linkage_lab.synthesis import synthesize
    >>> rng = np.random.default_rng(2)
    >>> p = sample_problem(random_grashof_fourbar(rng), 3, 5, rng)   # exact: 3 poses, 5 path points
    >>> solve = lambda q, s, t: synthesize(q, senses=s, parameters=t, rank_by="error")
    >>> best = refine(p, solve, synthesize(p)).best
    >>> bool(best.score < 1e-12 and best.defects.defect_free)
    True
    """
    if candidates is None:
        candidates = budget.POSE.candidates
    if rounds is None:
        rounds = budget.POSE.rounds
    if reparametrize_rounds is None:
        reparametrize_rounds = budget.POSE.reparametrize_rounds
    first = refine_result(problem, reparametrize(problem, result, solve, reparametrize_rounds), candidates)
    best = alternate(problem, solve, first, rounds, candidates, exact)
    if best.linkages and not good(best.best, problem):
        # no defect-free linkage yet: start from every candidate and every orientation set's input link
        best = refine_result(problem, best, candidates=len(best.linkages), all_sets=True,
                             finalists=budget.POSE.fallback_finalists)
        if best.linkages and best.best.refined and not good(best.best, problem):
            # a refined, defective linkage: the solve at its crank angles may have better
            best = alternate(problem, solve, best, 1, candidates, exact)
    if best.linkages and not met(best.best, problem, best.frame.scale, exact):
        # the best misses the positions by more than their precision: a better basin may exist
        best = finish(problem, partial_turns(problem, solve, best, exact))
    return best


def decimals(value: float) -> int:
    """Decimals of a float in its shortest decimal form that reads back as the same float (trailing zeros dropped).

    Parameters
    ----------
    value : float

    Returns
    -------
    int
        Digits after the decimal point (negative for a multiple of a power of ten above 10).

    Examples
    --------
    >>> [decimals(v) for v in (0.35, -1.585, 3.0, 1e-05, 1.5e-07, 1200.0, 2 / 3)]
    [2, 3, 0, 5, 8, 0, 16]
    """
    mantissa, _, exponent = repr(abs(float(value))).partition("e")
    whole, _, fraction = mantissa.partition(".")
    return len(fraction.rstrip("0")) - int(exponent or 0)


def precision(problem: Problem) -> tuple[float, float]:
    """Half a unit in the last decimal the positions are written to: (coordinates, angles).

    The decimals of a data set are the median over its coordinates (and over
    its angles): a value that ends in zeros reads back shorter (1.0, -2.8 in a
    table of two decimals). Positions computed in floating point carry 15-17
    digits, and their precision is round-off.

    Parameters
    ----------
    problem : Problem

    Returns
    -------
    tuple of float
        Half a unit in the median last decimal of the coordinates, and of the
        angles (0 without poses).

    Examples
    --------
    >>> from linkage_lab.problem import Position
    >>> precision(Problem((Position(0.35, -1.16), Position(-1.585, -1.7, 5.853), Position(1.0, 2.25, 0.412))))
    (0.005, 0.0005)
    """
    def half_unit(values) -> float:
        return 0.5 * 10.0 ** -float(np.median([decimals(v) for v in values])) if values else 0.0

    return (half_unit([v for q in problem.positions for v in (q.x, q.y)]),
            half_unit([q.angle for q in problem.positions if q.angle is not None]))


def met(linkage, problem: Problem, size: float, exact: float = EXACT) -> bool:
    """:func:`~linkage_lab.refine.ranking.settled`, or defect-free and within the positions' :func:`precision`.

    Within the precision: a score (:func:`linkage_lab.results.score`, path
    errors relative to ``size``) no larger than that of a linkage missing
    every position by the largest displacement their rounding can make, √2
    half-units in the plane and a half-unit in angle. The data then say
    nothing more, and the search over part of a turn (:func:`partial_turns`,
    :func:`finish`) has nothing left to find: it is that search's goal where
    no linkage meets the positions to ``exact``, which rounded positions do
    not allow. (On exact positions of random crank-rockers rounded to three
    decimals, the refinement without the search left half the problems at
    more than twice the search's score, up to 0.17 against 1.5e-4; with this
    goal all but one end within it, ``tests/test_refine_exact.py``.) On
    positions computed in floating point it is :func:`settled` itself.

    Parameters
    ----------
    linkage : Linkage
    problem : Problem
    size : float
        The positions' RMS radius (the score's path errors are relative to it).
    exact : float
        The score below which a linkage meets the positions exactly.

    Returns
    -------
    bool

    Examples
    --------
    Exact positions of a random crank-rocker, and the same rounded to three
    decimals: the linkage refined on the rounded ones meets them within
    their rounding, not the exact ones exactly:

    >>> from dataclasses import replace
    >>> from linkage_lab.mechanisms import random_grashof_fourbar, sample_problem
    >>> from linkage_lab.synthesis import synthesize
    >>> rng = np.random.default_rng(2)
    >>> p = sample_problem(random_grashof_fourbar(rng), 3, 5, rng)
    >>> q = replace(p, positions=tuple(replace(s, x=round(s.x, 3), y=round(s.y, 3),
    ...             angle=None if s.angle is None else round(s.angle, 3)) for s in p.positions))
    >>> result = synthesize(q, refine=True)
    >>> met(result.best, q, result.frame.scale), met(result.best, p, result.frame.scale)
    (True, False)
    """
    if settled(linkage, problem, exact):
        return True
    path, angle = precision(problem)
    return bool(good(linkage, problem) and linkage.score <= np.sqrt(2) * path / size + angle)


def alternate(problem: Problem, solve, best, rounds: int, candidates: int, exact: float = EXACT):
    """Solve again at the best linkage's crank angles and refine, at most ``rounds`` times while it improves.

    A best linkage at a least-squares minimum that is defect-free ends it (solved
    again at its crank angles, it is refined back to itself; a defective one goes
    on: the solve may have defect-free candidates), and so does an algebraic best
    linkage (no refinement beat it, and its crank angles are nearly the
    parameters it was solved at, so the solve would repeat itself). Where
    :func:`~linkage_lab.refine.reparametrize.reparametrize` solved at these
    t_i already and declined the solve, that solve is refined instead of
    repeated, and its starts must be below the refined finalists' cost after
    screening (``bar``): a start above it there does not overtake them later.

    Parameters
    ----------
    problem : Problem
    solve : callable
        ``solve(problem, senses, parameters)``: the synthesis without refinement.
    best : SynthesisResult
        The refined result to improve.
    rounds, candidates : int
        At most this many rounds; candidates refined in each.
    exact : float
        A best linkage below this score ends it.

    Returns
    -------
    SynthesisResult
        The best result of the rounds (``best`` where none improved).

    Examples
    --------
    >>> from linkage_lab.mechanisms import random_grashof_fourbar, sample_problem
    >>> from linkage_lab.synthesis import synthesize
    >>> rng = np.random.default_rng(2)
    >>> p = sample_problem(random_grashof_fourbar(rng), 3, 5, rng)   # exact: 3 poses, 5 path points
    >>> solve = lambda q, s, t: synthesize(q, senses=s, parameters=t, rank_by="error")
    >>> first = refine_result(p, synthesize(p), candidates=2)
    >>> bool(alternate(p, solve, first, 3, 2).best.score <= first.best.score)
    True
    """
    key = ranking(problem)
    for _ in range(rounds if problem.n else 0):
        if not best.linkages or best.best.score < exact:
            break
        if any(l is best.best for l in best.refinement.converged) and good(best.best, problem):
            break
        start = crank_parameters(best.best)
        if start is None:
            break
        sense, t = start
        bar = np.inf
        declined = best.refinement.declined
        if declined is not None and declined[0] == sense and np.array_equal(declined[1], t):
            new, bar = declined[2], best.refinement.cost
            best.refinement = replace(best.refinement, declined=None)
        elif not best.best.refined:
            break
        else:
            try:
                new = resorted(solve(problem, (sense,), {sense: t}))
            except Exception:  # no solve at these parameters: keep what we have
                break
        if not new.linkages:
            break
        new = refine_result(problem, new, candidates, bar=bar)
        if key(new.best) >= key(best.best):
            break
        new.notes.append("solved again at the crank angles of the refined linkage, and refined")
        best = new
    return best


def partial_turns(problem: Problem, solve, result, exact: float = EXACT, together: bool = True):
    """Where no linkage meets the positions exactly yet: solve over part of a turn, refine every start.

    Eq. 19's chord length spreads the positions over the whole closed task
    curve, as if the crank made a full turn from the first position back to
    it; a linkage that meets them over part of a turn has parameters t_i in
    [0, span]. The re-parametrization reads those off the best linkage, but
    a best linkage far from the answer stays in its own basin. Solving at
    parameters over each fraction of a turn in ``budget.POSE.spans`` (both
    senses; open chord length and uniform steps; spans nearest to the best
    linkage's own crank travel first) gives other task curves and other
    candidates; every candidate and every orientation set's MSP start is
    refined (``budget.POSE.span_finalists`` finalists of
    ``budget.POSE.span_nfev`` evaluations), until a defect-free linkage meets
    the positions to ``exact``. The best result by :func:`ranking` is kept.

    The tries run in three waves: the two at the span nearest to the best
    linkage's crank travel one by one (on exact positions over part of a
    turn, 56 of the 82 searches that end exact end there), then the other
    eight together, their finalists' least squares in one stacked
    computation (:func:`run_stacked`): it evaluates every fit still running
    in one call a round, and with one or two fits left running per try it
    is the calls, not the arithmetic, that cost. A try's result is
    the same either way (but for round-off); after each try, in order, the
    search stops where the best linkage so far meets the positions
    (:func:`met`), so it returns what the tries one by one
    (``together=False``, tested against it) return.

    Parameters
    ----------
    problem : Problem
    solve : callable
        ``solve(problem, senses, parameters)``: the synthesis without refinement.
    result : SynthesisResult
        The refined result so far.
    exact : float
        The score below which a linkage meets the positions exactly.
    together : bool
        Run the tries after the first two together (False: one by one).

    Returns
    -------
    SynthesisResult
        The best of ``result`` and the refined solves.

    Examples
    --------
    Exact positions of a random crank-rocker over 0.9 of a turn, whose
    re-parametrized and refined solve stays at a score of 8e-4 (a local minimum):

    >>> from linkage_lab.mechanisms import random_grashof_fourbar, sample_problem
    >>> from linkage_lab.synthesis import synthesize
    >>> rng = np.random.default_rng(5)
    >>> p = sample_problem(random_grashof_fourbar(rng), 3, 5, rng, span=0.9)
    >>> best = synthesize(p, refine=True).best   # refine calls partial_turns here
    >>> bool(best.score < 1e-12 and best.defects.defect_free)
    True
    """
    key = ranking(problem)
    best = result
    spans = list(budget.POSE.spans)
    start = crank_parameters(result.best) if result.linkages else None
    if start is not None:  # nearest first to the travel of the best linkage's crank
        spans.sort(key=lambda s: abs(s - start[1][-1]))
    tries = [(span, rule, t) for span in spans for rule, t in
             (("chord length", open_chord_parameters(problem.z, span)),
              ("uniform steps", uniform_parameters(len(problem.z), span)))]
    for wave in (tries[:1], tries[1:2], tries[2:]) if together else [[each] for each in tries]:
        solved = []
        for span, rule, t in wave:
            try:
                new = resorted(solve(problem, ("ccw", "cw"), {"ccw": t, "cw": t}))
            except Exception:  # no solve at these parameters
                continue
            if new.linkages:
                solved.append((span, rule, _screened(problem, new, len(new.linkages), True,
                                                     budget.POSE.span_finalists)))
        run_stacked([fit for _, _, (kept, _, chosen) in solved if not kept.settled() for _, _, fit in chosen],
                    budget.POSE.span_nfev - budget.POSE.screen_nfev)
        for span, rule, (kept, count, chosen) in solved:
            if not kept.settled():
                _carried(kept, chosen)
            new = kept.close(count)
            if key(new.best) < key(best.best):
                new.notes.append(f"solved again at parameters t_i by {rule} over {span:g} of a turn, and refined")
                best = new
            if met(best.best, problem, best.frame.scale, exact):
                return best
    return best


def finish(problem: Problem, result):
    """Run the best linkage's least squares on to convergence (``budget.POSE.finish_nfev``, ftol 1e-15).

    The budgets of :func:`refine_result` stop a fit after a fixed number of
    evaluations; a best linkage stopped there may be a few steps from meeting
    exact positions exactly. Its fit (or a new one from it) continues; the
    result replaces it where it ranks better.

    Parameters
    ----------
    problem : Problem
    result : SynthesisResult
        The refined result (changed in place and returned).

    Returns
    -------
    SynthesisResult

    Examples
    --------
    >>> from linkage_lab.mechanisms import random_grashof_fourbar, sample_problem
    >>> from linkage_lab.synthesis import synthesize
    >>> rng = np.random.default_rng(2)
    >>> p = sample_problem(random_grashof_fourbar(rng), 3, 5, rng)   # exact: 3 poses, 5 path points
    >>> solve = lambda q, s, t: synthesize(q, senses=s, parameters=t, rank_by="error")
    >>> r = refine_result(p, synthesize(p), candidates=2)
    >>> before = r.best.score
    >>> bool(finish(p, r).best.score <= before)
    True
    """
    link = result.best
    if link.score < EXACT or link.fourbar.output.type != "RR":
        return result
    size = result.frame.scale
    fit = next((f for l, f in result.refinement.fits if l is link), None) or Fit.of(problem, link, size)
    if fit is None:
        return result
    fit.converged = False
    fit.run(budget.POSE.finish_nfev, ftol=1e-15)
    refined = fit.result()
    new = None if refined is None else as_linkage(result, link, *refined)
    key = ranking(problem)
    if new is not None and key(new) < key(link):
        result.linkages[0] = new
        add_dyads(result, new)
        result.refinement = replace(result.refinement, fits=result.refinement.fits + ((new, fit),))
        result.linkages = ranked(result.linkages, problem, result.frame, result.notes, result.rank_by)
    return result


def refit(problem: Problem, result, link, size: float):
    """The polish of one linkage (:func:`linkage_lab.refine.driver.polish`): its own fit, reweighted.

    A linkage refined by :func:`refine_result` continues from its least-squares
    fit (no new start, no second L2 solve), each reweighted round with at most
    ``budget.POSE.irls_nfev`` evaluations. An algebraic linkage is refined first
    where it has defects (the long refinement of the polish may still end at a
    defect-free one), or where ``budget.POSE.polish_algebraic`` (a defect-free
    one beat the refinements of refine_result already; on seeded and noisy
    problems its polish lost to it again).

    Parameters
    ----------
    problem : Problem
    result : SynthesisResult
        The result the linkage belongs to (its fits: ``result.refinement.fits``).
    link : Linkage
    size : float
        The positions' RMS radius.

    Returns
    -------
    tuple (FourBar, int, list of CircuitErrors) or None
        :meth:`~linkage_lab.refine.fit.Fit.result` of the reweighted fit, or None where nothing changed.

    Examples
    --------
    An algebraic best linkage with a (branch) defect is refined first, then reweighted:

    >>> from linkage_lab.mechanisms import random_grashof_fourbar, sample_problem
    >>> from linkage_lab.synthesis import synthesize
    >>> rng = np.random.default_rng(2)
    >>> p = sample_problem(random_grashof_fourbar(rng), 3, 5, rng)   # exact: 3 poses, 5 path points
    >>> solve = lambda q, s, t: synthesize(q, senses=s, parameters=t, rank_by="error")
    >>> plain = synthesize(p)
    >>> plain.best.defects.defect_free, round(plain.best.mean_path_error, 4)
    (False, 0.0469)
    >>> fourbar, circuit, errors = refit(p, plain, plain.best, plain.frame.scale)
    >>> round(errors[circuit].mean_path_error, 4)
    0.0213
    """
    fit = next((f for l, f in result.refinement.fits if l is link), None)
    if fit is None:
        if good(link, problem) and not budget.POSE.polish_algebraic:
            return None  # a defect-free algebraic best beat every refinement already
        fit = Fit.of(problem, link, size)
        if fit is None:
            return None
        fit.run(MAX_NFEV)
    x = fit.x
    fit.irls(budget.POSE.irls_rounds, budget.POSE.irls_nfev)
    if fit.x is x and link.refined:
        return None  # no reweighted round helped: the same linkage
    return fit.result()
