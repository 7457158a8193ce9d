"""The path-orientation relation and the mixed synthesis parameters (Eqs. 10-17).

For a four-bar whose coupler point traces P(t) = sum_k P_k exp(j k ω t), the
orientation of the moving frame obeys (Eq. 16)

    exp(j ζ(t)) = z1 (z2 + z3 exp(j ω t) + P(t))

with the mixed synthesis parameters (MSP, Eqs. 13-15)

    z1 = exp(j(δ - α)) / r,   z2 = -(x0 + j y0),   z3 = -l2 exp(j(θ1 + φ0)).

Read geometrically (notes, sec. 3), z2 + z3 exp(jωt) + P(t) = P(t) - A(t) is
the vector from the input link's moving pivot A to the coupler point, of
constant length r = 1 / |z1|.

At the m poses, Eq. 17 is linear in (z1 z2, z1 z3, z1); each mixed constraint
(MIC) fixes one of z1, z2, z3. With more equations than unknowns it is solved in
the least-squares sense: complex least squares, equivalent to the real K1
formulation of Eqs. 24-25. With no poses (pure path synthesis) z2 and z3 are
chosen so that |P(t) + z2 + z3 exp(jωt)| is as constant as possible.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import UnderconstrainedError
from ._kernels.moments import normal_map
from .fourier import TaskCurve, lstsq
from .problem import MixedConstraints

__all__ = ["MSP", "eq16_rhs", "eq17_system", "msp_from_unknowns", "solve_msp", "lm_batch", "ESCAPE", "path_msp"]


@dataclass(frozen=True)
class MSP:
    """Mixed synthesis parameters z1, z2, z3 (Eqs. 13-15) and how they were found.

    Attributes
    ----------
    z1, z2, z3 : complex
        exp(j(δ-α))/r, minus the input fixed pivot, minus the crank vector at t = 0.
    case : str
        "over-constrained", "fully constrained" (Eq. 17 solved exactly) or
        "path" (pure path synthesis, no poses).
    residual : float
        RMS of |exp(jζ_i) - z1(z2 + z3 e_i + P_i)| over the poses; for pure path
        synthesis the RMS relative spread of |P(t) - A(t)| over the task curve.

    Examples
    --------
    >>> msp = MSP(0.5 + 0j, -1 + 0j, -2 + 0j, "fully constrained")
    >>> msp.fixed_pivot, msp.r
    ((1-0j), 2.0)
    """

    z1: complex
    z2: complex
    z3: complex
    case: str
    residual: float = 0.0

    @property
    def fixed_pivot(self) -> complex:
        """The input link's fixed pivot A0 = -z2."""
        return -self.z2

    @property
    def r(self) -> float:
        """Distance from the input moving pivot to the coupler point, 1 / |z1|."""
        return 1.0 / abs(self.z1)

    def bracket(self, curve: TaskCurve, t) -> np.ndarray:
        """z2 + z3 exp(jωt) + P(t): the vector A(t) -> P(t) (Eq. 16).

        Parameters
        ----------
        curve : TaskCurve
        t : array
            Parameters.

        Returns
        -------
        complex ndarray
        """
        t = np.asarray(t, dtype=float)
        e = curve.crank() if t is curve.t else np.exp(1j * curve.omega * t)
        return self.z2 + self.z3 * e + curve(t)

    def orientation(self, curve: TaskCurve, t) -> tuple[np.ndarray, np.ndarray]:
        """Orientation ζ(t) = arg of Eq. 16, and the modulus of its right-hand side.

        The modulus is 1 for data a four-bar can meet exactly; its spread is a
        measure of how compatible the data are with the relation.

        Parameters
        ----------
        curve : TaskCurve
        t : array
            Parameters.

        Returns
        -------
        zeta, modulus : ndarray
        """
        t = np.asarray(t, dtype=float)
        e = curve.crank() if t is curve.t else np.exp(1j * curve.omega * t)
        rhs = eq16_rhs(self.z1, self.z2, self.z3, e, curve(t))
        return np.angle(rhs), np.abs(rhs)


def eq16_rhs(z1, z2, z3, e, P):
    """The right-hand side of Eq. 16, z1 (z2 + z3 e + P), with leading batch axes.

    Its argument is the orientation ζ of the coupler at each position, its
    modulus 1 for data a four-bar can meet exactly.

    Parameters
    ----------
    z1, z2, z3 : complex or array (..., 1)
        The MSP.
    e : array of complex (..., N)
        exp(jωt_i), the crank's turn.
    P : array of complex (..., N)
        The task curve at t_i.

    Returns
    -------
    ndarray of complex (..., N)

    Examples
    --------
    >>> eq16_rhs(0.5, 0j, 1 + 0j, np.array([1j]), np.array([1 + 0j])).tolist()
    [(0.5+0.5j)]
    """
    return z1 * (z2 + z3 * e + P)


def eq17_system(e, P, E, mic: MixedConstraints = MixedConstraints()):
    """Eq. 17 at the poses, exp(jζ_i) = z1 z2 + z1 z3 e_i + z1 P_i, as a linear system M w = rhs, with leading batch axes.

    The unknowns are w1 = z1 z2, w2 = z1 z3 and w3 = z1; each MIC substitutes
    its z (a given z1 divides nothing: w1 = z1 z2 and w2 = z1 z3 stay linear).

    Parameters
    ----------
    e : array of complex (..., m)
        exp(jωt_i) at the poses.
    P : array of complex (..., m)
        The task curve at the poses.
    E : array of complex (..., m)
        exp(jζ_i), the poses' orientations.
    mic : MixedConstraints
        Known z1, z2 and/or z3.

    Returns
    -------
    M : ndarray of complex (..., m, u)
    rhs : ndarray of complex (..., m)
    names : tuple of str
        The unknowns of M's columns, out of "w1", "w2", "w3".

    Examples
    --------
    >>> M, rhs, names = eq17_system(np.array([1j, -1 + 0j]), np.array([2 + 0j, 3j]), np.array([1 + 0j, 1j]))
    >>> M.shape, names
    ((2, 3), ('w1', 'w2', 'w3'))
    """
    z1, z2, z3 = mic.z1, mic.z2, mic.z3
    columns, names = [], []
    if z1 is not None:
        rhs = E - z1 * P
        if z2 is None:
            columns.append(np.ones_like(e)); names.append("w1")
        else:
            rhs = rhs - z1 * z2
        if z3 is None:
            columns.append(e); names.append("w2")
        else:
            rhs = rhs - z1 * z3 * e
    else:
        rhs = E
        c3 = P
        if z2 is None:
            columns.append(np.ones_like(e)); names.append("w1")
        else:
            c3 = c3 + z2
        if z3 is None:
            columns.append(e); names.append("w2")
        else:
            c3 = c3 + z3 * e
        columns.append(c3); names.append("w3")
    M = np.empty(np.shape(e) + (len(columns),), dtype=complex)
    for j, column in enumerate(columns):
        M[..., j] = column
    return M, rhs, tuple(names)


def msp_from_unknowns(w, names, mic: MixedConstraints = MixedConstraints()):
    """z1, z2, z3 from the solution w of :func:`eq17_system` (z1 = w3, z2 = w1 / z1, z3 = w2 / z1), with batch axes.

    Parameters
    ----------
    w : array of complex (..., u)
    names : tuple of str
        Of :func:`eq17_system`.
    mic : MixedConstraints
        The MIC the system was built with.

    Returns
    -------
    z1, z2, z3 : complex (one problem) or complex arrays (...)
    ok : bool or bool array (...)
        |z1| >= 1e-12 (a finite coupler distance r = 1 / |z1|); z2, z3 are
        divided by 1 where it is not.

    Examples
    --------
    >>> z1, z2, z3, ok = msp_from_unknowns(np.array([1 + 0j, 2j, 0.5 + 0j]), ("w1", "w2", "w3"))
    >>> complex(z1), complex(z2), complex(z3), bool(ok)
    ((0.5+0j), (2+0j), 4j, True)
    """
    w = np.asarray(w)
    if w.ndim == 1:  # one problem: three complex numbers, in Python's arithmetic (numpy's per call is many times it)
        sol = dict(zip(names, w.tolist()))
        z1 = sol["w3"] if mic.z1 is None else complex(mic.z1)
        ok = abs(z1) >= 1e-12
        safe = z1 if ok else 1.0
    else:
        sol = {name: w[..., i] for i, name in enumerate(names)}
        z1 = sol["w3"] if mic.z1 is None else np.asarray(complex(mic.z1))
        ok = np.abs(z1) >= 1e-12
        safe = np.where(ok, z1, 1.0)
    z2 = sol["w1"] / safe if mic.z2 is None else complex(mic.z2)
    z3 = sol["w2"] / safe if mic.z3 is None else complex(mic.z3)
    return z1, z2, z3, ok


def solve_msp(curve: TaskCurve, pose_index, pose_angles, mic: MixedConstraints = MixedConstraints()) -> MSP:
    """MSP from the poses by Eq. 17, with the MIC substituted (:func:`eq17_system`), for one problem.

    Parameters
    ----------
    curve : TaskCurve
        Fitted task curve; its ``t`` gives each position's parameter.
    pose_index : array of int
        Which positions are poses.
    pose_angles : array
        Their orientations ζ (radians).
    mic : MixedConstraints
        Known z1, z2 and/or z3.

    Returns
    -------
    MSP
        Least-squares where the poses are more than the unknowns ("over-constrained").

    Raises
    ------
    UnderconstrainedError
        When fewer poses are given than unknown MSP remain, or z1 = 0.

    Examples
    --------
    The relation is exact for a circle traced by a crank with the frame along it:

    >>> from linkage_lab.fourier import fit_task_curve
    >>> t = np.array([0, .15, .3, .45, .6, .75])
    >>> z = 1 + 2 * np.exp(2j * np.pi * t)
    >>> c = fit_task_curve(z, t=t, t_max=.75)
    >>> msp = solve_msp(c, [0, 2, 4], 2 * np.pi * t[[0, 2, 4]] + 0.3)
    >>> msp.case, round(msp.residual, 9)
    ('fully constrained', 0.0)
    """
    pose_index = np.asarray(pose_index, dtype=int)
    E = np.exp(1j * np.asarray(pose_angles, dtype=float))
    e = curve.crank(pose_index)
    P = curve.basis[pose_index] @ curve.T if curve.basis is not None else curve(curve.t[pose_index])
    M, rhs, names = eq17_system(e, P, E, mic)
    unknowns, m = len(names), len(pose_index)
    if m < unknowns:
        raise UnderconstrainedError(
            f"{m} pose(s) leave {unknowns} unknown mixed synthesis parameter(s) of Eq. 17: "
            f"add {unknowns - m} mixed constraint(s) (fixed pivot, crank or coupler)",
            m=m, n=len(curve.t) - m, needs={"mixed": unknowns - m})
    if unknowns:
        sol = lstsq(M, rhs)
        r = M @ sol - rhs
        residual = math.sqrt(np.vdot(r, r).real / m)
    else:
        sol = np.zeros(0, dtype=complex)
        residual = float(np.sqrt(np.mean(np.abs(E - mic.z1 * (mic.z2 + mic.z3 * e + P)) ** 2)))
    z1, z2, z3, ok = msp_from_unknowns(sol, names, mic)
    if mic.z1 is None and not ok:
        raise UnderconstrainedError("Eq. 17 gives z1 = 0 (coupler distance r infinite): the poses' orientations are "
                                    "incompatible with the path; check the angles or add a coupler constraint",
                                    m=m, n=len(curve.t) - m)
    case = "over-constrained" if m > unknowns else "fully constrained"
    return MSP(complex(z1), complex(z2), complex(z3), case, residual)


def lm_batch(fun, x0, max_iter: int = 400, xtol: float = 1e-12, ftol: float = 1e-12, escaped=None):
    """Levenberg-Marquardt on a stack of independent least-squares problems at once.

    ``fun(x)`` maps starts x of shape (S, k) to residuals f (S, N) and the
    normal equations of their Jacobian J: A = J^T J (S, k, k) and g = J^T f
    (S, k), finite wherever f is. Every start takes its own damped Gauss-Newton step
    (J^T J + λ I) δ = -J^T f from one stacked solve; a step is kept when it
    lowers |f|^2, and λ follows the gain ratio (Nielsen's rule). A start stops
    when its step or its relative decrease of |f|^2 falls below the
    tolerances, or when no step helps any more, or when ``escaped(x)`` (a
    mask of the starts) says it has left the region of interest; the others
    go on.

    The damping λ I, unlike a per-variable scaling, turns with the variables,
    so the minima reached are independent of how the problem is rotated.

    Parameters
    ----------
    fun : callable
        ``fun(x) -> (f, A, g)`` as above.
    x0 : array (S, k)
        The starts.
    max_iter : int
        Steps tried per start.
    xtol, ftol : float
        Relative step and decrease at which a start has converged.
    escaped : callable, optional
        ``escaped(x) -> bool array (S,)``: starts to stop where they are.

    Returns
    -------
    x : (S, k) array
        Where each start stopped: its minimum, unless it ran off or used up ``max_iter``.
    f : (S, N) array
        Their residuals.

    Examples
    --------
    Two starts of the Rosenbrock problem f = (10 (x2 - x1^2), 1 - x1):

    >>> def fun(x):
    ...     f = np.stack([10 * (x[:, 1] - x[:, 0] ** 2), 1 - x[:, 0]], axis=1)
    ...     J = np.zeros((len(x), 2, 2))
    ...     J[:, 0, 0], J[:, 0, 1], J[:, 1, 0] = -20 * x[:, 0], 10, -1
    ...     return f, J.transpose(0, 2, 1) @ J, np.einsum("sni,sn->si", J, f)
    >>> x, f = lm_batch(fun, np.array([[-1.2, 1.0], [3.0, -2.0]]))
    >>> x.round(9).tolist()
    [[1.0, 1.0], [1.0, 1.0]]
    """
    x_out = np.array(x0, dtype=float)
    f, A, g = fun(x_out)
    f_out = f.copy()
    eye = np.eye(x_out.shape[1])
    # the working set: starts still moving, with their x, f, |f|^2, J^T J, J^T f, λ and ν
    ss = np.einsum("sn,sn->s", f, f)
    idx = np.flatnonzero(np.isfinite(ss))
    x, f, A, g, ss = x_out[idx], f[idx], A[idx], g[idx], ss[idx]
    floor = 1e-12 * np.einsum("skk->s", A)  # keeps A + λI invertible
    lam = 1e-3 * np.diagonal(A, axis1=1, axis2=2).max(axis=1, initial=0.0)
    nu = np.full(len(idx), 2.0)
    for _ in range(max_iter):
        if not len(idx):
            break
        damp = np.maximum(lam, floor)
        step = np.linalg.solve(A + damp[:, None, None] * eye, g[:, :, None])[:, :, 0]  # minus the LM step
        x_new = x - step
        f_new, A_new, g_new = fun(x_new)
        ss_new = np.einsum("sn,sn->s", f_new, f_new)
        actual = ss - ss_new  # the decrease of |f|^2, and its prediction by the linear model
        predicted = np.einsum("sk,sk->s", step, damp[:, None] * step + g)  # > 0 unless the step is 0
        ok = actual > 0  # False for a NaN
        rho = actual / np.maximum(predicted, 1e-300)
        lam = np.where(ok, damp * np.maximum(1 / 3, 1 - (2 * rho - 1) ** 3), damp * nu)
        nu = np.where(ok, 2.0, 2 * nu)
        done = ((np.einsum("sk,sk->s", step, step) <= (xtol * (np.sqrt(np.einsum("sk,sk->s", x, x)) + xtol)) ** 2)
                | (np.maximum(np.abs(actual), predicted) <= ftol * ss))
        if ok.all():
            x, f, ss, A, g = x_new, f_new, ss_new, A_new, g_new
        else:
            x, f, ss = np.where(ok[:, None], x_new, x), np.where(ok[:, None], f_new, f), np.where(ok, ss_new, ss)
            A, g = np.where(ok[:, None, None], A_new, A), np.where(ok[:, None], g_new, g)
        if escaped is not None:
            done |= escaped(x)
        if done.any():
            x_out[idx[done]], f_out[idx[done]] = x[done], f[done]
            go = ~done
            idx, x, f, ss, A, g, lam, nu, floor = (idx[go], x[go], f[go], ss[go], A[go], g[go], lam[go], nu[go],
                                                   floor[go])
    x_out[idx], f_out[idx] = x, f
    return x_out, f_out


ESCAPE = 50.0  # starts whose fixed pivot or radius runs past this many sizes are rejected


def path_msp(curve: TaskCurve, mic: MixedConstraints = MixedConstraints(), samples: int = 64,
             keep: int = 3) -> list[MSP]:
    """MSP for pure path synthesis: make |P(t) + z2 + z3 exp(jωt)| constant.

    With no poses, Eq. 16 only says that the bracket z2 + z3 exp(jωt) + P(t),
    the vector A(t) -> P(t), has the constant length r = 1 / |z1|. The four
    real unknowns of z2 and z3 (fewer when a MIC fixes one) and the radius r
    are fitted by nonlinear least squares over ``samples`` points of the task
    curve, all starts at once (:func:`lm_batch`): an algebraic start (the
    squared relation made linear by treating z2 conj(z3) as an unknown) and a
    ring of 24 starts around the curve. Distinct local minima are returned,
    best first, at most ``keep``: each is a different choice of input link.
    z1 = 1 / r; its phase is free and set to zero (or to the phase of a given
    z1), so orientations are measured from the direction A -> P. Minima with
    the fixed pivot or r farther than 50 sizes of the curve are rejected.

    The fit is done with the curve centred and scaled to unit RMS size, and
    the ring turns with the curve, so the minima do not depend on where the
    problem is placed.

    Parameters
    ----------
    curve : TaskCurve
    mic : MixedConstraints
        Known z1, z2 and/or z3.
    samples : int
        Task-curve points the constant length is fitted at.
    keep : int
        At most this many distinct minima returned.

    Returns
    -------
    list of MSP
        Best first (by residual).

    Examples
    --------
    A point held at distance 2 from a turning crank gives back a constant radius:

    >>> from linkage_lab.fourier import fit_task_curve
    >>> t = np.linspace(0, 0.9, 10)
    >>> A = 1j + 0.5 * np.exp(2j * np.pi * t)
    >>> P = A + 2 * np.exp(0.3j * np.sin(2 * np.pi * t))
    >>> best = path_msp(fit_task_curve(P, t=t, t_max=0.9))[0]
    >>> best.residual < 1e-3
    True
    """
    t = np.linspace(0.0, curve.t_max, samples)
    P = curve(t)
    e = np.exp(1j * curve.omega * t)
    center = P.mean()
    size = np.sqrt(np.mean(np.abs(P - center) ** 2))
    Q = (P - center) / size  # the curve in units of its size, about its centre
    # The unknowns X = (Re z2, Im z2, Re z3, Im z3, r) in those units; a MIC fixes some of them.
    # The bracket w = Q + z2 + z3 e is affine in the free ones among the first four: w = W0 + x @ B.
    fixed = np.full(5, np.nan)
    if mic.z2 is not None:
        z2f = (mic.z2 + center) / size
        fixed[:2] = z2f.real, z2f.imag
    if mic.z3 is not None:
        fixed[2:4] = mic.z3.real / size, mic.z3.imag / size
    if mic.z1 is not None:
        fixed[4] = 1.0 / abs(mic.z1) / size
    free = np.isnan(fixed)
    B = np.stack([np.ones_like(e), 1j * np.ones_like(e), e, 1j * e])  # dw / d(Re z2, Im z2, Re z3, Im z3)
    W0 = Q + np.nan_to_num(fixed[:4]) @ B
    Bz = B[free[:4]]
    kz, r_free, k = len(Bz), bool(free[4]), int(free.sum())
    # J^T J = Re([u^2, u] @ Mc) + c and J^T f = (Re(f u @ Bz^T), -sum f), for the free unknowns: real products
    # of the interleaved real and imaginary parts of [u^2, u] with M and of [f u, f] with G
    Mc, c = normal_map(e)
    sel = np.flatnonzero(np.outer(free, free))
    N = len(Q)
    M = np.stack([Mc[:, sel].real, -Mc[:, sel].imag], axis=1).reshape(4 * N, k * k)
    G = np.zeros((4 * N, k))
    G[:2 * N, :kz] = np.stack([Bz.T.real, -Bz.T.imag], axis=1).reshape(2 * N, kz)
    G[2 * N::2, kz:] = -1.0
    c = c[sel]

    def residuals(x):
        """|w| - r for all starts (rows of the free unknowns x), and its normal equations J^T J, J^T f."""
        w = W0 + x[:, :kz] @ Bz
        m = np.abs(w)
        u = np.conj(w) / np.maximum(m, 1e-300)  # d|w| = Re(u dw)
        f = m - (x[:, kz:] if r_free else fixed[4])
        A = (np.concatenate([u * u, u], axis=1).view(float) @ M + c).reshape(len(x), k, k)
        return f, A, np.concatenate([f * u, f], axis=1).view(float) @ G

    run_off = ([0, 1] if free[0] else []) + ([kz] if r_free else [])  # the columns of Re z2, Im z2 and r in x

    def escaped(x):
        """Starts whose fixed pivot or radius has run off (out of a box about the rejection circle)."""
        return np.abs(x[:, run_off]).max(axis=1, initial=0.0) > ESCAPE

    z2, z3, r = _path_starts(Q, e, curve.descriptor(1) / size)
    X = np.column_stack([z2.real, z2.imag, z3.real, z3.imag, r])
    X[:, ~free] = fixed[~free]
    if free.any():
        X[:, free], f = lm_batch(residuals, X[:, free], escaped=escaped)
    else:
        f = np.abs(W0) - fixed[4] + np.zeros((len(X), 1))  # nothing to fit: every start is the same
    cost = np.sqrt(np.mean(f ** 2, axis=1))
    z2, z3, r = X[:, 0] + 1j * X[:, 1], X[:, 2] + 1j * X[:, 3], X[:, 4]
    good = np.isfinite(cost) & (r > 0) & (np.abs(z2) <= ESCAPE) & (r <= ESCAPE)
    phase = 1.0 if mic.z1 is None else mic.z1 / abs(mic.z1)
    found: list[MSP] = []
    kept: list[int] = []
    for i in np.flatnonzero(good):
        if any(abs(z2[i] - z2[j]) < 1e-3 and abs(z3[i] - z3[j]) < 1e-3 for j in kept):
            continue
        kept.append(i)
        found.append(MSP(phase / (r[i] * size), complex(z2[i] * size - center), complex(z3[i] * size), "path",
                         float(cost[i])))
    if not found:
        raise UnderconstrainedError("pure path synthesis found no input link: the path is too far from any "
                                    "four-bar coupler curve (check the order of the points)", m=0, n=len(curve.t))
    order = np.argsort(cost[kept], kind="stable")
    return [found[i] for i in order[:keep]]


def _path_starts(Q: np.ndarray, e: np.ndarray, P1: complex) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Starts z2, z3, r (arrays of 25) for :func:`path_msp`, for a curve Q centred and of unit RMS size.

    First the algebraic start: |Q + z2 + z3 e|^2 = r^2 (Eq. 16) is linear in
    (z2, z3, K = z2 conj z3, c = |z2|^2 + |z3|^2 - r^2) once K and c are taken
    as unknowns of their own. Then 24 starts: fixed pivots on rings of radius 1
    and 2 about the centre, six on each, turning with the curve's first point,
    and cranks of half and all of the first descriptor P1 (Eq. 18). Each r is
    the mean of |Q + z2 + z3 e|.

    Examples
    --------
    On a point at distance 2 from a crank of length 0.5 turning about the
    centre, the algebraic start is exact:

    >>> t = np.linspace(0, 0.9, 64)
    >>> e = np.exp(2j * np.pi * t)
    >>> Q = 0.5 * e + 2 * np.exp(0.3j * np.sin(2 * np.pi * t))
    >>> z2, z3, r = _path_starts(Q, e, 0.5)
    >>> len(r), round(float(r[0]), 6), bool(np.ptp(np.abs(Q + z2[0] + z3[0] * e)) < 1e-9)
    (25, 2.0, True)
    """
    a = np.column_stack([2 * Q.real, 2 * Q.imag,
                         2 * (Q * np.conj(e)).real, 2 * (Q * np.conj(e)).imag,
                         2 * np.conj(e).real, -2 * np.conj(e).imag, -np.ones_like(Q.real)])
    sol, *_ = np.linalg.lstsq(a, -np.abs(Q) ** 2, rcond=None)
    # the ring turns with the task (its first point seen from the centre), so that the starts,
    # and the minima they reach, do not depend on how the problem is turned
    ref = Q[0] / abs(Q[0]) if abs(Q[0]) > 1e-12 else 1.0
    ring = np.repeat([1.0, 2.0], 12)
    k = np.tile(np.repeat(np.arange(6), 2), 2)
    scale = np.tile([0.5, 1.0], 12)
    A0 = ring * ref * np.exp(2j * np.pi * (k + 0.5 * (ring > 1)) / 6)
    z2 = np.concatenate([[complex(sol[0], sol[1])], -A0])
    z3 = np.concatenate([[complex(sol[2], sol[3])], -scale * (P1 if abs(P1) > 1e-12 else 0.5 * ref)])
    return z2, z3, np.abs(Q + z2[:, None] + z3[:, None] * e).mean(axis=1)
