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
from .fourier import TaskCurve, lstsq
from .problem import MixedConstraints
from ._kernels.moments import normal_map
from .least_squares import lm_stack

__all__ = ["MSP", "eq16_rhs", "eq17_system", "msp_from_unknowns", "solve_msp", "ESCAPE", "path_msp",
           "ConstantLength"]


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

        Examples
        --------
        A crank of length 1 about the origin, the coupler point 2 beyond its moving pivot (P = 3 exp(jωt)):

        >>> from linkage_lab.fourier import fit_task_curve
        >>> t = np.linspace(0, 0.8, 9)
        >>> curve = fit_task_curve(3 * np.exp(2j * np.pi * t), t=t, t_max=0.8)
        >>> bool(np.allclose(np.abs(MSP(0.5 + 0j, 0j, -1 + 0j, "path").bracket(curve, t)), 2))
        True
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

        Examples
        --------
        The crank of :meth:`bracket`: the coupler turns with it (ζ = ωt) and the modulus is 1 (exact).

        >>> from linkage_lab.fourier import fit_task_curve
        >>> t = np.linspace(0, 0.8, 9)
        >>> curve = fit_task_curve(3 * np.exp(2j * np.pi * t), t=t, t_max=0.8)
        >>> zeta, modulus = MSP(0.5 + 0j, 0j, -1 + 0j, "path").orientation(curve, t)
        >>> bool(np.allclose(np.exp(1j * zeta), np.exp(2j * np.pi * t)) and np.allclose(modulus, 1))
        True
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


ESCAPE = 50.0  # starts whose fixed pivot or radius runs past this many sizes are rejected
#: Evaluations of each start of the pure-path MSP fit, a cap: a start converges in tens near a minimum; one
#: moving after hundreds crawls along a flat valley (a pivot going off: a slider's limit) until ESCAPE or this.
PATH_MSP_NFEV = 400
#: Initial λ of that fit over the largest entry of diag(J^T J): Marquardt's start between a gradient step and
#: Gauss-Newton, as its ring of starts is not near a minimum (the refinement's are: ``least_squares.LM_DAMPING``).
PATH_MSP_DAMPING = 1e-3


class ConstantLength:
    """The pure-path MSP fit (:func:`path_msp`) as a stack of fits for :func:`~linkage_lab.least_squares.lm_stack`.

    Each fit's residuals are |w(t_s)| - r at the samples: the bracket w = Q + z2 + z3 e
    (Eq. 16: the vector A(t) -> P(t)) is W0 + x_z @ Bz, affine in the free ones x_z of
    (Re z2, Im z2, Re z3, Im z3), and r is the last unknown where it is free. The Jacobian
    rows are (Re(u Bz), -1), u = conj(w) / |w| (:meth:`jacobian`, the readable form);
    :meth:`normal_equations` forms J^T J from moments of u (``_kernels.moments.normal_map``).

    Parameters
    ----------
    Q : ndarray of complex (N,)
        The task curve at the samples.
    e : ndarray of complex (N,)
        exp(jωt) at the samples.
    given : ndarray (5,)
        (Re z2, Im z2, Re z3, Im z3, r): the values a MIC gives, NaN for the unknowns.

    Examples
    --------
    A point at distance 2 from a pivot at the origin: the pivot and r are found back.
    >>> from linkage_lab.least_squares import lm_stack
    >>> e = np.exp(1j * np.linspace(0, 3, 8))
    >>> fit = ConstantLength(2 * e, e, np.array([np.nan, np.nan, 0, 0, np.nan]))
    >>> x, r, converged, failed = lm_stack(fit, np.array([[0.3, -0.2, 1.0]]), 100, lam0=1e-3, scaled=False)
    >>> x.round(9).tolist(), converged.tolist()
    ([[0.0, 0.0, 2.0]], [True])
    """

    def __init__(self, Q: np.ndarray, e: np.ndarray, given: np.ndarray):
        B = np.stack([np.ones_like(e), 1j * np.ones_like(e), e, 1j * e])  # dw / d(Re z2, Im z2, Re z3, Im z3)
        free = np.isnan(given)
        self.W0, self.Bz = Q + np.nan_to_num(given[:4]) @ B, B[free[:4]]
        self.radius = None if free[4] else float(given[4])
        kz, k, N = len(self.Bz), int(np.sum(free)), len(e)
        # J^T J = Re([u^2, u] @ Mc) + c and J^T f = (Re(f u @ Bz^T), -sum f) for the free unknowns, as real
        # products of the interleaved real and imaginary parts of [u^2, u] with M and of [f u, f] with G
        Mc, c = normal_map(e)
        sel = np.flatnonzero(np.outer(free, free))
        self._M = np.stack([Mc[:, sel].real, -Mc[:, sel].imag], axis=1).reshape(4 * N, k * k)
        self._c = c[sel]
        self._G = np.zeros((4 * N, k))
        self._G[:2 * N, :kz] = np.stack([self.Bz.T.real, -self.Bz.T.imag], axis=1).reshape(2 * N, kz)
        self._G[2 * N::2, kz:] = -1.0
        self._last = (None, None)  # (x, w) of the last residuals, which lm_stack asks the normal equations at

    def residuals(self, rows, x: np.ndarray) -> np.ndarray:
        """|w| - r at the samples.

        Parameters
        ----------
        rows : array of int
            Which fits (not needed: every fit has the same curve).
        x : ndarray (K, unknowns)

        Returns
        -------
        ndarray (K, N)

        Examples
        --------
        >>> e = np.exp(1j * np.linspace(0, 3, 8))
        >>> fit = ConstantLength(2 * e, e, np.array([np.nan, np.nan, 0, 0, np.nan]))
        >>> np.abs(fit.residuals(None, np.array([[0.0, 0.0, 2.0], [0.1, 0.0, 2.0]]))).max(axis=1).round(3).tolist()
        [0.0, 0.1]
        """
        w = self.W0 + x[:, :len(self.Bz)] @ self.Bz  # the bracket at the samples
        self._last = (x, w)
        return np.abs(w) - (x[:, -1:] if self.radius is None else self.radius)

    def _direction(self, x: np.ndarray) -> np.ndarray:
        """u = conj(w) / |w| at x (0 where w = 0: no direction)."""
        w = self._last[1] if self._last[0] is x else self.W0 + x[:, :len(self.Bz)] @ self.Bz
        return np.conj(w) / np.maximum(np.abs(w), 1e-300)

    def jacobian(self, rows, x: np.ndarray) -> np.ndarray:
        """d(|w| - r)/dx: rows (Re(u Bz), -1).

        Parameters
        ----------
        rows : array of int
            Which fits (not needed).
        x : ndarray (K, unknowns)

        Returns
        -------
        ndarray (K, N, unknowns)

        Examples
        --------
        >>> e = np.exp(1j * np.linspace(0, 3, 8))
        >>> fit = ConstantLength(2 * e, e, np.array([np.nan, np.nan, 0, 0, np.nan]))
        >>> J = fit.jacobian(None, np.array([[0.0, 0.0, 2.0]]))
        >>> J.shape, bool(np.allclose(J[0, :, 0], e.real) and np.all(J[0, :, 2] == -1))
        ((1, 8, 3), True)
        """
        J = (self._direction(x)[:, :, None] * self.Bz.T).real
        return J if self.radius is not None else np.concatenate([J, -np.ones(J.shape[:2] + (1,))], axis=2)

    def normal_equations(self, rows, x: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """J^T J and J^T r of :meth:`jacobian`, from moments of u (one product for every fit).

        Parameters
        ----------
        rows : array of int
            Which fits (not needed).
        x, r : ndarray (K, unknowns), ndarray (K, N)
            The unknowns and :meth:`residuals` there.

        Returns
        -------
        JtJ : ndarray (K, unknowns, unknowns)
        Jtr : ndarray (K, unknowns)

        Examples
        --------
        >>> e = np.exp(1j * np.linspace(0, 3, 8))
        >>> fit = ConstantLength(2 * e, e, np.array([np.nan, np.nan, 0, 0, np.nan]))
        >>> x = np.array([[0.1, 0.0, 2.0]])
        >>> r, J = fit.residuals(None, x), fit.jacobian(None, x)
        >>> JtJ, Jtr = fit.normal_equations(None, x, r)
        >>> bool(np.allclose(JtJ, J.transpose(0, 2, 1) @ J) and np.allclose(Jtr, np.einsum("kni,kn->ki", J, r)))
        True
        """
        u = self._direction(x)
        k = x.shape[1]
        JtJ = (np.concatenate([u * u, u], axis=1).view(float) @ self._M + self._c).reshape(len(x), k, k)
        return JtJ, np.concatenate([r * u, r], axis=1).view(float) @ self._G


def path_msp(curve: TaskCurve, mic: MixedConstraints = MixedConstraints(), samples: int = 64,
             keep: int = 3) -> list[MSP]:
    """MSP for pure path synthesis: make |P(t) + z2 + z3 exp(jωt)| constant.

    With no poses, Eq. 16 only says that the bracket z2 + z3 exp(jωt) + P(t),
    the vector A(t) -> P(t), has the constant length r = 1 / |z1|. The four
    real unknowns of z2 and z3 (fewer when a MIC fixes one) and r are fitted by
    least squares over ``samples`` points of the task curve (:class:`ConstantLength`),
    all starts at once (:func:`~linkage_lab.least_squares.lm_stack`, damped by λ I):
    an algebraic start (the squared relation made linear by treating z2 conj(z3)
    as an unknown) and a ring of 24 starts around the curve. Distinct local minima
    are returned, best first, at most ``keep``: each is a different input link.
    z1 = 1 / r; its phase is free and set to zero (or to the phase of a given
    z1), so orientations are measured from the direction A -> P. Minima with
    the fixed pivot or r farther than 50 sizes of the curve are rejected. The
    curve is centred and scaled to unit RMS size, the ring turns with it and
    the damping λ I with the unknowns: the minima do not depend on where the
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
    fixed = np.full(5, np.nan)
    if mic.z2 is not None:
        z2f = (mic.z2 + center) / size
        fixed[:2] = z2f.real, z2f.imag
    if mic.z3 is not None:
        fixed[2:4] = mic.z3.real / size, mic.z3.imag / size
    if mic.z1 is not None:
        fixed[4] = 1.0 / abs(mic.z1) / size
    free = np.isnan(fixed)
    fit = ConstantLength(Q, e, fixed)
    kz = len(fit.Bz)
    run_off = ([0, 1] if free[0] else []) + ([kz] if free[4] else [])  # the columns of Re z2, Im z2 and r in x

    def escaped(x):
        """Starts whose fixed pivot or radius has run off (out of a box about the rejection circle)."""
        return np.abs(x[:, run_off]).max(axis=1, initial=0.0) > ESCAPE

    z2, z3, r = _path_starts(Q, e, curve.descriptor(1) / size)
    X = np.column_stack([z2.real, z2.imag, z3.real, z3.imag, r])
    X[:, ~free] = fixed[~free]
    if free.any():
        # damped by λ I, not by the column norms: the minima reached do not depend on how the problem is turned
        X[:, free], f, *_ = lm_stack(fit, X[:, free], PATH_MSP_NFEV, xtol=1e-12, ftol=1e-12, gtol=1e-12,
                                     lam0=PATH_MSP_DAMPING, scaled=False, escaped=escaped)
    else:
        f = np.abs(fit.W0) - fixed[4] + np.zeros((len(X), 1))  # nothing to fit: every start is the same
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
