"""The refinement's weights, thresholds and budgets, each with why it has its value.

A budget says how much least-squares work the refinement spends on a problem:
how many starts, how many evaluations each, when it stops. Problems with poses
(:data:`POSE`) and pure path synthesis (:data:`PATH`) get budgets of their own,
because their least squares behave differently: poses hold the coupler, so a
few evaluations tell which start ends best; with no pose the least squares
crawl along flat valleys, and every start is carried on. The figures each
budget was checked on are in ``benchmarks/README.md``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["TWO_PI", "Penalty", "PENALTY", "EXACT", "SIZE_LIMIT", "SANE_SIZE", "MAX_NFEV", "POLISH_COUNT",
           "PoseBudget", "PathBudget", "POSE", "PATH"]

TWO_PI = 2 * np.pi


@dataclass(frozen=True)
class Penalty:
    """Weights of the residual rows against the path rows (path error / RMS radius, dimensionless).

    Attributes
    ----------
    angle : float
        A pose's angle error in radians counts as much as a path error of one
        RMS radius: the weighting of the ranking score (:func:`linkage_lab.results.score`).
    assembly : float
        |G| / sqrt(E² + F²) above 1 (no assembly), and travel over one turn.
        Large against the path rows, so that the minimum assembles everywhere,
        small enough that the Jacobian stays well scaled.
    order : float
        A step δ_k < 0 (positions out of input order): larger than ``assembly``
        because an order defect makes the linkage useless, not just worse.
    """

    angle: float = 1.0
    assembly: float = 10.0
    order: float = 30.0


PENALTY = Penalty()

#: A score below this meets the positions exactly: a thousand times the round-off of a unit-size problem.
EXACT = 1e-12
#: A refined linkage may grow to this many times max(its start, the positions' extent): beyond it the
#: least squares found a near-straight stretch of a far larger linkage's coupler curve, not a design.
SIZE_LIMIT = 3.0
#: Pure path synthesis: the largest extent (a link, or the coupler point's offset from a moving pivot)
#: a *sane* linkage may have, in diagonals of the points' bounding box. The sampled mechanisms of
#: ``random_problems`` span 0.5-4.5 diagonals and the refined linkages of the paper's examples 0.8-3.8,
#: so 10 leaves room for any design that fits the sheet and excludes the outsized fits of flat valleys.
SANE_SIZE = 10.0
#: Evaluations of one least-squares refinement run to convergence: a Gauss-Newton-like iteration on
#: 10-30 unknowns converges in far fewer where it converges at all.
MAX_NFEV = 60
#: Best linkages refitted to the paper's mean distance: the polish is for the answer, not the runners-up.
POLISH_COUNT = 1


@dataclass(frozen=True)
class PoseBudget:
    """The refinement's budget with poses (m > 0), used by :mod:`linkage_lab.refine.pose`.

    Poses fix the moving frame, so a few evaluations tell which start ends
    best: every start is screened, few are carried on. What these values
    cost and gain on the paper's examples and seeded problems is in
    ``benchmarks/README.md``.

    Attributes
    ----------
    candidates : int
        Best algebraic candidates refined, besides the MSP starts: with poses
        the algebraic ranking is good, so the minimum lies near the best two.
    msp_starts : int
        MSP starts refined when no MIC is given: they all start on the same
        motion, so the one nearest to the positions stands for the others.
    screen_nfev : int
        Evaluations every start gets before the finalists are chosen: a few
        damped Gauss-Newton steps, enough for the cost of a start in a good
        basin to fall by orders of magnitude where the others stall.
    finalists : int
        Starts carried on to convergence after screening: the screened order
        is reliable with poses, so the first holds the minimum.
    fallback_finalists : int
        The same in the fallback over every candidate and orientation set: it
        runs because the first finalist failed, so it spreads over more basins.
    race : float
        A start whose cost after screening exceeds the best's this many times
        is in a worse basin: within ``nfev`` it cannot catch up.
    nfev : int
        Evaluations of one refinement, screening included: a start near a
        minimum converges (quadratically) well within it, and one that has not
        is crawling along a valley, where more steps do not change its rank.
    ftol : float
        Relative decrease of the cost at which the least squares stop: the
        score is read to a few digits, so a tighter test only spends
        evaluations at the minimum (:func:`~linkage_lab.refine.pose.finish`
        tightens it for the answer).
    irls_rounds, irls_nfev, irls_ftol : int, int, float
        Reweighted rounds of the polish, evaluations and ftol of each: each
        round only approximates the mean distance, so a loose ftol suffices.
    reparametrize_rounds : int
        Re-solves at the crank angles before the first refinement: one, since
        the refinement itself moves the input angles to where they belong.
    rounds : int
        Rounds of the alternation (solve at the refined crank angles, refine):
        each starts from parameters the last refinement corrected, and it stops
        as soon as one does not improve, so the bound only caps a slow descent.
    polish_algebraic : bool
        Whether a defect-free algebraic best linkage is polished: it beat every
        refinement already, so the polish would refine a settled answer.
    spans : tuple of float
        Where the positions are not met yet (:func:`~linkage_lab.refine.pose.met`):
        the fractions of a turn over which the problem is solved again at open
        chord-length and at uniform parameters
        (:func:`~linkage_lab.refine.pose.partial_turns`). Half a turn to nearly
        a whole one, in tenths: the crank of a task met over part of a turn
        travels that far, and a tenth of a turn is about the error of chord
        length that the least squares recover from.
    span_finalists, span_nfev : int, int
        Starts of each such solve carried on after screening, and their
        evaluations: after a solve at other parameters the start that ends
        exact is often not first after screening, and it needs 50-200
        evaluations to converge, so several run long.
    finish_nfev : int
        Evaluations of the best linkage's least squares run on to convergence
        (ftol 1e-15) at the end: a best linkage stopped by ``nfev`` may sit a
        few steps from an exact fit, which is no answer to a designer who gave
        exact positions; a converging fit needs far fewer.
    """

    candidates: int = 2
    msp_starts: int = 1
    screen_nfev: int = 8
    finalists: int = 1
    fallback_finalists: int = 4
    race: float = 10.0
    nfev: int = 30
    ftol: float = 1e-10
    irls_rounds: int = 12
    irls_nfev: int = 30
    irls_ftol: float = 1e-5
    reparametrize_rounds: int = 1
    rounds: int = 3
    polish_algebraic: bool = False
    spans: tuple = (0.5, 0.6, 0.7, 0.8, 0.9)
    span_finalists: int = 4
    span_nfev: int = 200
    finish_nfev: int = 500


@dataclass(frozen=True)
class PathBudget:
    """The refinement's budget in pure path synthesis (m = 0), used by :mod:`linkage_lab.refine.path`.

    With no pose the least squares crawl along flat valleys and a few
    evaluations say little of where a start ends, so every start runs to
    convergence (``MAX_NFEV``, ftol 1e-13) in turn. What these values cost
    and gain is in ``benchmarks/README.md`` (pure path rows).

    Attributes
    ----------
    candidates : int
        Best algebraic candidates refined first: one more than with poses,
        since with no pose the algebraic ranking is a weaker guide.
    msp_starts : int
        MSP starts refined first (of 3-6): the orientation sets' own input
        links meet the points' task curve by construction, and the first two
        cover the motions the others repeat.
    finalists : int
        Starts carried on: all of them (a bound no problem's starts reach).
    reparametrize_rounds : int
        Re-solves at the crank angles before the first refinement: chord length
        is far from the crank's parameters on a path alone, so more than with poses.
    rounds : int
        Rounds of the alternation; ``alt_candidates`` refined in each, without
        MSP starts unless ``alt_msp``: each round refines every start in full,
        and the fallbacks (``poor``, ``other_poor``) search wider where it fails.
    irls_rounds : int
        Reweighted rounds of the polish: each one's least squares run to
        convergence along the valley, so a few turn the fit to the mean distance.
    poor : float
        A best score above this is poor (about 3 % of the points' diagonal, a
        miss seen on a drawing): every candidate and orientation set is refined too.
    other_poor : float
        Above this (about 13 % of the diagonal, or with no good linkage) the
        fit is in a wrong basin of these parameters: the problem is solved
        again at other parameters t_i as well.
    other_solves : int
        Solves at other parameters that are refined: the best two by their
        algebraic best linkage, since each costs a full refinement.
    spans : tuple of float
        Fractions of a turn the crank may travel over the points in those other
        parameters: an open path is met over part of the crank's turn.
    """

    candidates: int = 3
    msp_starts: int = 2
    finalists: int = 64
    reparametrize_rounds: int = 4
    rounds: int = 1
    alt_candidates: int = 2
    alt_msp: bool = False
    irls_rounds: int = 4
    poor: float = 1e-2
    other_poor: float = 0.05
    other_solves: int = 2
    spans: tuple = (0.6, 0.75, 0.9)


POSE = PoseBudget()
PATH = PathBudget()
