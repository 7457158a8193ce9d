"""The refinement's stages: refine a result's best starts, alternate with re-solves, polish.

:func:`refine_problem` runs them all: :func:`~linkage_lab.refine.reparametrize.reparametrize`,
:func:`refine_result`, then alternately solve at the refined best linkage's
crank angles and refine again while it improves, a fallback over every
candidate where no defect-free linkage was found, in pure path synthesis
solves at other parameters (:func:`other_parameters`), and last the
:func:`polish` towards the paper's mean distance.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..gmanifold import fit_manifold, manifold_rows
from ..parameters import open_chord_parameters, uniform_parameters
from ..problem import Problem
from ..quaternion import to_quaternion
from ..results import OrientationSet, score
from ..straight_line import placed_on_segment, straight_segment
from . import budget
from .budget import EXACT, MAX_NFEV, POLISH_COUNT, SIZE_LIMIT
from .fit import Fit, Start, fit_results, msp_starts, refine_linkage, run_stacked
from .model import Stack
from .ranking import add_dyads, as_linkage, diagonal, extent, good, ranked, ranking, resorted, settled
from .reparametrize import crank_parameters, reparametrize

__all__ = ["refine_result", "refine_problem", "other_parameters", "partial_turns", "finish", "polish",
           "said_against", "straight_line"]


def refine_result(problem: Problem, result, candidates: int = 4, all_sets: bool = False,
                  finalists: int | None = None, screen: int | None = None, msp: bool = True, bar: float = np.inf,
                  nfev: int | None = None):
    """Refine the best ``candidates`` linkages of a result, and the MSP starts; keep what ranks better.

    With poses, a start whose cost after screening is not below ``bar`` is not carried on, and the
    finalists get ``nfev`` evaluations in all, screening included (by default ``MAX_NFEV`` over every
    set, ``budget.POSE.nfev`` otherwise).

    A refined linkage replaces its start where it ranks better; one refined from
    an MSP start (:func:`msp_starts`, all orientation sets when MIC are given,
    the best linkage's otherwise) joins the list where it ranks better than the
    best. Refined linkages get new dyads, appended to ``result.dyads`` with the
    orientation set of their start; the linkages are ranked again.

    With poses, the starts are screened together and the finalists carried on
    together (:func:`lm_stack`), and the finalists' circuits, errors and
    defects computed in one stacked computation (:func:`fit_results`); in pure
    path synthesis each start is run in turn (the reference iteration,
    :func:`levenberg_marquardt`).
    """
    key = ranking(problem)

    # with no pose the least squares crawl along flat valleys, and a few evaluations say little of
    # where a start ends: every start is carried on (the alternation of refine_problem needs them)
    path = problem.m == 0
    if finalists is None:
        finalists = budget.PATH.finalists if path else budget.POSE.finalists
    if screen is None:
        screen = MAX_NFEV if path else budget.POSE.screen_nfev
    race = np.inf if path else budget.POSE.race
    size = result.frame.scale if result.frame is not None else 1.0
    span = diagonal(problem.z)
    out = list(result.linkages)
    starts = [(k, l) for k, l in enumerate(result.linkages) if l.fourbar.output.type == "RR"][:candidates]
    if result.linkages and problem.n and msp:
        every = all_sets or problem.mixed_constraints.count
        sets = range(len(result.orientation_sets)) if every else [result.best_set]
        # an MSP input link far larger than the positions and the best linkage fits them by a
        # near-straight coupler curve of an outsized linkage: no start for a sane one
        limit = SIZE_LIMIT * max(span, extent(result.best.fourbar))
        msps = [(None, s) for s in msp_starts(problem, result, sets, scored=path) if extent(s.fourbar) <= limit]
        if path and not all_sets:  # all of them in the fallback
            msps = msps[:budget.PATH.msp_starts]
        starts += msps
    # screen every start with a few evaluations, then carry the most promising on to convergence
    fits = []
    for k, link in starts:
        fit = Fit.of(problem, link, size)
        if fit is not None:
            fits.append((k, link, fit))
    if not path and not all_sets and not problem.mixed_constraints.count:
        # the MSP starts (no MIC to meet) that start nearest to the positions, by their residuals at the start
        msp_fits = [e for e in fits if e[0] is None]
        if len(msp_fits) > budget.POSE.msp_starts:
            stack = Stack([fit for _, _, fit in msp_fits])
            r = stack.residuals(np.arange(len(msp_fits)), np.array([fit.x for _, _, fit in msp_fits]))
            cost = np.where(np.isfinite(r).all(axis=1), (r * r).sum(axis=1), np.inf)
            keep = {id(msp_fits[j][2]) for j in np.argsort(cost, kind="stable")[:budget.POSE.msp_starts]}
            fits = [e for e in fits if e[0] is not None or id(e[2]) in keep]
    if screen < MAX_NFEV:
        if path:
            for _, _, fit in fits:
                fit.run(screen)
        else:
            run_stacked([fit for _, _, fit in fits], screen)
        fits.sort(key=lambda e: e[2].cost)
    else:  # no screening: in the order of the starts, each run when its turn comes
        screen = 0
    # refined linkages at a least-squares minimum (kept as objects, not by id: the id of a linkage dropped
    # meanwhile may be reused by a new one), and each refined linkage with its fit (the polish continues it)
    converged, kept = list(result.refinement.converged), list(result.refinement.fits)

    def finished() -> bool:
        top = min(out, key=key) if out else None
        return top is not None and settled(top, problem)  # met exactly, without defects: nothing left to gain

    def take(k, link, fit, refined, defects=None) -> None:
        """Keep a refined linkage where it ranks better than its start (or, from an MSP start, than all)."""
        if refined is None:
            return
        new = as_linkage(result, link, *refined, defects=defects)
        e = link.errors
        start_score = score(e, size) if e is not None else np.inf
        if new is None or (new.score > start_score and not (path and k is not None and key(new)[0] < key(link)[0])):
            return  # a refinement that fits worse than its start failed (unless it made a path linkage sane)
        if k is not None and key(new) < key(link):
            out[k] = new
        elif k is None and (not out or key(new) < min(key(l) for l in out)):
            out.append(new)
        else:
            return
        add_dyads(result, new)
        kept.append((new, fit))
        if fit.converged:
            converged.append(new)

    done: list[np.ndarray] = []
    chosen = []
    for k, link, fit in fits:
        if path and finished():
            break
        if len(done) >= finalists or fit.failed or (screen and fit.cost > race * fits[0][2].cost) \
                or (not path and fit.cost >= bar):
            break
        f = fit.model.full(fit.x)[:10]
        if any(np.abs(f - g).max() < 1e-6 * size for g in done):
            continue  # the same four-bar as one carried on already
        if not path:  # chosen now, carried on together below
            done.append(f)
            chosen.append((k, link, fit))
            continue
        fit.run(MAX_NFEV - screen)
        done.append(fit.model.full(fit.x)[:10])
        take(k, link, fit, fit.result())
    if chosen and not finished():
        # the fallback over every candidate and set (no defect-free linkage yet) gets the whole MAX_NFEV
        if nfev is None:
            nfev = MAX_NFEV if all_sets else budget.POSE.nfev
        run_stacked([fit for _, _, fit in chosen], nfev - screen)
        cost = min([fit.cost for _, _, fit in chosen if not fit.failed] + [result.refinement.cost])
        result.refinement = replace(result.refinement, cost=cost)
        for (k, link, fit), (refined, defects) in zip(chosen, fit_results([fit for _, _, fit in chosen], size)):
            if finished():
                break
            take(k, link, fit, refined, defects)
    result.linkages = ranked(out, problem, result.frame, result.notes, result.rank_by)
    result.refinement = replace(result.refinement, converged=tuple(converged), fits=tuple(kept))
    result.notes.append(f"refined {len(starts)} start(s) by nonlinear least squares "
                        "(input order, one circuit, MIC and MOC kept)")
    return result



def refine_problem(problem: Problem, solve, result, candidates: int | None = None, rounds: int | None = None,
                   exact: float = EXACT, reparametrize_rounds: int | None = None):
    """The whole refinement: :func:`reparametrize`, :func:`refine_result`, then alternate.

    After a refinement the best linkage's crank angles give new parameters t_i;
    the problem is solved again at them and the new candidates are refined, for
    at most ``rounds`` rounds while the best linkage improves (and has not met
    the positions to ``exact``, relative). ``candidates`` and ``rounds`` are 4
    and 3, or ``budget.PATH.candidates`` and ``budget.PATH.rounds`` in pure path synthesis.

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
    key = ranking(problem)
    if result.linkages and settled(resorted(result).best, problem, exact):
        return result  # the algebraic solve is exact already (five exact poses, say)
    unrefined = min(result.linkages, key=key) if result.linkages else None
    path = problem.m == 0
    if candidates is None:
        candidates = budget.PATH.candidates if path else budget.POSE.candidates
    if rounds is None:
        rounds = budget.PATH.rounds if path else budget.POSE.rounds
    rr = reparametrize_rounds
    if rr is None:
        rr = budget.PATH.reparametrize_rounds if path else budget.POSE.reparametrize_rounds
    def alternate(best, rounds: int):
        """Solve again at the best linkage's crank angles and refine, at most ``rounds`` times while it improves."""
        for _ in range(rounds if problem.n else 0):
            if not best.linkages or best.best.score < exact:
                break
            if any(l is best.best for l in best.refinement.converged) and (path or good(best.best, problem)):
                # a least-squares minimum: solved again at its crank angles, it is refined back to itself (with poses,
                # a defective one goes on: the solve may have defect-free candidates)
                break
            start = crank_parameters(best.best)
            if start is None:
                break
            sense, t = start
            bar = np.inf
            declined = best.refinement.declined if not path else None
            if declined is not None and declined[0] == sense and np.array_equal(declined[1], t):
                # solved at these t_i already by reparametrize (unrefined); its starts race the refined finalists
                # (seeded (2, 4) with a fixed pivot, noisy (5, 7): the declined solve gained only where one of its
                # starts was below their cost after screening)
                new, bar = declined[2], best.refinement.cost
                best.refinement = replace(best.refinement, declined=None)
            elif not path and not best.best.refined:
                # no refinement beat the algebraic best, which came from the re-parametrized solve: solving again
                # at its crank angles gained 2 small steps in 10 (seeded (3, 5), (5, 7) and noisy (5, 7) problems)
                break
            else:
                try:
                    new = resorted(solve(problem, (sense,), {sense: t}))
                except Exception:  # no solve at these parameters: keep what we have
                    break
            if not new.linkages:
                break
            new = refine_result(problem, new, budget.PATH.alt_candidates if path else candidates, msp=budget.PATH.alt_msp or not path, bar=bar)
            if key(new.best) >= key(best.best):
                break
            new.notes.append("solved again at the crank angles of the refined linkage, and refined")
            best = new
        return best

    best = alternate(refine_result(problem, reparametrize(problem, result, solve, rr), candidates), rounds)
    if best.linkages and (not good(best.best, problem) or (path and poor_path(best.best, problem))):
        # no defect-free linkage yet (or a poor one): start from every candidate and every orientation set's input link
        best = refine_result(problem, best, candidates=len(best.linkages), all_sets=True,
                             finalists=None if path else budget.POSE.fallback_finalists)
        if not path and best.linkages and best.best.refined and not good(best.best, problem):
            best = alternate(best, 1)  # a refined, defective linkage: the solve at its crank angles may have better
    if path and not (best.linkages and good(best.best, problem) and best.best.score <= budget.PATH.other_poor):
        best = other_parameters(problem, solve, best)
    if path and not (best.linkages and settled(best.best, problem, exact)):
        best = straight_line(problem, best)
    if not path and best.linkages and not settled(best.best, problem, exact):
        best = finish(problem, partial_turns(problem, solve, best, exact))
    return said_against(polish(problem, best), unrefined, problem)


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
    """
    if linkage.score > budget.PATH.poor:
        return True
    if linkage.defects is None or not linkage.defects.reversed_pairs:
        return False
    k = np.array(linkage.defects.reversed_pairs)
    met, z = linkage.errors.points, problem.z
    step, met_step = z[k + 1] - z[k], met[k + 1] - met[k]
    return bool(np.any((step * np.conj(met_step)).real <= np.abs(step) * np.abs(met_step) * np.sqrt(0.5)))


def said_against(result, unrefined, problem: Problem | None = None):
    """The refined result, its notes saying why where its best fits worse than the unrefined best.

    The refinement keeps a linkage only where it ranks better (defect-free first, then by error), so its best
    fits worse than the algebraic best only where that one has a defect the refined best lacks; the note names
    the defects.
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


def straight_line(problem: Problem, result):
    """Pure path synthesis of collinear points: refine Hoekens' straight-line linkage placed on their segment.

    Six collinear points give no MSP input link, so no linkage at all to start from, and with more points the
    algebra's candidates need not be the best starts either. Where the points are a straight-line task
    (:func:`linkage_lab.straight_line.straight_segment`) and revolute dyads are allowed, the four placements of
    :func:`linkage_lab.straight_line.placed_on_segment` are refined (``MAX_NFEV`` evaluations each, from their
    own crank angles); each refined linkage comes with an orientation set of its own (the coupler angles it
    meets the points at, no MSP or task curve) and joins the result, which is ranked again.
    """
    z = problem.z
    if problem.m or (problem.dyad_types and "RR" not in problem.dyad_types) or not straight_segment(z):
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


def partial_turns(problem: Problem, solve, result, exact: float = EXACT):
    """With poses, where no linkage meets the positions exactly yet: solve over part of a turn, refine every start.

    Eq. 19's chord length spreads the positions over the whole closed task
    curve, as if the crank made a full turn from the first position back to
    it; a linkage that meets them over part of a turn has parameters t_i in
    [0, span]. The re-parametrization reads those off the best linkage, but
    a best linkage far from the answer stays in its own basin. Solving at
    parameters over each fraction of a turn in ``budget.POSE.spans`` (both
    senses; open chord length and uniform steps, the rules of
    :func:`other_parameters`; spans nearest to the best linkage's own crank
    travel first) gives other task curves and other candidates; every
    candidate and every orientation set's MSP start is refined
    (``budget.POSE.span_finalists`` finalists of ``budget.POSE.span_nfev``
    evaluations), until a defect-free linkage meets the positions to
    ``exact``. The best result by :func:`ranking` is kept.

    Examples
    --------
    Exact positions of a random crank-rocker over 0.9 of a turn, whose
    re-parametrized and refined solve stays at a score of 8e-4 (a local minimum):

    >>> from linkage_lab.mechanisms import random_grashof_fourbar, sample_problem
    >>> from linkage_lab.synthesis import synthesize
    >>> rng = np.random.default_rng(5)
    >>> p = sample_problem(random_grashof_fourbar(rng), 3, 5, rng, span=0.9)
    >>> best = synthesize(p, refine=True).best   # refine_problem calls partial_turns here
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
    for span, rule, t in tries:
        try:
            new = resorted(solve(problem, ("ccw", "cw"), {"ccw": t, "cw": t}))
        except Exception:  # no solve at these parameters
            continue
        if not new.linkages:
            continue
        new = refine_result(problem, new, candidates=len(new.linkages), all_sets=True,
                            finalists=budget.POSE.span_finalists, nfev=budget.POSE.span_nfev)
        if key(new.best) < key(best.best):
            new.notes.append(f"solved again at parameters t_i by {rule} over {span:g} of a turn, and refined")
            best = new
        if settled(best.best, problem, exact):
            break
    return best


def finish(problem: Problem, result):
    """Run the best linkage's least squares on to convergence (``budget.POSE.finish_nfev``, ftol 1e-15).

    The budgets of :func:`refine_result` stop a fit after a fixed number of
    evaluations; a best linkage stopped there may be a few steps from meeting
    exact positions exactly. Its fit (or a new one from it) continues; the
    result replaces it where it ranks better.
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


def other_parameters(problem: Problem, solve, result):
    """Pure path synthesis with no good linkage (or a poor one, or none): solve at other parameters, refine the best.

    Chord length (Eq. 19's t_i here) can be far from the crank's own
    parameters; uniform steps and chord length scaled so that the points span
    each fraction of a turn in ``budget.PATH.spans`` give other task curves (both
    senses), and the ``budget.PATH.other_solves`` solves whose best linkage ranks best by
    :func:`ranking` are refined. The best result is kept.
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


def polish(problem: Problem, result, count: int | None = None):
    """Refit the best ``count`` RR-RR linkages to the paper's mean distance (IRLS), where not exact.

    With poses, a linkage refined by :func:`refine_result` continues from its own
    least-squares fit (no new start, no second L2 solve), each reweighted round
    with at most ``budget.POSE.irls_nfev`` evaluations. An algebraic best linkage is
    refined first where it has defects (the long refinement of the polish may
    still end at a defect-free one), or where ``budget.POSE.polish_algebraic`` (a defect-free
    one beat the refinements of refine_result already; on seeded and noisy
    problems its polish lost to it again).
    """
    key = ranking(problem)

    size = result.frame.scale
    fits = result.refinement.fits
    for k, link in enumerate(result.linkages[:POLISH_COUNT if count is None else count]):
        if link.score < 1e-9 or link.fourbar.output.type != "RR":
            continue
        if problem.m == 0:
            refined = refine_linkage(problem, link, size, irls_rounds=budget.PATH.irls_rounds)
        else:
            fit = next((f for l, f in fits if l is link), None)
            if fit is None:
                if good(link, problem) and not budget.POSE.polish_algebraic:
                    continue  # a defect-free algebraic best beat every refinement already
                fit = Fit.of(problem, link, size)
                if fit is None:
                    continue
                fit.run(MAX_NFEV)
            x = fit.x
            fit.irls(budget.POSE.irls_rounds, budget.POSE.irls_nfev)
            if fit.x is x and link.refined:
                continue  # no reweighted round helped: the same linkage
            refined = fit.result()
        if refined is None:
            continue
        new = as_linkage(result, link, *refined)
        if new is not None and key(new) < key(link):
            result.linkages[k] = new
            add_dyads(result, new)
    result.linkages = ranked(result.linkages, problem, result.frame, result.notes, result.rank_by)
    return result
