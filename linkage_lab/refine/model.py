"""The refinement's model: unknowns of an RR-RR four-bar, residuals against the positions, Jacobians.

The unknowns are the pivots, both link lengths and one input angle φ_i per
position, φ_i = φ_1 ± (δ_2 + ... + δ_i), on one assembly sign (one circuit of
a crank). MIC stay exact: a given fixed pivot, crank (length and direction at
position 1) or coupler (the input moving pivot in the moving frame, -1/z1) is
not an unknown. MOC stay exact: a pivot on a line moves only along it, a pivot
at a point stays. The residuals are the coupler point minus each position and
the wrapped angle difference at each pose (path residuals relative to the
positions' RMS radius, angles in radians: the weighting of the ranking score),
and penalties on a step δ_k < 0 (out of input order), on more than one turn,
and wherever the linkage cannot be assembled at or between the φ_i. The
Jacobian is analytic: the coupler angle ζ solves E cos ζ + F sin ζ = G (the
closure equation of :mod:`linkage_lab.fourbar`), so dζ follows by implicit
differentiation. :class:`~linkage_lab.refine.stack.Stack` evaluates many fits of one problem at once.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np

from ..closure import closure, coupler_angle, rr_closure
from ..dyads import Dyad, q_from_dyad
from ..fourbar import FourBar
from ..metrics import wrap_angle
from ..problem import MotionConstraint, Problem
from .budget import PENALTY, TWO_PI

__all__ = ["Model", "Residuals", "closure_terms", "unit_q"]


@dataclass(frozen=True)
class _Affine:
    """A point that may move in an affine subspace: base + sum_k y_k basis_k."""

    base: complex
    basis: tuple[complex, ...]

    @classmethod
    def free(cls, p: complex) -> "_Affine":
        return cls(complex(p), (1.0 + 0j, 1j))

    def fixed_at(self, p: complex) -> "_Affine":
        return _Affine(complex(p), ())

    def on_line(self, line) -> "_Affine":
        L1, L2, L3 = line
        n = complex(L1, L2)
        if not self.basis:
            return self
        if len(self.basis) == 2:
            foot = self.base - (L1 * self.base.real + L2 * self.base.imag + L3) * n
            return _Affine(foot, (1j * n,))
        d = self.basis[0]  # already on a line: the intersection of the two
        denom = L1 * d.real + L2 * d.imag
        if abs(denom) < 1e-12:
            return self
        y = -(L1 * self.base.real + L2 * self.base.imag + L3) / denom
        return _Affine(self.base + y * d, ())

    def value(self, y) -> complex:
        return self.base + sum(c * b for c, b in zip(y, self.basis))


def _constrained(point: complex, constraints, kind: str) -> _Affine:
    """The affine set a pivot may move in under the MOC of one kind ("fixed" or "moving")."""
    a = _Affine.free(point)
    for c in constraints:
        if not c.type.startswith(kind):
            continue
        a = a.fixed_at(complex(*c.point)) if c.type.endswith("_at") else a.on_line(c.line())
    return a


@lru_cache(maxsize=64)
def _columns(bases: tuple, crank_free: bool, N: int, sense: int):
    """M, the lower bounds of x and pinv(M) of :class:`Model` (read-only): one column per unknown."""
    columns: list[np.ndarray] = []
    lower: list[float] = []

    def column(entries: dict, low=-np.inf):
        col = np.zeros(10 + N)
        for k, v in entries.items():
            col[k] = v
        columns.append(col)
        lower.append(low)

    for row, basis in zip((0, 3, 5, 7), bases):
        for b in basis:
            column({row: b.real, row + 1: b.imag})
    if crank_free:
        column({2: 1.0}, 0.0)
        column({10 + k: 1.0 for k in range(N)})  # φ_1 moves every angle
    column({9: 1.0}, 0.0)
    for k in range(1, N):  # the step δ_k from φ_(k-1) to φ_k, along the sense
        column({10 + j: float(sense) for j in range(k, N)}, 0.0)
    M = np.array(columns).T.reshape(10 + N, -1)
    out = (M, np.array(lower), np.linalg.pinv(M))
    for a in out:
        a.setflags(write=False)
    return out


class Model:
    """The unknowns x of a RR-RR four-bar meeting N positions.

    Everything the residuals need is the vector f = c0 + M x of the input fixed
    pivot A0 (2), crank length l_a, input moving pivot a_m (2, moving frame),
    output fixed pivot B0 (2), output moving pivot b_m (2), output length l_b
    and the input angles φ_1..φ_N: affine in x, since MIC fix entries, MOC hold
    pivots to lines or points, and φ_i = φ_1 ± (δ_2 + ... + δ_i).

    Parameters
    ----------
    problem : Problem
        Its MIC and MOC decide which entries are unknowns.
    fourbar : FourBar
        The start (an RR output).
    phi : ndarray (N,)
        The input angles at the positions to start from.
    sign : int
        The assembly sign the start meets the positions on.
    sense : int
        +1 or -1: the way the input turns through the positions (each step δ_k >= 0 along it).

    Attributes
    ----------
    c0, M : ndarray
        f = c0 + M x; M depends only on the constraints (shared, read-only).
    lower : ndarray
        Lower bounds of x (lengths and steps not negative).
    x0 : ndarray
        The unknowns of the start.

    Examples
    --------
    Example 1's mechanism on eight of its coupler points (no pose): four free pivots (8), two lengths, φ_1
    and seven steps are 18 unknowns, and the start gives back its four-bar and its angles.

    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> from linkage_lab.problem import Position
    >>> fb = example1_mechanism()
    >>> phi = np.linspace(0.2, 2.6, 8)
    >>> p = Problem(tuple(Position(z.real, z.imag) for z in fb.coupler_pose(phi, 1)[0]))
    >>> model = Model(p, fb, phi, 1, 1)
    >>> len(model.x0), bool(np.allclose(model.full(model.x0)[10:], phi))
    (18, True)
    """

    def __init__(self, problem: Problem, fourbar: FourBar, phi: np.ndarray, sign: int, sense: int):
        mic = problem.mixed_constraints
        mocs: tuple[MotionConstraint, ...] = problem.motion_constraints
        i, o = fourbar.input, fourbar.output
        N = len(phi)
        self.sign, self.sense, self.N = sign, sense, N
        pivots = [(0, _Affine(-mic.z2, ()) if mic.z2 is not None else _constrained(i.fixed_pivot, mocs, "fixed")),
                  (3, _Affine(-1 / mic.z1, ()) if mic.z1 is not None else _constrained(i.moving_pivot, mocs, "moving")),
                  (5, _constrained(o.fixed_pivot, mocs, "fixed")),
                  (7, _constrained(o.moving_pivot, mocs, "moving"))]
        c0 = np.zeros(10 + N)
        for row, a in pivots:
            c0[row], c0[row + 1] = a.base.real, a.base.imag
        if mic.z3 is not None:
            c0[2] = abs(mic.z3)
            c0[10:] = float(np.angle(-mic.z3))
        # M and the bounds depend on the constraints only (the bases, not where the pivots are)
        self.M, self.lower, pinv = _columns(tuple(a.basis for _, a in pivots), mic.z3 is None, N, sense)
        self.c0 = c0
        start = np.concatenate([[i.fixed_pivot.real, i.fixed_pivot.imag, i.length, i.moving_pivot.real,
                                 i.moving_pivot.imag, o.fixed_pivot.real, o.fixed_pivot.imag, o.moving_pivot.real,
                                 o.moving_pivot.imag, o.length],
                                phi[0] + sense * np.concatenate([[0.0], np.cumsum(np.maximum(sense * np.diff(phi), 0))])])
        if problem.m:  # the least-squares solution by the cached pseudo-inverse
            x0 = pinv @ (start - c0)
        else:  # pure path synthesis: lstsq, as its (chaotic) refinement was tuned with
            x0, *_ = np.linalg.lstsq(self.M, start - c0, rcond=None)
        self.x0 = np.maximum(x0, self.lower)

    def full(self, x) -> np.ndarray:
        """The full vector f = c0 + M x: (A0, l_a, a_m, B0, b_m, l_b, φ_1..φ_N), 10 + N entries.

        Parameters
        ----------
        x : ndarray
            The unknowns.

        Returns
        -------
        ndarray (10 + N,)

        Examples
        --------
        >>> from linkage_lab.mechanisms import example1_mechanism
        >>> from linkage_lab.problem import Position
        >>> fb = example1_mechanism()
        >>> phi = np.linspace(0.2, 2.6, 8)
        >>> p = Problem(tuple(Position(z.real, z.imag) for z in fb.coupler_pose(phi, 1)[0]))
        >>> model = Model(p, fb, phi, 1, 1)
        >>> f = model.full(model.x0)
        >>> complex(f[0], f[1]) == fb.input.fixed_pivot, bool(np.isclose(f[2], fb.input.length))
        (True, True)
        """
        return self.c0 + self.M @ x

    def fourbar(self, x) -> FourBar:
        """The RR-RR four-bar of the unknowns x (a negative length is the same link turned by π).

        Parameters
        ----------
        x : ndarray
            The unknowns.

        Returns
        -------
        FourBar

        Examples
        --------
        >>> from linkage_lab.mechanisms import example1_mechanism
        >>> from linkage_lab.problem import Position
        >>> fb = example1_mechanism()
        >>> phi = np.linspace(0.2, 2.6, 8)
        >>> p = Problem(tuple(Position(z.real, z.imag) for z in fb.coupler_pose(phi, 1)[0]))
        >>> model = Model(p, fb, phi, 1, 1)
        >>> new = model.fourbar(model.x0)
        >>> bool(np.allclose(new.coupler_pose(phi, 1)[0], fb.coupler_pose(phi, 1)[0]))
        True
        """
        f = self.full(x)
        # a negative length is the same link turned by π
        d1 = Dyad("RR", None, complex(f[0], f[1]), complex(f[3], f[4]), abs(float(f[2])))
        d2 = Dyad("RR", None, complex(f[5], f[6]), complex(f[7], f[8]), abs(float(f[9])))
        return FourBar(replace(d1, q=unit_q(q_from_dyad(d1))), replace(d2, q=unit_q(q_from_dyad(d2))))


def unit_q(q):
    """The dyad's quaternion q scaled to unit length (the form :class:`~linkage_lab.dyads.Dyad` keeps).

    Parameters
    ----------
    q : ndarray (4,)

    Returns
    -------
    ndarray (4,)

    Examples
    --------
    >>> unit_q(np.array([3.0, 0.0, 4.0, 0.0])).tolist()
    [0.6, 0.0, 0.8, 0.0]
    """
    return q / np.linalg.norm(q)


@lru_cache(maxsize=64)
def _evaluation_rows(N: int, pose: tuple, sense: int):
    """Θ, the evaluation each residual row reads, its rows of Θ and the step matrix of :class:`Residuals`
    (read-only, shared by every fit of a shape)."""
    # the evaluation angles θ = Θ φ: the φ_i, then three between each φ_k and φ_(k+1)
    u = Residuals.BETWEEN
    theta = np.zeros((N + 3 * (N - 1), N))
    theta[np.arange(N), np.arange(N)] = 1.0
    rows = N + np.arange(3 * (N - 1))
    k = np.repeat(np.arange(N - 1), 3)
    theta[rows, k] = np.tile(1 - u, N - 1)
    theta[rows, k + 1] = np.tile(u, N - 1)
    # the evaluation each residual row of the first five blocks reads, and its φ weights
    at = np.arange(N)
    rows_of = np.concatenate([at, at, np.array(pose, dtype=int), np.arange(len(theta))])
    theta_rows = theta[rows_of]
    step = np.zeros((N - 1, N))
    step[np.arange(N - 1), np.arange(N - 1)] = -sense
    step[np.arange(N - 1), np.arange(1, N)] = sense  # sense (φ_(k+1) - φ_k) = step @ φ
    out = (theta, rows_of, theta_rows, step)
    for a in out:
        a.setflags(write=False)
    return out


def closure_terms(A0, la, B0, lb, c, e, sign):
    """The closure of an RR-RR four-bar at input phasors e = e^{jθ} (arrays broadcast; see
    :meth:`Residuals.jacobian`): A = A0 + l_a e, w = A - B0, E, F, G of :func:`~linkage_lab.closure.closure`
    (E + jF = 2 w conj(c), G = l_b² - |c|² - |w|²), R = √(E² + F²), G / R and the coupler angle ζ on
    assembly ``sign`` (:func:`~linkage_lab.closure.coupler_angle`).

    Parameters
    ----------
    A0, B0 : complex or array
        The fixed pivots.
    la, lb : float or array
        The input and output link lengths.
    c : complex or array
        b_m - a_m, the coupler's side between the moving pivots in the moving frame.
    e : complex or array
        e^{jθ} at the input angles θ.
    sign : int or array
        The assembly sign.

    Returns
    -------
    A, w, E, F, G, R, ratio, zeta : arrays

    Examples
    --------
    Example 1's mechanism: G / R is within [-1, 1] where it assembles, and ζ is its coupler angle.

    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> fb = example1_mechanism()
    >>> i, o = fb.input, fb.output
    >>> phi = np.array([0.3, 1.2])
    >>> *_, ratio, zeta = closure_terms(i.fixed_pivot, i.length, o.fixed_pivot, o.length,
    ...                                 o.moving_pivot - i.moving_pivot, np.exp(1j * phi), 1)
    >>> bool(np.all(np.abs(ratio) <= 1)), bool(np.allclose(np.exp(1j * zeta), np.exp(1j * fb.coupler_pose(phi, 1)[1])))
    (True, True)
    """
    A = A0 + la * e
    w = A - B0
    E, F, G = closure(rr_closure(A0, la, None, B0, c, lb), A)
    R = np.hypot(E, F)
    ratio = G / np.where(R > 0, R, 1e-300)
    return A, w, E, F, G, R, ratio, coupler_angle(E, F, G, sign, R)


class Residuals:
    """The residuals of :func:`refine_linkage` and their analytic Jacobian, functions of the full vector f.

    ``f`` is :meth:`Model.full` (A0, l_a, a_m, B0, b_m, l_b, φ_1..φ_N). The rows
    are, in order: the coupler point minus each position (real parts, then
    imaginary; times the IRLS ``weights``, relative to ``size``), the wrapped
    angle error at each pose, the assembly penalty at each φ_i and at three
    angles between each φ_k and φ_(k+1), the order penalty on each step, and the
    travel penalty on more than one turn.

    Parameters
    ----------
    problem : Problem
        The positions and poses.
    size : float
        The positions' RMS radius (path residuals are relative to it).
    sign : int
        The assembly sign of the coupler angle.
    sense : int
        +1 or -1, as :class:`Model`'s.

    Attributes
    ----------
    weights : ndarray (N,)
        IRLS weights of the path rows (1 until :meth:`Fit.reweight
        <linkage_lab.refine.fit.Fit.reweight>`).

    Examples
    --------
    The start of :class:`Model`'s example meets its points: every residual row is zero (2N path rows, no
    pose, assembly rows at N + 3(N - 1) angles, N - 1 order rows and one travel row: 53 for N = 8).

    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> from linkage_lab.problem import Position
    >>> fb = example1_mechanism()
    >>> phi = np.linspace(0.2, 2.6, 8)
    >>> p = Problem(tuple(Position(z.real, z.imag) for z in fb.coupler_pose(phi, 1)[0]))
    >>> model = Model(p, fb, phi, 1, 1)
    >>> res = Residuals(p, 1.0, 1, 1)
    >>> r = res(model.full(model.x0))
    >>> len(r), bool(np.abs(r).max() < 1e-12)
    (53, True)
    """

    BETWEEN = np.array([0.25, 0.5, 0.75])
    # derivatives of c = b_m - a_m and of a_m by the ten link entries (and θ, column 10)
    DC = np.array([0, 0, 0, -1, -1j, 0, 0, 1, 1j, 0, 0], dtype=complex)
    DAM = np.array([0, 0, 0, 1, 1j, 0, 0, 0, 0, 0, 0], dtype=complex)

    def __init__(self, problem: Problem, size: float, sign: int, sense: int):
        z = problem.z
        N = len(z)
        self.z, self.N, self.size, self.sign, self.sense = z, N, size, sign, sense
        self.pose = np.flatnonzero(problem.pose_mask)
        self.angles = problem.angles[self.pose]
        self.weights = np.ones(N)
        self._last = None  # (f, closure at f) of the last evaluation
        self._dc, self._dam = self.DC, self.DAM
        self.theta, self.rows_of, self.theta_rows, self.step = _evaluation_rows(N, tuple(self.pose.tolist()), sense)

    def _closure(self, f, theta):
        """e^{jθ}, A, w, c, E, F, G, R = √(E² + F²), G / R and ζ at the angles θ (see :meth:`jacobian`)."""
        A0, am, B0, bm = complex(f[0], f[1]), complex(f[3], f[4]), complex(f[5], f[6]), complex(f[7], f[8])
        e = np.exp(1j * theta)
        c = bm - am
        A, w, E, F, G, R, ratio, zeta = closure_terms(A0, f[2], B0, f[9], c, e, self.sign)
        return e, A, w, c, E, F, G, R, ratio, zeta

    def _closure_at(self, f):
        """:meth:`_closure` at the evaluation angles of ``f``, the last one kept
        (:func:`levenberg_marquardt` asks for the Jacobian where it has just evaluated the residuals)."""
        last = self._last
        if last is not None and np.array_equal(last[0], f):
            return last[1]
        out = self._closure(f, self.theta @ f[10:])
        self._last = (f.copy(), out)
        return out

    def __call__(self, f) -> np.ndarray:
        N = self.N
        phi = f[10:]
        e, A, w, c, E, F, G, R, ratio, zeta = self._closure_at(f)
        am = complex(f[3], f[4])
        d = self.weights * (A[:N] - am * np.exp(1j * zeta[:N]) - self.z) / self.size
        steps = self.step @ phi
        return np.concatenate([d.real, d.imag, PENALTY.angle * wrap_angle(zeta[self.pose] - self.angles),
                               PENALTY.assembly * np.maximum(np.abs(ratio) - 1, 0),
                               PENALTY.order * np.minimum(steps, 0),
                               [PENALTY.assembly * max(abs(phi[-1] - phi[0]) - TWO_PI, 0.0)]])

    def jacobian(self, f) -> np.ndarray:
        """dr/df, analytic: the coupler angle by implicit differentiation of E cos ζ + F sin ζ = G.

        With A = A0 + l_a e^{jθ}, w = A - B0, c = b_m - a_m, K = conj(w) c,
        E = 2 Re K, F = -2 Im K and G = l_b² - |w|² - |c|²; where the linkage
        assembles, dζ = (dG - cos ζ dE - sin ζ dF) / (F cos ζ - E sin ζ), and
        where the ratio G / √(E² + F²) is clipped, ζ = atan2(F, E) ± const.
        The coupler point is P = A - a_m e^{jζ}, dP = dA - e^{jζ} (da_m + j a_m dζ).

        Parameters
        ----------
        f : ndarray (10 + N,)
            :meth:`Model.full` of the unknowns.

        Returns
        -------
        ndarray (residuals, 10 + N)

        Examples
        --------
        Against central differences, at a start 0.05 off the exact crank length:

        >>> from linkage_lab.mechanisms import example1_mechanism
        >>> from linkage_lab.problem import Position
        >>> fb = example1_mechanism()
        >>> phi = np.linspace(0.2, 2.6, 8)
        >>> p = Problem(tuple(Position(z.real, z.imag) for z in fb.coupler_pose(phi, 1)[0]))
        >>> model = Model(p, fb, phi, 1, 1)
        >>> res = Residuals(p, 1.0, 1, 1)
        >>> f = model.full(model.x0) + 0.05 * (np.arange(18) == 2)
        >>> h = 1e-6 * np.eye(18)
        >>> numeric = np.array([(res(f + d) - res(f - d)) / 2e-6 for d in h]).T
        >>> bool(np.allclose(res.jacobian(f), numeric, atol=1e-6))
        True
        """
        N = self.N
        phi = f[10:]
        e, A, w, c, E, F, G, R, ratio, zeta = self._closure_at(f)
        am = complex(f[3], f[4])
        la, lb = f[2], f[9]
        T = len(e)
        over = np.flatnonzero(np.abs(ratio) > 1)  # evaluations where the assembly penalty acts
        extra = over[over >= N]
        sel = np.concatenate([np.arange(N), extra]) if len(extra) else slice(0, N)  # the rows differentiated
        e, w, E, F, ratio_s = e[sel], w[sel], E[sel, None], F[sel, None], ratio[sel]
        Rs = np.where(R[sel] > 0, R[sel], 1e-300)[:, None]
        n = len(e)
        # derivatives of A, w (n, 11) and c, a_m (11,) by the ten link entries and θ (column 10)
        dA = np.zeros((n, 11), dtype=complex)
        dA[:, 0], dA[:, 1], dA[:, 2], dA[:, 10] = 1.0, 1j, e, 1j * la * e
        dw = dA.copy()
        dw[:, 5], dw[:, 6] = -1.0, -1j
        wc = np.conj(w)[:, None]
        dK = np.conj(dw) * c + wc * self._dc
        dE, dF = 2 * dK.real, -2 * dK.imag
        dG = -2 * (wc * dw).real - 2 * (np.conj(c) * self._dc).real
        dG[:, 9] += 2 * lb
        # the coupler angle at the positions (the first N rows)
        En, Fn, Rn, dEn, dFn, dGn = E[:N], F[:N], Rs[:N], dE[:N], dF[:N], dG[:N]
        cz, sz = np.cos(zeta[:N])[:, None], np.sin(zeta[:N])[:, None]
        dzeta = (En * dFn - Fn * dEn) / (Rn * Rn)  # where the ratio is clipped: d atan2(F, E)
        np.divide(dGn - cz * dEn - sz * dFn, Fn * cz - En * sz, out=dzeta, where=(np.abs(ratio_s[:N]) < 1)[:, None])
        dP = dA[:N] - (cz + 1j * sz) * (self._dam + 1j * am * dzeta)
        dP *= (self.weights / self.size)[:, None]
        top = 2 * N + len(self.pose)  # the path and angle rows; then the assembly rows
        J = np.zeros((top + T + N, 10 + N))
        V = np.concatenate([dP.real, dP.imag, PENALTY.angle * dzeta[self.pose]])  # (top, 11)
        J[:top, :10] = V[:, :10]
        J[:top, 10:] = V[:, 10:] * self.theta_rows[:top]
        if len(over):  # d|ratio| = sign(ratio) (dG - ratio dR) / R, dR = (E dE + F dF) / R
            k = np.where(over < N, over, N + np.searchsorted(extra, over))  # their rows among sel
            Eo, Fo, Ro, ro = E[k], F[k], Rs[k], ratio_s[k, None]
            dR = (Eo * dE[k] + Fo * dF[k]) / Ro
            d = (dG[k] - ro * dR) / Ro * (PENALTY.assembly * np.sign(ro))
            J[top + over, :10] = d[:, :10]
            J[top + over, 10:] = d[:, 10:] * self.theta[over]
        steps = self.step @ phi
        if np.any(steps < 0):
            J[top + T:top + T + N - 1, 10:] = PENALTY.order * (steps < 0)[:, None] * self.step
        travel = phi[-1] - phi[0]
        if abs(travel) > TWO_PI:
            J[-1, 10], J[-1, -1] = -np.sign(travel) * PENALTY.assembly, np.sign(travel) * PENALTY.assembly
        return J
