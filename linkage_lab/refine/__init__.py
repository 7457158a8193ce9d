"""Accuracy beyond the paper: re-parametrization and nonlinear least-squares refinement.

The paper's method gives each position a parameter t_i by a rule (chord length
here) and fits the task curve at those t_i (Eq. 19). For a four-bar that meets
the positions exactly, t_i is the input crank's angle at position i as a
fraction of a turn, φ_i = φ_1 + ω t_i; chord length can be far from it (up to
0.08 of a turn on Example 1), and that is most of the method's error. Two
steps close the gap:

1. **Re-parametrization** (:func:`crank_parameters`, :func:`reparametrize`):
   read t_i off the best linkage's crank angles at the configurations nearest
   to the positions (continued along the sense that turns through them in
   order, :func:`linkage_lab.parameters.turning_angles`), fit the task curve at
   those t_i and solve again; repeat while the best linkage improves; keep the
   best solve.
2. **Refinement** (:func:`refine_linkage`): least squares (Levenberg-Marquardt)
   over the four-bar's parameters against every constraint, from the best
   algebraic candidates and from each orientation set's own MSP input link
   paired with its dyads (:func:`msp_starts`). The unknowns are the pivots,
   both link lengths and one input angle φ_i per position, φ_i = φ_1 ±
   (δ_2 + ... + δ_i), on one assembly sign (one circuit of a crank). The
   residuals are the coupler point minus each position and the wrapped angle
   difference at each pose (path residuals relative to the positions' RMS
   radius, angles in radians: the weighting of the ranking score), and
   penalties on a step δ_k < 0 (out of input order), on more than one turn,
   and wherever the linkage cannot be assembled at or between the φ_i (which
   keeps the motion off the input's dead centres). MIC stay exact: a given
   fixed pivot, crank (length and direction at position 1) or coupler (the
   input moving pivot in the moving frame, -1/z1) is not an unknown. MOC stay
   exact: a pivot on a line moves only along it, a pivot at a point stays.
   The Jacobian is analytic (:meth:`model.Residuals.jacobian`): the coupler angle
   ζ solves E cos ζ + F sin ζ = G (the closure equation of
   :mod:`linkage_lab.fourbar`), so dζ follows by implicit differentiation.
   Where the positions carry poses, every start first gets a few evaluations
   and only the most promising (by cost, duplicates dropped) are carried on
   to convergence (:func:`pose.refine_result`); in pure path synthesis the least
   squares crawl along flat valleys and every start is carried on. The least
   squares are this module's own :func:`levenberg_marquardt`, reproducible
   bit for bit (scipy's MINPACK was not, see there). With poses the starts
   are screened together, one stacked residual and Jacobian evaluation for
   all of them per iteration (:class:`stack.Stack`, :func:`lm_stack`), within a
   budget of their own (:data:`budget.POSE`: a few starts, one finalist, a looser
   ``ftol``); pure path synthesis keeps its own budget and runs its starts one by
   one, but for the fallback over every start, which runs them stacked
   (:func:`path.refine_result` with ``stacked``, the normal equations formed
   without J: ``Stack(fits, structured=True)``).
3. **Alternation and polish** (:func:`refine_problem`, :func:`polish`): the
   refined best linkage's crank angles give new t_i, the problem is solved and
   refined again while it improves (not from a converged least-squares
   minimum, which it would only find again); last, the best linkage is
   refitted by iteratively reweighted least squares towards the paper's
   *mean* distance. With poses, a solve of the re-parametrization that did
   not improve is refined there instead of solved again, an algebraic best
   linkage from the re-parametrized solve ends the alternation, and the
   polish continues the refined linkage's own fit (a defect-free algebraic
   best linkage beat every refinement already and is not polished). With
   poses, where no linkage meets the positions exactly by then, the problem
   is solved again over part of a turn and every start refined
   (:func:`pose.partial_turns`), and the best linkage's least squares run
   on to convergence (:func:`pose.finish`): on exact positions over
   0.5-0.95 of a turn this raised the share refined to exact from 11 and 25
   of 40 ((3, 5), (5, 7)) to 36 and 38 (``tests/test_refine_exact.py``), and
   on noisy (5, 7) problems lowered the median score by a fifth, at about
   13 times the CPU time there (about 1.45 s a problem instead of 0.11 s).
   Positions written to a few decimals (typed, measured or tabled, like the
   paper's examples) are met exactly by no linkage: there the search runs
   only where the best linkage misses them by more than their rounding
   (:func:`pose.met`, :func:`pose.precision`), and stops where one does not.
4. **Pure path synthesis** (0 poses) has nothing to hold the coupler: least
   squares may fit the points by a near-straight stretch of the coupler curve
   of an outsized linkage. Its ranking (:func:`ranking`) puts *sane* linkages
   first, met in input order and at most ``SANE_SIZE`` diagonals of the
   points' bounding box large; where no sane defect-free linkage is found (or
   only a poor one, or none at all), every candidate and every orientation
   set's MSP start is refined (score above ``budget.PATH.poor``) and the problem is
   solved again (score above ``budget.PATH.other_poor``) at other parameters t_i
   (:func:`path.other_parameters`: uniform steps and chord length over part of a
   turn, instead of Eq. 19's chord length over the closed curve). Its budget
   (:data:`budget.PATH`) keeps a (0, 12) problem under 0.2 s.

The refined linkage is scored and checked for defects by the same code as the
algebraic ones (:func:`linkage_lab.metrics.circuit_errors`,
:func:`linkage_lab.defects.linkage_defects`) and replaces its start only where
it ranks better.

Modules: :mod:`.budget` (weights, thresholds, budgets), :mod:`.model` (unknowns,
residuals, Jacobians), :mod:`.fit` (one refinement, its starts), :mod:`.stack`
(many fits at once), :mod:`.ranking`, :mod:`.reparametrize`, the two strategies
:mod:`.pose` (positions with poses) and :mod:`.path` (pure path synthesis),
each its stages and budget, and :mod:`.driver` (dispatches once
to the strategy, then polishes). The Levenberg-Marquardt iteration is
:mod:`linkage_lab.least_squares`, a floor below (the pure-path MSP uses it too).
The synthesis is passed in as a callable (``solve``): this package does not
import :mod:`linkage_lab.synthesis`.
"""


from . import budget, path, pose
from .budget import EXACT, MAX_NFEV, SANE_SIZE, SIZE_LIMIT, TWO_PI
from .driver import polish, refine_problem, said_against
from .fit import Fit, Start, msp_starts, refine_linkage
from ..least_squares import levenberg_marquardt, lm_stack
from .model import Model, Residuals
from .ranking import Kept, diagonal, extent, ranked, ranking, sane
from .reparametrize import crank_parameters, reparametrize
from .stack import Stack, fit_results, run_stacked

__all__ = ["refine_problem", "polish", "said_against", "pose", "path", "refine_linkage", "reparametrize",
           "crank_parameters", "msp_starts", "levenberg_marquardt", "lm_stack", "ranking", "ranked", "diagonal",
           "extent", "sane", "Kept", "Fit", "Start", "Model", "Residuals", "Stack", "fit_results", "run_stacked",
           "budget", "EXACT", "MAX_NFEV", "SANE_SIZE", "SIZE_LIMIT", "TWO_PI"]
