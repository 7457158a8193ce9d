"""Many fits of one problem at once: their residuals and Jacobians (:class:`Stack`), their least squares
(:func:`run_stacked`) and their results (:func:`fit_results`).

The fast kernel of :mod:`linkage_lab.refine.model` and :mod:`linkage_lab.refine.fit`: the same arithmetic
with a leading axis of fits, so that one numpy call serves every fit (the per-call overhead, not the flops,
is the cost at these sizes). ``tests/test_refine.py`` checks it fit by fit against the readable forms.
"""

from __future__ import annotations

import numpy as np

from ..defects import linkage_defects_many
from ..fourbar import trace_circuits
from ..least_squares import lm_stack
from ..metrics import circuit_errors_many, wrap_angle
from ..results import score
from . import budget
from .budget import PENALTY, TWO_PI
from .model import Residuals, closure_terms

__all__ = ["Stack", "run_stacked", "fit_results"]


class Stack:
    """The residuals and Jacobians of :class:`Residuals` for K fits of one problem at once (rows of x).

    The fits share the positions, poses and evaluation angles Θ; each has its own
    model (c0, M: the sense enters M), assembly sign, order-step matrix and IRLS
    weights. The arithmetic is :class:`Residuals`' with a leading axis of fits,
    every evaluation angle differentiated (the assembly rows are masked), so that
    one numpy call serves every fit: the per-call overhead, not the flops, is the
    cost at these sizes (12 positions, 22 unknowns).

    Parameters
    ----------
    fits : list of Fit
        Fits of one problem (:class:`~linkage_lab.refine.fit.Fit`, with their
        :class:`~linkage_lab.refine.model.Model` and :class:`~linkage_lab.refine.model.Residuals`).

    Examples
    --------
    Two starts of Example 1's mechanism on eight of its points: the stacked residuals are each fit's own.

    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> from linkage_lab.problem import Position, Problem
    >>> from linkage_lab.refine.fit import Fit, Start
    >>> fb = example1_mechanism()
    >>> phi = np.linspace(0.2, 2.6, 8)
    >>> p = Problem(tuple(Position(z.real, z.imag) for z in fb.coupler_pose(phi, 1)[0]))
    >>> fits = [Fit.of(p, Start(fb, 0, None, 0, phi + d, 1), 1.0) for d in (0.0, 0.01)]
    >>> x = np.array([f.x for f in fits])
    >>> r = Stack(fits).residuals(np.arange(2), x)
    >>> bool(np.allclose(r, [f.res(f.model.full(f.x)) for f in fits]))
    True
    """

    def __init__(self, fits):
        res = fits[0].res
        self.fits = fits
        self.N, self.size, self.z, self.pose, self.angles = res.N, res.size, res.z, res.pose, res.angles
        self.theta, self.theta_rows = res.theta, res.theta_rows
        self.c0 = np.array([f.model.c0 for f in fits])
        self.M = np.array([f.model.M for f in fits])
        self.sign = np.array([float(f.res.sign) for f in fits])
        self.step = np.array([f.res.step for f in fits])
        self.weights = np.array([f.res.weights for f in fits])
        self._last = None  # (rows, x, closure) of the last residual evaluation

    def _closure(self, rows, x):
        f = self.c0[rows] + (self.M[rows] @ x[:, :, None])[:, :, 0]
        A0, am = (f[:, 0] + 1j * f[:, 1])[:, None], (f[:, 3] + 1j * f[:, 4])[:, None]
        B0, bm = (f[:, 5] + 1j * f[:, 6])[:, None], (f[:, 7] + 1j * f[:, 8])[:, None]
        e = np.exp(1j * (f[:, 10:] @ self.theta.T))  # (K, T)
        c = bm - am
        A, w, E, F, G, R, ratio, zeta = closure_terms(A0, f[:, 2:3], B0, f[:, 9:10], c, e, self.sign[rows, None])
        return f, e, A, w, c, E, F, G, R, ratio, zeta

    def residuals(self, rows, x) -> np.ndarray:
        """The residuals of :class:`Residuals` for the fits ``rows`` at their unknowns ``x``, one row each.

        Parameters
        ----------
        rows : array of int
            Which fits of the stack.
        x : ndarray (K, unknowns)

        Returns
        -------
        ndarray (K, residuals)

        Examples
        --------
        See :class:`Stack`; one fit of two:

        >>> from linkage_lab.mechanisms import example1_mechanism
        >>> from linkage_lab.problem import Position, Problem
        >>> from linkage_lab.refine.fit import Fit, Start
        >>> fb = example1_mechanism()
        >>> phi = np.linspace(0.2, 2.6, 8)
        >>> p = Problem(tuple(Position(z.real, z.imag) for z in fb.coupler_pose(phi, 1)[0]))
        >>> fits = [Fit.of(p, Start(fb, 0, None, 0, phi + d, 1), 1.0) for d in (0.0, 0.01)]
        >>> r = Stack(fits).residuals(np.array([1]), fits[1].x[None])
        >>> r.shape, bool(np.allclose(r[0], fits[1].res(fits[1].model.full(fits[1].x))))
        ((1, 53), True)
        """
        N = self.N
        out = self._closure(rows, x)
        self._last = (rows, x, out)
        f, e, A, w, c, E, F, G, R, ratio, zeta = out
        am = (f[:, 3] + 1j * f[:, 4])[:, None]
        d = self.weights[rows] * (A[:, :N] - am * np.exp(1j * zeta[:, :N]) - self.z) / self.size
        phi = f[:, 10:]
        steps = (self.step[rows] @ phi[:, :, None])[:, :, 0]
        travel = np.maximum(np.abs(phi[:, -1] - phi[:, 0]) - TWO_PI, 0.0)[:, None]
        return np.concatenate([d.real, d.imag, PENALTY.angle * wrap_angle(zeta[:, self.pose] - self.angles),
                               PENALTY.assembly * np.maximum(np.abs(ratio) - 1, 0), PENALTY.order * np.minimum(steps, 0),
                               PENALTY.assembly * travel], axis=1)

    def normal_equations(self, rows, x, r) -> tuple[np.ndarray, np.ndarray]:
        """J^T J and J^T r of the fits ``rows`` at ``x`` with residuals ``r`` there (:meth:`jacobian`), for
        :func:`~linkage_lab.least_squares.lm_stack`.

        Parameters
        ----------
        rows : array of int
            Which fits.
        x : ndarray (K, unknowns)
        r : ndarray (K, residuals)
            :meth:`residuals` at ``x``.

        Returns
        -------
        JtJ : ndarray (K, unknowns, unknowns)
        Jtr : ndarray (K, unknowns)

        Examples
        --------
        Two fits of Example 1's mechanism on eight of its exact positions:

        >>> from linkage_lab.mechanisms import example1_mechanism
        >>> from linkage_lab.problem import Position, Problem
        >>> from linkage_lab.refine.fit import Fit, Start
        >>> fb = example1_mechanism()
        >>> phi = np.linspace(0.2, 2.6, 8)
        >>> point, zeta = fb.coupler_pose(phi, 1)
        >>> p = Problem(tuple(Position(z.real, z.imag) for z in point))
        >>> fits = [Fit.of(p, Start(fb, 0, None, 0, phi + d, 1), 1.0) for d in (0.0, 0.01)]
        >>> stack = Stack(fits)
        >>> x = np.array([f.x for f in fits])
        >>> r = stack.residuals(np.arange(2), x)
        >>> JtJ, Jtr = stack.normal_equations(np.arange(2), x, r)
        >>> J = stack.jacobian(np.arange(2), x)
        >>> JtJ.shape == (2, x.shape[1], x.shape[1]) and bool(np.allclose(Jtr, np.einsum("kni,kn->ki", J, r)))
        True
        """
        J = self.jacobian(rows, x)
        Jt = J.transpose(0, 2, 1)
        return Jt @ J, (Jt @ r[:, :, None])[:, :, 0]

    def jacobian(self, rows, x) -> np.ndarray:
        """dr/dx of the fits ``rows`` at ``x`` (see :meth:`Residuals.jacobian`), (K, residuals, unknowns).

        The same derivatives, written out per unknown in real arithmetic: with
        w = A - B0 and c = b_m - a_m, E = 2(w_r c_r + w_i c_i), F = 2(w_i c_r - w_r c_i)
        and G = l_b² - |w|² - |c|², so dζ = (Q_w · dw + Q_c · dc + 2 l_b dl_b) / (F cos ζ - E sin ζ)
        with Q = ∇G - cos ζ ∇E - sin ζ ∇F (by w and by c); where the linkage does
        not assemble, dζ = d atan2(F, E). The assembly penalty rows (where some fit's
        ratio exceeds 1) are differentiated as in :class:`Residuals`.

        Parameters
        ----------
        rows : array of int
            Which fits of the stack.
        x : ndarray (K, unknowns)

        Returns
        -------
        ndarray (K, residuals, unknowns)

        Examples
        --------
        Each fit's Jacobian is :meth:`Residuals.jacobian` times its model's M:

        >>> from linkage_lab.mechanisms import example1_mechanism
        >>> from linkage_lab.problem import Position, Problem
        >>> from linkage_lab.refine.fit import Fit, Start
        >>> fb = example1_mechanism()
        >>> phi = np.linspace(0.2, 2.6, 8)
        >>> p = Problem(tuple(Position(z.real, z.imag) for z in fb.coupler_pose(phi, 1)[0]))
        >>> fits = [Fit.of(p, Start(fb, 0, None, 0, phi + d, 1), 1.0) for d in (0.0, 0.01)]
        >>> J = Stack(fits).jacobian(np.arange(2), np.array([f.x for f in fits]))
        >>> bool(all(np.allclose(J[k], f.res.jacobian(f.model.full(f.x)) @ f.model.M) for k, f in enumerate(fits)))
        True
        """
        N = self.N
        out = None
        last = self._last
        if last is not None:  # the fits' rows of the last evaluation, where their unknowns are the same
            lr = last[0]
            if len(lr) == len(rows) and np.array_equal(lr, rows):
                if np.array_equal(last[1], x):
                    out = last[2]
            else:
                at = np.searchsorted(lr, rows)
                if np.all(at < len(lr)) and np.array_equal(lr[np.minimum(at, len(lr) - 1)], rows) \
                        and np.array_equal(last[1][at], x):
                    out = [a[at] for a in last[2]]
        if out is None:
            out = self._closure(rows, x)
        f, e, A, w, c, E, F, G, R, ratio, zeta = out
        k, T = e.shape
        la, lb = f[:, 2:3], f[:, 9:10]
        am = f[:, 3:4] + 1j * f[:, 4:5]
        # the positions' rows (the first N evaluations)
        en, wn, cn, En, Fn, Rn, rn, zn = e[:, :N], w[:, :N], c, E[:, :N], F[:, :N], R[:, :N], ratio[:, :N], zeta[:, :N]
        er, ei, wr, wi, cr, ci = en.real, en.imag, wn.real, wn.imag, cn.real, cn.imag
        cz, sz = np.cos(zn), np.sin(zn)
        inside = np.abs(rn) < 1
        # ∇E = 2 (c_r, c_i | w_r, w_i), ∇F = 2 (-c_i, c_r | w_i, -w_r), ∇G = -2 (w_r, w_i | c_r, c_i) by (w | c)
        h = -2 / np.where(inside, Fn * cz - En * sz, 1.0)
        qwr, qwi = (wr + cz * cr - sz * ci) * h, (wi + cz * ci + sz * cr) * h
        qcr, qci = (cr + cz * wr + sz * wi) * h, (ci + cz * wi - sz * wr) * h
        ql = -lb * h
        if not inside.all():  # clipped: d atan2(F, E) = (E dF - F dE) / R²
            g = 2 / np.where(Rn > 0, Rn, 1e-300) ** 2
            qwr = np.where(inside, qwr, -(En * ci + Fn * cr) * g)
            qwi = np.where(inside, qwi, (En * cr - Fn * ci) * g)
            qcr = np.where(inside, qcr, (En * wi - Fn * wr) * g)
            qci = np.where(inside, qci, -(En * wr + Fn * wi) * g)
            ql = np.where(inside, ql, 0.0)
        # columns: A0 (2), l_a, a_m (2), B0 (2), b_m (2), l_b, θ; dw = (1, i, e, 0, 0, -1, -i, 0, 0, 0, i l_a e)
        dzeta = np.stack([qwr, qwi, qwr * er + qwi * ei, -qcr, -qci, -qwr, -qwi, qcr, qci, ql,
                          la * (qwi * er - qwr * ei)], axis=2)
        # P = A - a_m e^{jζ}: dP = dA - e^{jζ} da_m - j a_m e^{jζ} dζ
        u = cz + 1j * sz
        v = -1j * am * u
        scale = (self.weights[rows] / self.size)[:, :, None]
        dPr = v.real[:, :, None] * dzeta
        dPi = v.imag[:, :, None] * dzeta
        dPr[:, :, 0] += 1.0
        dPr[:, :, 2] += er
        dPr[:, :, 3] -= u.real
        dPr[:, :, 4] += u.imag
        dPr[:, :, 10] -= la * ei
        dPi[:, :, 1] += 1.0
        dPi[:, :, 2] += ei
        dPi[:, :, 3] -= u.imag
        dPi[:, :, 4] -= u.real
        dPi[:, :, 10] += la * er
        top = 2 * N + len(self.pose)
        Jf = np.zeros((k, top + T + N, 10 + N))
        V = np.concatenate([dPr * scale, dPi * scale, PENALTY.angle * dzeta[:, self.pose]], axis=1)  # (K, top, 11)
        Jf[:, :top, :10] = V[:, :, :10]
        Jf[:, :top, 10:] = V[:, :, 10:] * self.theta_rows[:top]
        over = np.abs(ratio) > 1
        if over.any():  # the assembly penalty: d|ratio| = sign(ratio) (dG - ratio dR) / R, dR = (E dE + F dF) / R
            sel = np.flatnonzero(over.any(axis=0))
            e, w, E, F, ratio, R, o = e[:, sel], w[:, sel], E[:, sel], F[:, sel], ratio[:, sel], R[:, sel], over[:, sel]
            n = len(sel)
            dw = np.zeros((k, n, 11), dtype=complex)
            dw[:, :, 0], dw[:, :, 1], dw[:, :, 2], dw[:, :, 10] = 1.0, 1j, e, 1j * la * e
            dw[:, :, 5], dw[:, :, 6] = -1.0, -1j
            dc = Residuals.DC
            wc, cc = np.conj(w)[:, :, None], c[:, :n, None]
            dK = np.conj(dw) * cc + wc * dc
            dE, dF = 2 * dK.real, -2 * dK.imag
            dG = -2 * (wc * dw).real - 2 * (np.conj(cc) * dc).real
            dG[:, :, 9] += 2 * lb
            E3, F3, ratio3 = E[:, :, None], F[:, :, None], ratio[:, :, None]
            R3 = np.where(R > 0, R, 1e-300)[:, :, None]
            dR = (E3 * dE + F3 * dF) / R3
            d = np.where(o[:, :, None], (dG - ratio3 * dR) / R3 * (PENALTY.assembly * np.sign(ratio3)), 0.0)
            Jf[:, top + sel, :10] = d[:, :, :10]
            Jf[:, top + sel, 10:] = d[:, :, 10:] * self.theta[sel]
        step = self.step[rows]
        phi = f[:, 10:]
        steps = (step @ phi[:, :, None])[:, :, 0]
        if np.any(steps < 0):
            Jf[:, top + T:top + T + N - 1, 10:] = PENALTY.order * (steps < 0)[:, :, None] * step
        travel = phi[:, -1] - phi[:, 0]
        s = np.where(np.abs(travel) > TWO_PI, np.sign(travel) * PENALTY.assembly, 0.0)
        Jf[:, -1, 10], Jf[:, -1, -1] = -s, s
        return Jf @ self.M[rows]


def run_stacked(fits, nfev: int) -> None:
    """:meth:`~linkage_lab.refine.fit.Fit.run` of many fits of one problem in one :func:`lm_stack` (those not
    converged or failed).

    Parameters
    ----------
    fits : list of Fit
        Fits of one problem; each is changed in place (``x``, ``cost``, ``converged``, ``failed``).
    nfev : int
        Evaluations allowed to each.

    Examples
    --------
    Two starts of Example 1's mechanism on eight of its points (input angles 0.02 off either way) both
    converge to it:

    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> from linkage_lab.problem import Position, Problem
    >>> from linkage_lab.refine.fit import Fit, Start
    >>> fb = example1_mechanism()
    >>> phi = np.linspace(0.2, 2.6, 8)
    >>> p = Problem(tuple(Position(z.real, z.imag) for z in fb.coupler_pose(phi, 1)[0]))
    >>> fits = [Fit.of(p, Start(fb, 0, None, 0, phi + d, 1), 1.0) for d in (0.02, -0.02)]
    >>> run_stacked(fits, 60)
    >>> [f.converged for f in fits], [bool(f.cost < 1e-20) for f in fits]
    ([True, True], [True, True])
    """
    todo = [f for f in fits if not (f.converged or f.failed)]
    if not todo or nfev <= 0:
        return
    if len(todo) == 1:  # one alone: the plain iteration is cheaper
        todo[0].run(nfev)
        return
    x, r, conv, failed = lm_stack(Stack(todo), np.array([f.x for f in todo]), nfev,
                                   ftol=budget.POSE.ftol if todo[0].problem.m else 1e-13)
    for k, fit in enumerate(todo):
        if failed[k] or not np.all(np.isfinite(x[k])):
            fit.failed = True
            continue
        fit.x, fit.cost, fit.converged = x[k], 0.5 * float(r[k] @ r[k]), bool(conv[k])


def fit_results(fits, size: float) -> list:
    """(:meth:`~linkage_lab.refine.fit.Fit.result`, defects) of many fits, their circuits traced and scored in
    one stacked computation.

    Parameters
    ----------
    fits : list of Fit
        Fits of one problem.
    size : float
        The positions' RMS radius.

    Returns
    -------
    list of (tuple or None, Defects or None)
        Per fit, what :meth:`Fit.result` gives and the linkage's defects on that circuit.

    Examples
    --------
    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> from linkage_lab.problem import Position, Problem
    >>> from linkage_lab.refine.fit import Fit, Start
    >>> fb = example1_mechanism()
    >>> phi = np.linspace(0.2, 2.6, 8)
    >>> p = Problem(tuple(Position(z.real, z.imag) for z in fb.coupler_pose(phi, 1)[0]))
    >>> fits = [Fit.of(p, Start(fb, 0, None, 0, phi + d, 1), 1.0).run(60) for d in (0.02, -0.02)]
    >>> out = fit_results(fits, 1.0)
    >>> [r[1] == f.result()[1] for (r, _), f in zip(out, fits)], [d.defect_free for _, d in out]
    ([True, True], [True, True])
    """
    fbs = []
    for fit in fits:
        fb = None
        if not fit.failed and np.all(np.isfinite(fit.x)):
            fb = fit.model.fourbar(fit.x)
            if fb.input.length <= 0 or fb.output.length <= 0:
                fb = None
        fbs.append(fb)
    live = [fb for fb in fbs if fb is not None]
    traced = iter(trace_circuits(live))
    circuits = {id(fb): next(traced) for fb in live}
    errors = iter(circuit_errors_many([c for fb in live for c in circuits[id(fb)]], fits[0].problem.z,
                                      fits[0].problem.angles))
    out, scored = [], []
    for fit, fb in zip(fits, fbs):
        errs = [next(errors) for _ in circuits[id(fb)]] if fb is not None else []
        if not errs:
            out.append(None)
            continue
        ci = int(np.argmin([score(e, fit.size) for e in errs]))
        out.append((fb, ci, errs))
        scored.append((fb, ci, errs))
    defects = iter(linkage_defects_many(scored, size))
    return [(r, next(defects) if r is not None else None) for r in out]
