"""Levenberg-Marquardt, deterministic: one fit (:func:`levenberg_marquardt`) or many at once (:func:`lm_stack`).

Both run the same iteration: the damped normal equations scaled by the
Jacobian's column norms (or, with ``scaled=False``, damped by λ I), λ by the
gain ratio (Nielsen's rule), the same tolerances, and an optional test that
stops a fit which has left the region of interest. :func:`lm_stack` runs it
for every fit of a :class:`~linkage_lab.refine.stack.Stack` (or any object
with its ``residuals(rows, x)`` and ``jacobian(rows, x)``) with one residual
and one Jacobian evaluation a round for all of them. The refinement
(:mod:`linkage_lab.refine`) and the pure-path MSP
(:func:`linkage_lab.orientation.path_msp`) both use it.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg.lapack import dposv

__all__ = ["LM_DAMPING", "levenberg_marquardt", "lm_stack", "sum_squares"]

#: Initial λ relative to the scaled J^T J: near Gauss-Newton, because the starts are algebraic
#: solutions near a minimum, where full Gauss-Newton steps converge fastest; λ grows where they fail.
LM_DAMPING = 1e-7


def sum_squares(r) -> np.ndarray:
    """|r|² of each row of ``r`` (the last axis summed): inf where it overflows.

    A start far from any linkage (a coupler of zero length divides the closure
    by zero, :func:`~linkage_lab.refine.model.closure_terms`) can have
    residuals near the largest float; their square is inf, and such a fit is
    as failed as one with non-finite residuals. The overflow is the answer
    here, not an accident, so numpy is not asked to warn about it.

    Parameters
    ----------
    r : ndarray (..., rows)
        Residuals, one fit per leading index.

    Returns
    -------
    ndarray (...)
        The sum of squares of each fit's residuals, inf where it overflows.

    Examples
    --------
    >>> sum_squares(np.array([[3.0, 4.0], [1e200, 0.0]])).tolist()
    [25.0, inf]
    """
    with np.errstate(over="ignore"):
        return (r * r).sum(axis=-1)


def levenberg_marquardt(fun, jac, x, max_nfev: int, xtol: float = 1e-13, ftol: float = 1e-13, gtol: float = 1e-13,
                        lam0: float = LM_DAMPING, scaled: bool = True, escaped=None):
    """Levenberg-Marquardt for min |r(x)|², scaled by the Jacobian's column norms, deterministic.

    Each step solves the damped normal equations (J^T J + λ D²) δ = -J^T r,
    with D the largest column norms of J seen so far (MINPACK's scaling,
    mode 1); λ follows the gain ratio of actual to predicted decrease
    (Nielsen's rule). The Jacobian is evaluated only at accepted points.

    With ``scaled=False``, D = I: the damping λ I does not depend on the
    coordinates, so the iterates turn with the unknowns. Where the unknowns
    are points of the plane (the pure-path MSP's fixed pivot and crank), a
    per-coordinate scaling would damp x and y differently and the minimum
    reached from a start would depend on how the problem is turned; with
    λ I it does not. λ then starts at ``lam0`` times the largest diagonal
    entry of J^T J (scaled, that diagonal is 1 and λ starts at ``lam0``).
    MINPACK (``scipy.optimize.leastsq``) was used before; from identical,
    bit-reproducible residuals and Jacobians it returned different iterates on
    repeated calls in one process (and between processes), which the
    chaotic pure-path refinement amplified into different linkages.

    Parameters
    ----------
    fun, jac : callable
        The residuals r(x) and their Jacobian dr/dx.
    x : array_like
        The start.
    max_nfev : int
        Evaluations of ``fun`` allowed.
    xtol, ftol, gtol : float
        MINPACK's tests: relative step, relative decrease of |r|², and the
        scaled gradient against |r|.
    lam0 : float
        Initial λ relative to the scaled J^T J (``LM_DAMPING``).
    scaled : bool
        Damping by the column norms (True) or λ I (False, see above).
    escaped : callable, optional
        ``escaped(x) -> bool``, asked at every accepted point: True stops the
        iteration there (not converged).

    Returns
    -------
    x, r, converged
        The best point, its residuals, and whether a tolerance (not the
        ``max_nfev`` evaluations or ``escaped``) stopped the iteration.

    Examples
    --------
    >>> x, r, done = levenberg_marquardt(lambda x: np.array([10 * (x[1] - x[0] ** 2), 1 - x[0]]),
    ...                                  lambda x: np.array([[-20 * x[0], 10.0], [-1.0, 0.0]]),
    ...                                  np.array([-1.2, 1.0]), 200)
    >>> x.round(10).tolist(), done
    ([1.0, 1.0], True)
    """
    x = np.array(x, dtype=float)
    r = fun(x)
    nfev = 1
    ss = float(r @ r)
    if not math.isfinite(ss):
        raise ValueError("residuals not finite at the start")
    J = jac(x)
    D = np.zeros(len(x))
    eye = np.eye(len(x))
    lam, nu = lam0, 2.0
    if not scaled:
        inv = np.ones(len(x))
        lam = lam0 * float(np.einsum("ij,ij->j", J, J).max(initial=0.0))
    while nfev < max_nfev:
        if scaled:
            np.maximum(D, np.sqrt(np.einsum("ij,ij->j", J, J)), out=D)
            inv = 1.0 / np.where(D > 0, D, 1.0)
        Js = J * inv  # columns scaled to unit norm (at most)
        As, gs = Js.T @ Js, Js.T @ r
        if ss == 0.0 or float(np.abs(gs).max()) <= gtol * math.sqrt(ss):
            return x, r, True
        xs = x / inv
        xnorm = math.sqrt(float(xs @ xs))
        while nfev < max_nfev:
            _, step, bad = dposv(As + lam * eye, -gs)  # Cholesky: the scaled step D δ
            step_norm = math.sqrt(float(step @ step))
            if bad or not math.isfinite(step_norm):  # not positive definite to rounding: damp more
                if lam > 1e30:
                    return x, r, False
                lam, nu = lam * nu, 2 * nu
                continue
            x_new = x + step * inv
            r_new = fun(x_new)
            nfev += 1
            ss_new = float(r_new @ r_new)
            predicted = -float(step @ (2 * gs + As @ step))  # the decrease of |r|² the linear model predicts
            actual = ss - ss_new if math.isfinite(ss_new) else -math.inf
            small = step_norm <= xtol * (xnorm + xtol)
            if actual > 0:
                rho = actual / max(predicted, 1e-300)
                lam, nu = lam * max(1 / 3, 1 - (2 * min(rho, 1e3) - 1) ** 3), 2.0  # (ρ capped: no overflow)
                x, r = x_new, r_new
                done = small or (actual <= ftol * ss and predicted <= ftol * ss and rho <= 2)
                ss = ss_new
                if done:
                    return x, r, True
                if escaped is not None and escaped(x):
                    return x, r, False
                J = jac(x)
                break
            if small or (-actual <= ftol * ss and predicted <= ftol * ss):
                return x, r, True  # no step that helps is left above the tolerances
            lam, nu = lam * nu, 2 * nu
    return x, r, False



#: From this many unknowns on, :func:`lm_stack` solves each fit's damped normal equations by its own
#: Cholesky (LAPACK's dposv, as :func:`levenberg_marquardt` does): 67 fits of 50 unknowns 0.9 ms against
#: 2.4 ms for numpy's stacked Cholesky test and LU solve, of 22 unknowns 0.23 against 0.40 ms; below it the
#: stacked solve is cheaper (67 fits of 3 unknowns, the pure-path MSP's: 0.03 against 0.12 ms).
EACH_SOLVE = 16


def _damped_steps(damped, rhs, ok) -> np.ndarray:
    """The solutions of the damped normal equations ``damped`` (K, P, P) for ``rhs`` (K, P), by Cholesky;
    ``ok`` (K,) is set False where one is not positive definite to rounding (its step is then not used)."""
    K, P = rhs.shape
    if P < EACH_SOLVE:
        try:  # where every damped matrix is positive definite to rounding, in one solve
            np.linalg.cholesky(damped)
            return np.linalg.solve(damped, rhs[:, :, None])[:, :, 0]
        except np.linalg.LinAlgError:  # some is not: Cholesky of each, as the readable iteration does
            pass
    step = np.empty((K, P))
    for j in range(K):
        _, step[j], bad = dposv(damped[j], rhs[j])
        ok[j] = not bad
    return step


def lm_stack(stack, x, max_nfev: int, xtol: float = 1e-13, ftol: float = 1e-13, gtol: float = 1e-13,
             lam0: float = LM_DAMPING, scaled: bool = True, escaped=None):
    """:func:`levenberg_marquardt` of every fit of a :class:`Stack` at once, each with its own λ and tests.

    Each round solves the damped normal equations of every fit still running,
    evaluates their trial points in one call and the normal equations of those
    that accepted theirs in another (J^T J and J^T r from the stack: it may form
    them without J, where that is cheaper). Per fit it is the iteration of
    :func:`levenberg_marquardt` (same scaling, gain ratio, tolerances): the
    fast kernel of that readable iteration, tested against it step by step
    (``tests/test_refine.py``; with ``scaled=False`` and ``escaped``,
    ``tests/test_orientation.py``).

    Parameters
    ----------
    stack : object
        With ``stack.residuals(rows, x)`` (K, residuals) and
        ``stack.normal_equations(rows, x, r)``, J^T J (K, unknowns, unknowns) and
        J^T r (K, unknowns), of the fits ``rows`` (indices into the stack) at
        their unknowns ``x`` (K, unknowns) with residuals ``r`` there (J^T J a new
        array each time: it is scaled in place), a
        :class:`~linkage_lab.refine.stack.Stack` or
        :class:`~linkage_lab.orientation.ConstantLength`.
    x : array_like (K, unknowns)
        The starts.
    max_nfev, xtol, ftol, gtol, lam0, scaled
        As :func:`levenberg_marquardt`'s, for each fit.
    escaped : callable, optional
        ``escaped(x) -> bool array`` for rows of unknowns x, asked at every
        accepted point: True stops that fit there (not converged).

    Returns
    -------
    x, r, converged, failed
        (K, unknowns), (K, residuals), (K,), (K,): failed where the residuals were
        not finite at the start.

    Examples
    --------
    Two starts of the Rosenbrock problem r = (10 (x2 - x1²), 1 - x1) at once:

    >>> class Rosenbrock:
    ...     def residuals(self, rows, x):
    ...         return np.stack([10 * (x[:, 1] - x[:, 0] ** 2), 1 - x[:, 0]], axis=1)
    ...     def normal_equations(self, rows, x, r):
    ...         J = np.zeros((len(x), 2, 2))
    ...         J[:, 0, 0], J[:, 0, 1], J[:, 1, 0] = -20 * x[:, 0], 10.0, -1.0
    ...         return J.transpose(0, 2, 1) @ J, np.einsum("kni,kn->ki", J, r)
    >>> x, r, converged, failed = lm_stack(Rosenbrock(), np.array([[-1.2, 1.0], [3.0, -2.0]]), 200)
    >>> x.round(10).tolist(), converged.tolist(), failed.tolist()
    ([[1.0, 1.0], [1.0, 1.0]], [True, True], [False, False])
    """
    x = np.array(x, dtype=float)
    K, P = x.shape
    every = np.arange(K)
    r = stack.residuals(every, x)
    ss = sum_squares(r)
    failed = ~np.isfinite(ss)
    done, conv = failed.copy(), np.zeros(K, bool)
    nfev = np.ones(K, int)
    D, inv = np.zeros((K, P)), np.ones((K, P))
    As, gs, xnorm = np.zeros((K, P, P)), np.zeros((K, P)), np.zeros(K)
    lam, nu = np.full(K, lam0), np.full(K, 2.0)
    new = np.flatnonzero(~failed)  # fits at a new point: scaled normal equations, gradient test
    if len(new):  # their normal equations J^T J, J^T r
        Hn, gn = stack.normal_equations(new, x[new], r[new])
    diag = np.arange(P)
    if not scaled and len(new):  # λ relative to the largest diagonal entry of each J^T J
        lam[new] = lam0 * np.diagonal(Hn, axis1=1, axis2=2).max(axis=1, initial=0.0)
    while True:
        if len(new):
            H, g = Hn, gn
            if scaled:
                Dn = np.maximum(D[new], np.sqrt(np.diagonal(H, axis1=1, axis2=2)))
                iv = 1.0 / np.where(Dn > 0, Dn, 1.0)
                D[new], inv[new] = Dn, iv
                H *= iv[:, :, None]  # columns scaled to unit norm (at most); in place: a fresh (K, P, P)
                H *= iv[:, None, :]  # array is a page fault per page on this machine (benchmarks/README.md)
                As[new] = H
                gs[new] = g = g * iv
            else:
                As[new], gs[new] = H, g
            stop = (ss[new] == 0) | (np.abs(g).max(axis=1) <= gtol * np.sqrt(ss[new]))
            done[new[stop]] = conv[new[stop]] = True
            xs = x[new] / inv[new]
            xnorm[new] = np.sqrt((xs * xs).sum(axis=1))
        live = np.flatnonzero(~done & (nfev < max_nfev))
        if not len(live):
            break
        ok = np.ones(len(live), bool)
        A_live = As[live]
        damped = A_live.copy()
        damped[:, diag, diag] += lam[live, None]
        rhs = -gs[live]
        step = _damped_steps(damped, rhs, ok)  # the scaled steps D δ
        step_norm = np.sqrt((step * step).sum(axis=1))
        ok &= np.isfinite(step_norm)
        if not ok.all():  # not positive definite to rounding: damp more, no evaluation this round
            b = live[~ok]
            done[b[lam[b] > 1e30]] = True
            lam[b], nu[b] = lam[b] * nu[b], 2 * nu[b]
            live, step, step_norm, A_live = live[ok], step[ok], step_norm[ok], A_live[ok]
            if not len(live):
                new = live
                continue
        x_new = x[live] + step * inv[live]
        r_new = stack.residuals(live, x_new)
        nfev[live] += 1
        ss_new = sum_squares(r_new)
        s_old = ss[live]
        # the decrease of |r|² the linear model predicts, and the actual one
        predicted = -(step * (2 * gs[live] + (A_live @ step[:, :, None])[:, :, 0])).sum(axis=1)
        actual = np.where(np.isfinite(ss_new), s_old - np.where(np.isfinite(ss_new), ss_new, 0.0), -np.inf)
        small = step_norm <= xtol * (xnorm[live] + xtol)
        good = actual > 0
        tiny = predicted <= ftol * s_old
        rho = actual / np.maximum(predicted, 1e-300)
        # accepted: λ by the gain ratio (Nielsen), converged on a small step or decrease
        a = live[good]
        lam[a] *= np.maximum(1 / 3, 1 - (2 * np.minimum(rho[good], 1e3) - 1) ** 3)  # (ρ capped: no overflow)
        nu[a] = 2.0
        x[a], r[a], ss[a] = x_new[good], r_new[good], ss_new[good]
        fin_a = small[good] | ((actual[good] <= ftol * s_old[good]) & tiny[good] & (rho[good] <= 2))
        done[a[fin_a]] = conv[a[fin_a]] = True
        if escaped is not None and len(a):
            fin_a |= escaped(x[a])
            done[a[fin_a]] = True
        # rejected: converged where no step that helps is left above the tolerances, else damp more
        b = live[~good]
        fin_b = small[~good] | ((-actual[~good] <= ftol * s_old[~good]) & tiny[~good])
        done[b[fin_b]] = conv[b[fin_b]] = True
        rest = b[~fin_b]
        lam[rest], nu[rest] = lam[rest] * nu[rest], 2 * nu[rest]
        new = a[~fin_a]
        if len(new):  # the normal equations of the fits that accepted their step (on the closure just evaluated)
            keep = np.flatnonzero(good)[~fin_a]
            Hn, gn = stack.normal_equations(new, x_new[keep], r_new[keep])
    return x, r, conv, failed

