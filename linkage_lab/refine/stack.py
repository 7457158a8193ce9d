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
    structured : bool
        :meth:`normal_equations` formed row by row without J (cheaper where most rows of J
        are zero, as in pure path synthesis with 40 points); else J^T J of :meth:`jacobian`.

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

    def __init__(self, fits, structured: bool = False):
        res = fits[0].res
        self.structured = structured
        self.fits = fits
        self.N, self.size, self.z, self.pose, self.angles = res.N, res.size, res.z, res.pose, res.angles
        self.theta, self.theta_rows = res.theta, res.theta_rows
        self.c0 = np.array([f.model.c0 for f in fits])
        self.M = np.array([f.model.M for f in fits])
        self.sign = np.array([float(f.res.sign) for f in fits])
        self.step = np.array([f.res.step for f in fits])
        self.sense = np.array([float(f.model.sense) for f in fits])
        self.step_up = np.eye(self.N - 1, self.N, 1) - np.eye(self.N - 1, self.N)  # φ_(k+1) - φ_k = step_up @ φ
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

        ``structured``: without J. Each row of dr/df (f = c0 + M x, :meth:`Model.full
        <linkage_lab.refine.model.Model.full>`) reads the ten link entries and at most two
        neighbouring input angles: a path or angle row its φ_i, an assembly row the two φ it
        lies between, an order row a step. So J^T J by f is formed from the rows' ten link
        derivatives and one derivative by the angle each (its part by the angles tridiagonal,
        :func:`_rows_by`); an assembly row only where some fit's linkage does not assemble there,
        for the fits where it does not, an order row only where a step is negative, and the
        travel row where more than a turn is travelled. Then J^T J = M^T (J^T J by f) M.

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
        >>> H, g = Stack(fits, structured=True).normal_equations(np.arange(2), x, r)
        >>> bool(np.allclose(H, JtJ, rtol=1e-12, atol=1e-12 * abs(JtJ).max())), bool(np.allclose(g, Jtr))
        (True, True)
        """
        if not self.structured:
            J = self.jacobian(rows, x)
            Jt = J.transpose(0, 2, 1)
            return Jt @ J, (Jt @ r[:, :, None])[:, :, 0]
        # by dr/df's rows: each reads the link entries and at most two neighbouring φ_i (``_rows_by``)
        out, V = self._top_rows(rows, x)
        N, top = self.N, 2 * self.N + len(self.pose)
        k, T = out[1].shape
        Hf, gf = np.zeros((k, 10 + N, 10 + N)), np.zeros((k, 10 + N))
        _rows_by(Hf, gf, V, self.theta_rows[:top], r[:, :top])
        assembly = self._assembly(out)
        if assembly is not None:
            fits, sel, d = assembly
            H1, g1 = Hf[fits], gf[fits]
            _rows_by(H1, g1, d, self.theta[sel], r[fits[:, None], top + sel])
            Hf[fits], gf[fits] = H1, g1
        phi = out[0][:, 10:]
        steps = (self.step[rows] @ phi[:, :, None])[:, :, 0]
        if np.any(steps < 0):  # the order rows: PENALTY.order sense (φ_(k+1) - φ_k) where negative
            s = PENALTY.order * (steps < 0) * self.sense[rows, None]
            _rows_by(Hf, gf, np.concatenate([np.zeros((k, N - 1, 10)), s[:, :, None]], axis=2),
                     self.step_up, r[:, top + T:top + T + N - 1])
        travel = phi[:, -1] - phi[:, 0]
        s = np.where(np.abs(travel) > TWO_PI, np.sign(travel) * PENALTY.assembly, 0.0)
        if np.any(s):  # the travel row: s (φ_N - φ_1)
            ends, s2, sr = [10, 9 + N], s * s, s * r[:, -1]
            Hf[:, ends, ends] += s2[:, None]
            Hf[:, 10, 9 + N] -= s2
            Hf[:, 9 + N, 10] -= s2
            gf[:, 10] -= sr
            gf[:, 9 + N] += sr
        M = self.M[rows]
        Mt = M.transpose(0, 2, 1)
        return Mt @ Hf @ M, (Mt @ gf[:, :, None])[:, :, 0]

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
        out, V = self._top_rows(rows, x)
        N, top = self.N, 2 * self.N + len(self.pose)
        k, T = out[1].shape
        Jf = np.zeros((k, top + T + N, 10 + N))
        Jf[:, :top, :10] = V[:, :, :10]
        Jf[:, :top, 10:] = V[:, :, 10:] * self.theta_rows[:top]
        self._penalty_rows(rows, out, Jf[:, top:])
        return Jf @ self.M[rows]

    def _top_rows(self, rows, x):
        """The closure at ``x`` and the path and angle rows' derivatives V (K, top, 11): by the ten link
        entries and by the evaluation angle each row reads (``theta_rows``: one φ_i each)."""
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
        V = np.concatenate([dPr * scale, dPi * scale, PENALTY.angle * dzeta[:, self.pose]], axis=1)
        return out, V

    def _assembly(self, out):
        """The assembly penalty rows where some fit's ratio exceeds 1: (the fits with any, their evaluations,
        d (fits, evaluations, 11) by the ten link entries and the evaluation angle, zero where that fit's ratio
        does not exceed 1), or None."""
        f, e, A, w, c, E, F, G, R, ratio, zeta = out
        over = np.abs(ratio) > 1
        if not over.any():
            return None
        fits, sel = np.flatnonzero(over.any(axis=1)), np.flatnonzero(over.any(axis=0))
        kk, tt = np.nonzero(over)  # d|ratio| = sign(ratio) (dG - ratio dR) / R, dR = (E dE + F dF) / R
        la, lb = f[kk, 2:3], f[kk, 9]
        e, w, E, F, ratio, R = e[kk, tt], w[kk, tt], E[kk, tt], F[kk, tt], ratio[kk, tt], R[kk, tt]
        dw = np.zeros((len(kk), 11), dtype=complex)
        dw[:, 0], dw[:, 1], dw[:, 2], dw[:, 10] = 1.0, 1j, e, 1j * la[:, 0] * e
        dw[:, 5], dw[:, 6] = -1.0, -1j
        dc = Residuals.DC
        wc, cc = np.conj(w)[:, None], c[kk]
        dK = np.conj(dw) * cc + wc * dc
        dE, dF = 2 * dK.real, -2 * dK.imag
        dG = -2 * (wc * dw).real - 2 * (np.conj(cc) * dc).real
        dG[:, 9] += 2 * lb
        R1 = np.where(R > 0, R, 1e-300)[:, None]
        dR = (E[:, None] * dE + F[:, None] * dF) / R1
        d = np.zeros((len(fits), len(sel), 11))
        d[np.searchsorted(fits, kk), np.searchsorted(sel, tt)] = \
            (dG - ratio[:, None] * dR) / R1 * (PENALTY.assembly * np.sign(ratio))[:, None]
        return fits, sel, d

    def _penalty_rows(self, rows, out, Jp) -> None:
        """The penalty rows of dr/df (assembly, order, travel) into ``Jp`` (K, T + N, 10 + N), zeros before."""
        N = self.N
        f = out[0]
        T = out[1].shape[1]
        assembly = self._assembly(out)
        if assembly is not None:
            fits, sel, d = assembly
            Jp[fits[:, None], sel, :10] = d[:, :, :10]
            Jp[fits[:, None], sel, 10:] = d[:, :, 10:] * self.theta[sel]
        step = self.step[rows]
        phi = f[:, 10:]
        steps = (step @ phi[:, :, None])[:, :, 0]
        if np.any(steps < 0):
            Jp[:, T:T + N - 1, 10:] = PENALTY.order * (steps < 0)[:, :, None] * step
        travel = phi[:, -1] - phi[:, 0]
        s = np.where(np.abs(travel) > TWO_PI, np.sign(travel) * PENALTY.assembly, 0.0)
        Jp[:, -1, 10], Jp[:, -1, -1] = -s, s


def _rows_by(Hf, gf, V, theta, r) -> None:
    """Add rows of dr/df to J^T J and J^T r (``Hf``, ``gf``, by f): row j of fit k is ``V[k, j, :10]`` by the
    link entries and ``V[k, j, 10] * theta[j]`` by φ, where each row of ``theta`` (shared) is zero but at two
    neighbouring φ_i at most, so that its part of J^T J by φ is tridiagonal."""
    N = theta.shape[1]
    Vl, s = V[:, :, :10], V[:, :, 10]
    VlT = Vl.transpose(0, 2, 1)
    Hf[:, :10, :10] += VlT @ Vl
    cross = (VlT * s[:, None, :]) @ theta
    Hf[:, :10, 10:] += cross
    Hf[:, 10:, :10] += cross.transpose(0, 2, 1)
    s2 = s * s
    at = 10 + np.arange(N)
    Hf[:, at, at] += s2 @ (theta * theta)
    off = s2 @ (theta[:, :-1] * theta[:, 1:])
    Hf[:, at[:-1], at[1:]] += off
    Hf[:, at[1:], at[:-1]] += off
    gf[:, :10] += (VlT @ r[:, :, None])[:, :, 0]
    gf[:, 10:] += (s * r) @ theta


def run_stacked(fits, nfev: int, structured: bool = False) -> None:
    """:meth:`~linkage_lab.refine.fit.Fit.run` of many fits of one problem in one :func:`lm_stack` (those not
    converged or failed).

    Parameters
    ----------
    fits : list of Fit
        Fits of one problem; each is changed in place (``x``, ``cost``, ``converged``, ``failed``).
    nfev : int
        Evaluations allowed to each.
    structured : bool
        :class:`Stack`'s ``structured`` (the normal equations without J).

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
    x, r, conv, failed = lm_stack(Stack(todo, structured), np.array([f.x for f in todo]), nfev,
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
