"""One least-squares refinement of a linkage (:class:`Fit`), and its starts.

A :class:`Fit` holds the model of one start (:mod:`linkage_lab.refine.model`)
and runs Levenberg-Marquardt in stages, so that many starts can be screened
with a few evaluations each and only the best carried on (many at once:
:mod:`linkage_lab.refine.stack`). :func:`msp_starts`
are the starts that meet the MIC exactly: each orientation set's own MSP input
link paired with its dyads.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..dyads import Dyad, q_from_dyad
from ..fourbar import FourBar, trace_circuits
from ..metrics import circuit_errors_many
from ..parameters import crank_angles, turning_angles
from ..problem import Problem
from ..results import score
from . import budget
from ..least_squares import levenberg_marquardt
from .model import Model, Residuals, unit_q
from .ranking import diagonal, extent

__all__ = ["Fit", "Start", "refine_linkage", "msp_starts", "refine_starts",
           "fits_of"]


def refine_starts(problem: Problem, result, candidates: int, msp: bool, all_sets: bool, scored: bool,
                  msp_count: int | None = None) -> list:
    """The starts of a refinement, ``(k, linkage)``: the best ``candidates`` RR-RR linkages (``k`` their index),
    then (``msp``) the MSP starts (``k`` None, :func:`msp_starts`), at most ``msp_count`` of them.

    The MSP starts are every orientation set's where ``all_sets`` or MIC are given, the best linkage's set's
    otherwise; an MSP input link far larger than the positions and the best linkage fits them by a
    near-straight coupler curve of an outsized linkage (more than ``SIZE_LIMIT`` times): no start for a sane one.

    Parameters
    ----------
    problem : Problem
    result : SynthesisResult
        The ranked linkages and orientation sets to start from.
    candidates : int
        Best RR-RR linkages taken.
    msp : bool
        Whether MSP starts are added.
    all_sets : bool
        MSP starts of every orientation set (else of the best linkage's set).
    scored : bool
        Whether the MSP starts' circuits are traced and scored (:func:`msp_starts`).
    msp_count : int, optional
        At most this many MSP starts.

    Returns
    -------
    list of (int or None, Linkage or Start)

    Examples
    --------
    Twelve exact points: the three best candidates, then two MSP starts:

    >>> from linkage_lab.mechanisms import random_problems
    >>> from linkage_lab.synthesis import synthesize
    >>> _, p = next(iter(random_problems(0, 12, 1, np.random.default_rng(3))))
    >>> result = synthesize(p)
    >>> [k for k, _ in refine_starts(p, result, 3, True, False, scored=True, msp_count=2)]
    [0, 1, 2, None, None]
    """
    starts = [(k, l) for k, l in enumerate(result.linkages) if l.fourbar.output.type == "RR"][:candidates]
    if result.linkages and problem.n and msp:
        every = all_sets or problem.mixed_constraints.count
        sets = range(len(result.orientation_sets)) if every else [result.best_set]
        limit = budget.SIZE_LIMIT * max(diagonal(problem.z), extent(result.best.fourbar))
        msps = [(None, s) for s in msp_starts(problem, result, sets, scored=scored) if extent(s.fourbar) <= limit]
        starts += msps if msp_count is None else msps[:msp_count]
    return starts


def fits_of(problem: Problem, starts, size: float) -> list:
    """``(k, linkage, Fit)`` of each start that can be refined (an RR output).

    Parameters
    ----------
    problem : Problem
    starts : list of (int or None, Linkage or Start)
        Of :func:`refine_starts`.
    size : float
        The positions' RMS radius.

    Returns
    -------
    list of (int or None, Linkage or Start, Fit)

    Examples
    --------
    >>> from linkage_lab.mechanisms import random_problems
    >>> from linkage_lab.synthesis import synthesize
    >>> _, p = next(iter(random_problems(0, 12, 1, np.random.default_rng(3))))
    >>> result = synthesize(p)
    >>> fits = fits_of(p, refine_starts(p, result, 3, True, False, scored=True, msp_count=2), result.frame.scale)
    >>> len(fits), type(fits[0][2]).__name__
    (5, 'Fit')
    """
    fits = []
    for k, link in starts:
        fit = Fit.of(problem, link, size)
        if fit is not None:
            fits.append((k, link, fit))
    return fits


def _mic_input(problem: Problem, fourbar: FourBar) -> bool:
    """Whether the MIC belong to the output dyad rather than the input (nearer to what they fix)."""
    mic = problem.mixed_constraints
    i, o = fourbar.input, fourbar.output
    if mic.z2 is not None:
        return abs(o.fixed_pivot + mic.z2) < abs(i.fixed_pivot + mic.z2)
    if mic.z1 is not None:
        return abs(o.moving_pivot + 1 / mic.z1) < abs(i.moving_pivot + 1 / mic.z1)
    if mic.z3 is not None:
        return abs(o.length - abs(mic.z3)) < abs(i.length - abs(mic.z3))
    return False


def _start(problem: Problem, linkage):
    """The four-bar to refine, input angles and assembly sign at the positions.

    The input is the dyad the MIC belong to; with no MIC, the dyad whose angle
    turns one way through the positions (the crank), the given input if both
    do. Its angles are continued along that sense (:func:`turning_angles`);
    an input that does not turn one way keeps ``np.unwrap``'s angles, and the
    model starts its backward steps at zero.
    """
    fb = linkage.fourbar
    if fb.output.type != "RR":
        return None
    if isinstance(linkage, Start) and linkage.phi is not None:
        return fb, np.asarray(linkage.phi, dtype=float), linkage.sign
    circuit = fb.circuits()[linkage.circuit]
    phi, signs = circuit.parameters(linkage.errors.parameters)
    turned = turning_angles(phi)

    def output_angles():
        conf = fb.pivots(phi, signs)
        return conf, np.angle(conf["moving"][1] - fb.output.fixed_pivot)

    if problem.mixed_constraints.count:
        swap = _mic_input(problem, fb)
    else:  # the output's angles only where the input does not turn one way
        swap = turned is None and turning_angles(output_angles()[1]) is not None
    if not swap:
        return fb, (np.unwrap(phi) if turned is None else turned[1]), int(np.sign(np.sum(signs)) or 1)
    conf, psi = output_angles()
    turned = turning_angles(psi)
    psi = np.unwrap(psi) if turned is None else turned[1]
    # drive by the other dyad: its angles, and the assembly sign that gives the same configurations
    swapped = FourBar(fb.output, fb.input)
    miss = [np.abs(swapped.coupler_pose(psi, s)[0] - conf["point"]) for s in (1, -1)]
    sign = 1 if np.sum(miss[0] < miss[1]) >= len(psi) / 2 else -1
    return swapped, psi, sign


def refine_linkage(problem: Problem, linkage, size: float, max_nfev: int = 60, irls_rounds: int = 0):
    """Least-squares refinement of one RR-RR linkage (see the module text).

    Parameters
    ----------
    problem : Problem
    linkage : Linkage
        The start: its four-bar, circuit and the configurations nearest to the positions.
    size : float
        The positions' RMS radius (path residuals are relative to it).
    max_nfev : int
        Evaluations allowed to the least squares.
    irls_rounds : int
        Rounds of iteratively reweighted least squares after the first solve,
        which turn the fit from the squared distances towards the paper's mean
        distance (weights 1/sqrt(distance)).

    Returns
    -------
    tuple (FourBar, int, list of CircuitErrors) or None
        The refined four-bar, the circuit it meets the positions on and its errors
        on every circuit; None for a prismatic output or a refinement that failed.

    Examples
    --------
    Eight exact positions (three poses) of Example 1's mechanism, from a disturbed start:

    >>> from types import SimpleNamespace
    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> from linkage_lab.metrics import circuit_errors
    >>> from linkage_lab.problem import Position
    >>> fb = example1_mechanism()
    >>> point, zeta = fb.coupler_pose(np.linspace(0.2, 2.6, 8), 1)
    >>> p = Problem(tuple(Position(z.real, z.imag, a if k % 3 == 0 else None)
    ...                   for k, (z, a) in enumerate(zip(point, zeta))))
    >>> d = fb.output
    >>> start = FourBar(fb.input, replace(d, fixed_pivot=d.fixed_pivot + 0.05, length=d.length * 1.02))
    >>> c = start.circuits()[0]
    >>> link = SimpleNamespace(fourbar=start, circuit=0, errors=circuit_errors(c, p.z, p.angles))
    >>> new, circuit, errs = refine_linkage(p, link, 1.0)
    >>> bool(errs[circuit].mean_path_error < 1e-8 and errs[circuit].max_angle_error < 1e-8)
    True
    """
    fit = Fit.of(problem, linkage, size)
    if fit is None:
        return None
    fit.run(max_nfev)
    fit.irls(irls_rounds, max_nfev // 2)
    return fit.result()


class Fit:
    """One least-squares refinement (:func:`refine_linkage`), run in stages.

    :meth:`run` continues Levenberg-Marquardt from the current unknowns, so that
    many starts can be screened with a few evaluations each and only the best
    carried on to convergence (:func:`refine_result`).

    Parameters
    ----------
    problem : Problem
    model : Model
        The unknowns of the start.
    res : Residuals
        Its residuals.
    size : float
        The positions' RMS radius.

    Attributes
    ----------
    x : ndarray
        The current unknowns.
    cost : float
        Half the sum of squared residuals at ``x`` (inf before the first :meth:`run`).
    converged, failed : bool
        Whether a tolerance stopped the last run; whether a run failed (non-finite residuals).

    Examples
    --------
    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> from linkage_lab.problem import Position
    >>> fb = example1_mechanism()
    >>> phi = np.linspace(0.2, 2.6, 8)
    >>> p = Problem(tuple(Position(z.real, z.imag) for z in fb.coupler_pose(phi, 1)[0]))
    >>> fit = Fit.of(p, Start(fb, 0, None, 0, phi + 0.02, 1), 1.0)
    >>> fit.run(60).converged, bool(fit.distances(fit.x).max() < 1e-12)
    (True, True)
    """

    def __init__(self, problem: Problem, model: Model, res: Residuals, size: float):
        self.problem, self.model, self.res, self.size = problem, model, res, size
        self.x = model.x0
        self.cost = np.inf  # half the sum of squared residuals at x
        self.converged = False
        self.failed = False

    @classmethod
    def of(cls, problem: Problem, linkage, size: float) -> "Fit | None":
        """The fit of a start: its four-bar driven by the dyad the MIC belong to (or the crank), its angles.

        Parameters
        ----------
        problem : Problem
        linkage : Linkage or Start
            The start (with its circuit and errors, or a :class:`Start` with its input angles).
        size : float
            The positions' RMS radius.

        Returns
        -------
        Fit or None
            None for a prismatic output (not refined).

        Examples
        --------
        >>> from linkage_lab.mechanisms import example1_mechanism
        >>> from linkage_lab.problem import Position
        >>> fb = example1_mechanism()
        >>> phi = np.linspace(0.2, 2.6, 8)
        >>> p = Problem(tuple(Position(z.real, z.imag) for z in fb.coupler_pose(phi, 1)[0]))
        >>> fit = Fit.of(p, Start(fb, 0, None, 0, phi, 1), 1.0)
        >>> bool(np.allclose(fit.model.full(fit.x)[10:], phi)), fit.converged
        (True, False)
        """
        start = _start(problem, linkage)
        if start is None:
            return None
        fb, phi, sign = start
        model = Model(problem, fb, phi, sign, 1 if phi[-1] >= phi[0] else -1)
        return cls(problem, model, Residuals(problem, size, sign, model.sense), size)

    def _residuals(self, x):
        return self.res(self.model.full(x))

    def _jacobian(self, x):
        return self.res.jacobian(self.model.full(x)) @ self.model.M

    def run(self, nfev: int, ftol: float | None = None) -> "Fit":
        """At most ``nfev`` more evaluations of Levenberg-Marquardt (nothing once converged or failed).

        Parameters
        ----------
        nfev : int
            Evaluations allowed.
        ftol : float, optional
            Relative decrease at which it has converged: ``budget.POSE.ftol`` with poses, 1e-13 without.

        Returns
        -------
        Fit
            Itself, with ``x``, ``cost``, ``converged`` (or ``failed``) updated.

        Examples
        --------
        >>> from linkage_lab.mechanisms import example1_mechanism
        >>> from linkage_lab.problem import Position
        >>> fb = example1_mechanism()
        >>> phi = np.linspace(0.2, 2.6, 8)
        >>> p = Problem(tuple(Position(z.real, z.imag) for z in fb.coupler_pose(phi, 1)[0]))
        >>> fit = Fit.of(p, Start(fb, 0, None, 0, phi + 0.02, 1), 1.0)
        >>> fit.run(3).converged, fit.run(60).converged
        (False, True)
        """
        if self.converged or self.failed or nfev <= 0:
            return self
        if ftol is None:
            ftol = budget.POSE.ftol if self.problem.m else 1e-13
        try:
            x, r, converged = levenberg_marquardt(self._residuals, self._jacobian, self.x, nfev, ftol=ftol)
        except (ValueError, np.linalg.LinAlgError):
            self.failed = True
            return self
        if not np.all(np.isfinite(x)):
            self.failed = True
            return self
        self.x, self.cost, self.converged = x, 0.5 * float(r @ r), converged
        return self

    def distances(self, x) -> np.ndarray:
        """Distance of the coupler point at each φ_i from its position, relative to the size.

        Parameters
        ----------
        x : ndarray
            Unknowns of the fit's model.

        Returns
        -------
        ndarray (N,)

        Examples
        --------
        >>> from linkage_lab.mechanisms import example1_mechanism
        >>> from linkage_lab.problem import Position
        >>> fb = example1_mechanism()
        >>> phi = np.linspace(0.2, 2.6, 8)
        >>> p = Problem(tuple(Position(z.real, z.imag) for z in fb.coupler_pose(phi, 1)[0]))
        >>> fit = Fit.of(p, Start(fb, 0, None, 0, phi + 0.02, 1), 1.0)
        >>> bool(fit.distances(fit.x).max() > 0.01), bool(fit.run(60).distances(fit.x).max() < 1e-12)
        (True, True)
        """
        f = self.model.full(x)
        e, A, *_, zeta = self.res._closure(f, f[10:])
        return np.abs(A - complex(f[3], f[4]) * np.exp(1j * zeta) - self.problem.z) / self.size

    def reweight(self) -> None:
        """IRLS weights 1/sqrt(distance) (floored at 1e-3 of the mean distance), RMS 1, into ``res.weights``.

        Examples
        --------
        >>> from linkage_lab.mechanisms import example1_mechanism
        >>> from linkage_lab.problem import Position
        >>> fb = example1_mechanism()
        >>> phi = np.linspace(0.2, 2.6, 8)
        >>> p = Problem(tuple(Position(z.real, z.imag) for z in fb.coupler_pose(phi, 1)[0]))
        >>> fit = Fit.of(p, Start(fb, 0, None, 0, phi + 0.02, 1), 1.0)
        >>> fit.reweight()
        >>> w = fit.res.weights
        >>> round(float(np.sqrt(np.mean(w ** 2))), 12), bool(w.max() > w.min())
        (1.0, True)
        """
        dist = self.distances(self.x)
        weights = 1 / np.sqrt(np.maximum(dist, 1e-3 * np.mean(dist)))
        self.res.weights = weights / np.sqrt(np.mean(weights ** 2))

    def irls(self, rounds: int, nfev: int) -> "Fit":
        """Reweighted rounds (weights 1/sqrt(distance)) that turn the fit towards the paper's mean distance.

        Each round reweights (:meth:`reweight`) and runs again; a round that does not lower the mean
        distance is undone and ends it, as does a gain below half a percent.

        Parameters
        ----------
        rounds : int
            At most this many rounds.
        nfev : int
            Evaluations allowed to each.

        Returns
        -------
        Fit
            Itself.

        Examples
        --------
        Twelve noisy points: the mean distance after the rounds is lower than after least squares.

        >>> from linkage_lab.mechanisms import random_problems
        >>> from linkage_lab.synthesis import synthesize
        >>> _, p = next(iter(random_problems(0, 12, 1, np.random.default_rng(5), noise=0.01)))
        >>> result = synthesize(p, rank_by="error")
        >>> fit = Fit.of(p, result.best, result.frame.scale).run(60)
        >>> before = fit.distances(fit.x).mean()
        >>> bool(fit.irls(4, 30).distances(fit.x).mean() < before)
        True
        """
        if self.failed:
            return self
        best = float(np.mean(self.distances(self.x)))
        for _ in range(rounds if best > 1e-9 else 0):
            self.reweight()
            x, cost = self.x, self.cost
            self.converged = False
            self.run(nfev, budget.POSE.irls_ftol if self.problem.m else None)
            if self.failed:
                self.failed, self.x, self.cost = False, x, cost
                break
            trial = float(np.mean(self.distances(self.x)))
            if trial >= best:
                self.x, self.cost = x, cost
                break
            gain, best = best - trial, trial
            if gain < 0.005 * best:
                break
        return self

    def result(self):
        """(FourBar, circuit, errors on every circuit) at the current unknowns, or None.

        Returns
        -------
        tuple (FourBar, int, list of CircuitErrors) or None
            The four-bar, the circuit that scores best and its errors on every circuit; None where the
            fit failed, a length is not positive or the linkage does not assemble.

        Examples
        --------
        >>> from linkage_lab.mechanisms import example1_mechanism
        >>> from linkage_lab.problem import Position
        >>> fb = example1_mechanism()
        >>> phi = np.linspace(0.2, 2.6, 8)
        >>> p = Problem(tuple(Position(z.real, z.imag) for z in fb.coupler_pose(phi, 1)[0]))
        >>> four_bar, circuit, errors = Fit.of(p, Start(fb, 0, None, 0, phi + 0.02, 1), 1.0).run(60).result()
        >>> bool(errors[circuit].mean_path_error < 1e-12)
        True
        """
        if self.failed or not np.all(np.isfinite(self.x)):
            return None
        new = self.model.fourbar(self.x)
        if new.input.length <= 0 or new.output.length <= 0:
            return None
        circuits = new.circuits()
        if not circuits:
            return None
        errs = circuit_errors_many(circuits, self.problem.z, self.problem.angles)
        return new, int(np.argmin([score(e, self.size) for e in errs])), errs



@dataclass(frozen=True)
class Start:
    """A four-bar to start a refinement from, on one circuit, with its errors there.

    Parameters
    ----------
    fourbar : FourBar
    circuit : int
        The circuit it meets the positions on.
    errors : CircuitErrors or None
        Its errors there (None: not scored).
    orientation_set : int
        The orientation set it comes from.
    phi : ndarray, optional
        The input angles at the positions, if known (else read off the circuit).
    sign : int
        The assembly sign at the positions.

    Examples
    --------
    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> from linkage_lab.problem import Position
    >>> fb = example1_mechanism()
    >>> phi = np.linspace(0.2, 2.6, 8)
    >>> p = Problem(tuple(Position(z.real, z.imag) for z in fb.coupler_pose(phi, 1)[0]))
    >>> start = Start(fb, 0, None, 0, phi, 1)
    >>> Fit.of(p, start, 1.0).model.N
    8
    """

    fourbar: FourBar
    circuit: int
    errors: object
    orientation_set: int
    phi: np.ndarray | None = None  # input angles at the positions, if known
    sign: int = 1


def msp_starts(problem: Problem, result, sets, scored: bool = True) -> list[Start]:
    """Starts that meet the MIC exactly: the MSP's own input link paired with each RR dyad of its set.

    The MSP z1, z2, z3 of an orientation set are a whole input dyad: fixed pivot
    A0 = -z2, crank length |z3| and moving pivot -1/z1 in the moving frame
    (Eqs. 13-16). It is the input link the orientations were computed from.
    With ``scored`` False the starts' circuits are not traced (errors None,
    circuit 0): the least squares start from the MSP's own input angles φ_i and
    need neither, and the refined linkage is scored on its own.

    Parameters
    ----------
    problem : Problem
    result : SynthesisResult
        Its orientation sets (MSP, task curve) and dyads.
    sets : iterable of int
        The orientation sets whose MSP input link is paired.
    scored : bool
        Trace and score each start's circuits (in one stacked computation).

    Returns
    -------
    list of Start

    Examples
    --------
    Every start's input fixed pivot is the MSP's (-z2):

    >>> from linkage_lab.mechanisms import random_problems
    >>> from linkage_lab.synthesis import synthesize
    >>> _, p = next(iter(random_problems(0, 12, 1, np.random.default_rng(3))))
    >>> result = synthesize(p)
    >>> msp = result.orientation_sets[result.best_set].msp
    >>> starts = msp_starts(p, result, [result.best_set])
    >>> A0 = complex(result.frame.point_out(msp.fixed_pivot))
    >>> len(starts) > 1, all(abs(s.fourbar.input.fixed_pivot - A0) < 1e-9 for s in starts)
    (True, True)
    """
    frame = result.frame
    z, angles = problem.z, problem.angles
    size = frame.scale
    starts, pending = [], []
    for k in sets:
        msp = result.orientation_sets[k].msp
        if msp is None or msp.z1 == 0:
            continue
        crank = Dyad("RR", None, complex(frame.point_out(msp.fixed_pivot)), complex(-size / msp.z1),
                     float(abs(msp.z3) * size))
        crank = replace(crank, q=unit_q(q_from_dyad(crank)))
        curve = result.orientation_sets[k].curve
        phi = crank_angles(curve.t, curve.omega, np.angle(-msp.z3))  # the crank turns uniformly in t (Eq. 16)
        for d, s in zip(result.dyads, result.dyad_sets):
            if s == k and d.type == "RR":
                pending.append((FourBar(crank, d), k, phi))
    if not scored:
        return [Start(fb, 0, None, k, phi, _msp_sign(fb, phi, z)) for fb, k, phi in pending]
    # every circuit of every start traced and scored in one stacked computation
    traced = trace_circuits([fb for fb, _, _ in pending])
    errors = iter(circuit_errors_many([c for cs in traced for c in cs], z, angles))
    for (fb, k, phi), circuits in zip(pending, traced):
        errs = [next(errors) for _ in circuits]
        if not errs:
            continue
        ci = int(np.argmin([score(e, size) for e in errs]))
        starts.append(Start(fb, ci, errs[ci], k, phi, _msp_sign(fb, phi, z)))
    return starts


def _msp_sign(fb: FourBar, phi, z) -> int:
    """The assembly sign whose coupler points at the input angles φ_i miss the positions least."""
    miss = [np.sum(np.abs(fb.coupler_pose(phi, sign)[0] - z)) for sign in (1, -1)]
    return 1 if miss[0] <= miss[1] else -1
