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
    """The refinement's budget with poses (m > 0).

    Poses fix the moving frame, so a few evaluations tell which start ends
    best: every start is screened, one finalist is carried on. Together these
    values keep Example 1 and noisy (5, 7) problems at about 100 times the
    speed of generic least squares from random starts, at a lower score.

    Attributes
    ----------
    candidates : int
        Best algebraic candidates refined, besides the MSP starts: the
        algebraic ranking is good with poses, so the best two hold the minimum.
    msp_starts : int
        MSP starts refined when no MIC is given: those nearest to the positions
        at their start (the others start on the same motion, farther away).
    screen_nfev : int
        Evaluations every start gets before the finalists are chosen: enough
        for a damped Gauss-Newton step to show where a start is heading.
    finalists : int
        Starts carried on to convergence after screening.
    fallback_finalists : int
        The same in the fallback over every candidate and orientation set,
        which runs when no defect-free linkage was found and needs more tries.
    race : float
        A start whose cost after screening exceeds the best's this many times
        cannot catch up within the budget and is dropped.
    nfev : int
        Evaluations of one refinement, screening included: converging starts
        converge within it; the rest crawl and would not improve the ranking.
    ftol : float
        Relative decrease of the cost at which the least squares stop: the
        score is read to a few digits, so tighter spends evaluations at the minimum.
    irls_rounds, irls_nfev, irls_ftol : int, int, float
        Reweighted rounds of the polish, evaluations and ftol of each: each
        round only approximates the mean distance, so a loose ftol suffices.
    reparametrize_rounds : int
        Re-solves at the crank angles before the first refinement: one, since
        the refinement itself moves the input angles to where they belong.
    rounds : int
        Rounds of the alternation (solve at the refined crank angles, refine).
    polish_algebraic : bool
        Whether a defect-free algebraic best linkage is polished: it beat every
        refinement already, so the polish would refine a settled answer.
    spans : tuple of float
        Where the positions are not met exactly yet: the fractions of a turn
        over which the problem is solved again at open chord-length and at
        uniform parameters (:func:`~linkage_lab.refine.pose.partial_turns`). Half a turn to
        nearly a whole one, in tenths: the crank of a task met over part of a
        turn travels that far, and a tenth of a turn is about the error of
        chord length that the least squares recover from.
    span_finalists, span_nfev : int, int
        Starts of each such solve carried on after screening, and their
        evaluations. Screening says little here: on exact (3, 5) problems the
        starts that end exact ranked 5th-19th of 30 after ``screen_nfev``, and
        they take 50-200 evaluations to converge. On 80 such problems (two
        seeds of 40) 4 finalists of 200 evaluations met 72, 8 met 73, and
        100 finalists of 60 evaluations met 24 of 40 (chord length alone).
    finish_nfev : int
        Evaluations of the best linkage's least squares run on to convergence
        (ftol 1e-15) at the end: a refined best linkage stopped by the budget
        may sit a few steps from an exact fit (path 1e-6, angle 1e-5), which
        is no answer to a designer who gave exact positions.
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
    """The refinement's budget in pure path synthesis (m = 0).

    With no pose the least squares crawl along flat valleys and a few
    evaluations say little of where a start ends, so every start runs to
    convergence (``MAX_NFEV``, ftol 1e-13) in turn. These values keep a
    (0, 12) problem at about 0.15 s and its error near 5e-5 diagonals.

    Attributes
    ----------
    candidates : int
        Best algebraic candidates refined first.
    msp_starts : int
        MSP starts refined first (of 3-6): the orientation sets' own input
        links, which meet the points' task curve by construction.
    finalists : int
        Starts carried on: all of them (no screening).
    reparametrize_rounds : int
        Re-solves at the crank angles before the first refinement: chord length
        is far from the crank's parameters on a path alone, so more than with poses.
    rounds : int
        Rounds of the alternation; ``alt_candidates`` refined in each, without
        MSP starts unless ``alt_msp``.
    irls_rounds : int
        Reweighted rounds of the polish.
    poor : float
        A best score above this is poor: every candidate and orientation set
        is refined too (about 2.7 error/diagonal per unit of score).
    other_poor : float
        Above this (or with no good linkage) the problem is solved again at
        other parameters t_i as well.
    other_solves : int
        Solves at other parameters that are refined.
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
