"""Fourier task curve through the ordered positions (Eqs. 18-23).

The task curve is the trigonometric polynomial

    z(t) = sum_k T_k exp(j k ω t),   t in [0, t_max],  t_max < 1        (Eq. 18)

with ω = ±2π (the sign is the sense in which the crank turns along the input
order). Its descriptors T_k minimise Δ = sum_i |z_i - z(t_i)|^2 (Eq. 19); the
normal equations Ω X = Y (Eqs. 20-23) are solved here as the equivalent
least-squares problem on the design matrix, which is better conditioned.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg.lapack

from .parameters import chord_parameters

__all__ = ["P_MAX", "harmonic_set", "design_matrix", "lstsq", "fit_descriptors", "TaskCurve", "fit_task_curve",
           "chord_parameters"]

P_MAX = 5  # up to eleven descriptors, k in [-5, 5] (Sec. 3)


def harmonic_set(count: int, p_max: int = P_MAX) -> np.ndarray:
    """Frequency indices k used for ``count`` positions.

    p = min(p_max, (count - 1) // 2) gives 2p + 1 <= count descriptors, the
    symmetric set -p..p. At exactly four positions the unsymmetric set
    {-1, 0, 1, 2} interpolates them (Table 1, '*').

    Parameters
    ----------
    count : int
        Positions the curve is fitted to.
    p_max : int
        At most this many harmonics each side (``P_MAX``, Sec. 3).

    Returns
    -------
    ndarray of int

    Examples
    --------
    >>> harmonic_set(4).tolist(), harmonic_set(8).tolist()
    ([-1, 0, 1, 2], [-3, -2, -1, 0, 1, 2, 3])
    """
    if count < 4:
        raise ValueError(f"a Fourier task curve needs at least 4 positions, got {count}")
    key = (count, p_max) if count == 4 else (min(p_max, (count - 1) // 2),)
    k = _HARMONICS.get(key)
    if k is None:
        k = np.array([-1, 0, 1, 2]) if count == 4 else np.arange(-key[0], key[0] + 1)
        k.setflags(write=False)  # shared by every call
        _HARMONICS[key] = k
    return k


_HARMONICS: dict = {}


def _gelsy(M: np.ndarray, B: np.ndarray):
    """LAPACK's gelsy on M X ≈ B (B 2-D, as many rows as M): X (n, columns of B), or None where
    gelsy finds M rank deficient at a relative tolerance of 1e-10."""
    m, n = M.shape
    routine = scipy.linalg.lapack.zgelsy if M.dtype.kind == "c" or B.dtype.kind == "c" else scipy.linalg.lapack.dgelsy
    lwork = max(3 * n + 64 * (n + 1), 2 * n + B.shape[1])  # LAPACK's minimum, with room for a block size of 64
    _, x, _, rank, info = routine(M, B, np.zeros(n, dtype=np.int32), 1e-10, lwork)
    return x[:n] if info == 0 and rank == n else None


def lstsq(M: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Least-squares solutions x of M x ≈ b (complex, one right-hand side each), with leading batch axes.

    One system: LAPACK's gelsy (QR with column pivoting) directly, without numpy's
    wrapper (on the small systems here the wrapper costs several times the
    arithmetic); where gelsy finds M rank deficient at a relative tolerance of
    1e-10, or M is wider than tall, ``np.linalg.lstsq`` (SVD, minimum norm)
    decides instead. A stack of full-column-rank systems: numpy's QR on the
    stack, x = R⁻¹ Qᴴ b.

    Parameters
    ----------
    M : ndarray (..., m, n), complex
    b : ndarray (..., m), complex

    Returns
    -------
    ndarray (..., n), complex

    Examples
    --------
    >>> M = np.array([[1, 0], [0, 1j], [1, 1]])
    >>> lstsq(M, M @ np.array([2 - 1j, 0.5])).round(12).tolist()
    [(2-1j), (0.5+0j)]
    >>> lstsq(np.stack([M, 2 * M]), np.stack([M @ [1, 2], M @ [1, 2]])).round(12).tolist()
    [[(1+0j), (2+0j)], [(0.5+0j), (1+0j)]]
    """
    if M.ndim > 2:
        Q, R = np.linalg.qr(M)
        return np.linalg.solve(R, np.einsum("...ji,...j->...i", Q.conj(), b)[..., None])[..., 0]
    if M.shape[0] >= M.shape[1]:
        x = _gelsy(M, b[:, None])
        if x is not None:
            return x[:, 0]
    return np.linalg.lstsq(M, b, rcond=None)[0]


# The design matrix exp(j k ω t_i) of a fit and its pseudo-inverse depend only on (ω, t, k): both senses
# of one problem (ω = ±2π: complex conjugates) share them, and so do repeated fits of the same positions.
_DESIGNS: dict = {}
_DESIGNS_KEPT = 16
_PINV_ROWS = 64  # the pseudo-inverse is kept for up to this many positions (it is as large as the design)


def design_matrix(omega: float, t: np.ndarray, k: np.ndarray) -> np.ndarray:
    """exp(j k ω t_i): the task curve's design matrix (Eq. 18 at the parameters t_i), with leading batch axes.

    Parameters
    ----------
    omega : float
        ±2π.
    t : array (..., N)
        Parameters of the positions.
    k : array of int (K,)
        Frequency indices (:func:`harmonic_set`).

    Returns
    -------
    ndarray of complex (..., N, K)
        z(t_i) = design @ T for descriptors T.

    Examples
    --------
    >>> design_matrix(2 * np.pi, np.array([0.0, 0.25]), np.array([0, 1])).round(12).tolist()
    [[(1+0j), (1+0j)], [(1+0j), 1j]]
    """
    return np.exp(1j * omega * (np.asarray(t, dtype=float)[..., None] * k))


def _design(omega: float, t: np.ndarray, k: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
    """exp(j k ω t_i) (rows: positions) and its pseudo-inverse (None if rank deficient or large), read-only."""
    key = (omega, t.tobytes(), k.tobytes())
    hit = _DESIGNS.get(key)
    if hit is None:
        other = _DESIGNS.get((-omega,) + key[1:])
        if other is not None:  # exp(-j k ω t) = conj(exp(j k ω t))
            hit = tuple(None if a is None else np.conj(a) for a in other)
        else:
            design = design_matrix(omega, t, k)
            m, n = design.shape
            usable = n <= m <= _PINV_ROWS and np.isfinite(design).all()  # else numpy's lstsq decides, and refuses
            hit = design, (_gelsy(design, np.eye(m, dtype=complex)) if usable else None)
        for a in hit:
            if a is not None:
                a.setflags(write=False)
        if len(_DESIGNS) >= _DESIGNS_KEPT:
            _DESIGNS.pop(next(iter(_DESIGNS)))
        _DESIGNS[key] = hit
    return hit


def fit_descriptors(z: np.ndarray, omega: float, t: np.ndarray, k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The descriptors T_k minimising Δ = sum_i |z_i - z(t_i)|² (Eq. 19), with leading batch axes.

    Parameters
    ----------
    z : array of complex (..., N)
        Positions.
    omega : float
        ±2π.
    t : array (..., N)
        Their parameters.
    k : array of int (K,)
        Frequency indices (:func:`harmonic_set`).

    Returns
    -------
    T : ndarray of complex (..., K)
    design : ndarray of complex (..., N, K)
        exp(j k ω t_i) (:func:`design_matrix`): z(t_i) = design @ T.

    Notes
    -----
    For one problem the design matrix and its pseudo-inverse are kept (both
    senses of a problem, ω = ±2π, share them as complex conjugates, and so do
    repeated fits of the same positions), so T costs one product; a stack is
    solved by :func:`lstsq`.

    Examples
    --------
    >>> t = np.arange(6) / 7
    >>> z = 2 * np.exp(2j * np.pi * t) + 1
    >>> T, design = fit_descriptors(z, 2 * np.pi, t, harmonic_set(6))
    >>> np.abs(T).round(9).tolist()   # T_0 = 1, T_1 = 2
    [0.0, 0.0, 1.0, 2.0, 0.0]
    >>> fit_descriptors(np.stack([z, 2 * z]), 2 * np.pi, np.stack([t, t]), harmonic_set(6))[0][1, 3].round(9)
    np.complex128(4+0j)
    """
    z = np.asarray(z, dtype=complex)
    t = np.asarray(t, dtype=float)
    if z.ndim > 1:
        design = design_matrix(omega, t, k)
        return lstsq(design, z), design
    design, pinv = _design(omega, t, k)
    if pinv is not None:
        T = pinv @ z
    elif np.isfinite(design).all():
        T = lstsq(design, z)
    else:
        T = np.linalg.lstsq(design, z, rcond=None)[0]
    return T, design


@dataclass(frozen=True)
class TaskCurve:
    """A fitted task curve (Eq. 18).

    Attributes
    ----------
    harmonics : ndarray of int
        Frequency indices k.
    T : ndarray of complex
        Task-curve Fourier descriptors T_k, taken as the path descriptors P_k.
    omega : float
        Angular speed of the crank, +2π (counter-clockwise) or -2π (clockwise).
    t : ndarray
        Parameter t_i of each position.
    t_max : float
        End of the parameter interval.
    basis : ndarray or None
        The design matrix exp(j k ω t_i) of the fit (one row a position), so that the
        curve at the positions costs one product; None for a curve built by hand.

    Examples
    --------
    >>> c = fit_task_curve(np.exp(2j * np.pi * np.arange(5) / 5))   # five points of the unit circle
    >>> c.harmonics.tolist(), round(abs(c.descriptor(1)), 9), bool(abs(c(np.array([0.0]))[0] - 1) < 1e-9)
    ([-2, -1, 0, 1, 2], 1.0, True)
    """

    harmonics: np.ndarray
    T: np.ndarray
    omega: float
    t: np.ndarray
    t_max: float
    basis: np.ndarray | None = field(default=None, repr=False, compare=False)  # exp(j k ω t_i), if known

    def __call__(self, t) -> np.ndarray:
        """z(t) = sum_k T_k exp(j k ω t) (Eq. 18)."""
        t = np.asarray(t, dtype=float)
        if t is self.t and self.basis is not None:  # at the positions: the fit's own design matrix
            return self.basis @ self.T
        return np.exp(1j * self.omega * np.multiply.outer(t, self.harmonics)) @ self.T

    def crank(self, index=None) -> np.ndarray:
        """exp(j ω t_i) at the positions (those of ``index``): the crank's turn (Eqs. 16-17).

        Parameters
        ----------
        index : array of int, optional

        Returns
        -------
        complex ndarray

        Examples
        --------
        >>> c = fit_task_curve(np.exp(2j * np.pi * np.arange(5) / 5))  # five points of the unit circle
        >>> np.round(c.crank([0, 1]), 9).tolist()  # chord lengths: equal steps, a fifth of a turn each
        [(1+0j), (0.309016994+0.951056516j)]
        """
        k = self.harmonics.tolist()
        if self.basis is not None and 1 in k:
            column = self.basis[:, k.index(1)]  # the same numbers: exp(j ω t · 1)
            return column if index is None else column[index]
        t = self.t if index is None else self.t[index]
        return np.exp(1j * self.omega * t)

    def descriptor(self, k: int) -> complex:
        """P_k, zero for a k outside the fitted set.

        Parameters
        ----------
        k : int

        Returns
        -------
        complex

        Examples
        --------
        >>> c = fit_task_curve(np.exp(2j * np.pi * np.arange(5) / 5))  # five points of the unit circle
        >>> complex(np.round(c.descriptor(1), 9)), c.descriptor(7)  # the circle is its first harmonic
        ((1+0j), 0j)
        """
        hit = np.flatnonzero(self.harmonics == k)
        return complex(self.T[hit[0]]) if hit.size else 0j

    def sample(self, count: int = 200) -> np.ndarray:
        """The curve at ``count`` parameters evenly spread over [0, t_max].

        Parameters
        ----------
        count : int

        Returns
        -------
        complex ndarray (count,)

        Examples
        --------
        >>> c = fit_task_curve(np.exp(2j * np.pi * np.arange(5) / 5))  # five points of the unit circle
        >>> c.t_max, bool(np.allclose(c.sample(3), np.exp(2j * np.pi * np.array([0, 2, 4]) / 5)))  # t = 0, 0.4, 0.8
        (0.7999999999999999, True)
        """
        return self(np.linspace(0.0, self.t_max, count))


def fit_task_curve(z: np.ndarray, omega: float = 2 * np.pi, t: np.ndarray | None = None,
                   t_max: float | None = None, harmonics: np.ndarray | None = None) -> TaskCurve:
    """Least-squares Fourier task curve through ordered positions (Eqs. 19-23).

    Parameters
    ----------
    z : array of complex
        Positions x + j y in path order.
    omega : float
        ±2π: the sense of the crank along the input order.
    t, t_max : optional
        Parameters of the positions; chord length with the closing chord by default
        (:func:`linkage_lab.parameters.chord_parameters`).
    harmonics : optional
        Frequency indices; :func:`harmonic_set` by default.

    Returns
    -------
    TaskCurve

    Examples
    --------
    >>> t = np.arange(6) / 7
    >>> z = 2 * np.exp(2j * np.pi * t) + 1
    >>> c = fit_task_curve(z, t=t)
    >>> bool(np.allclose(c(c.t), z)), round(abs(c.descriptor(1)), 6), round(c.descriptor(0).real, 6)
    (True, 2.0, 1.0)
    """
    z = np.asarray(z, dtype=complex)
    if t is None:
        t, t_max = chord_parameters(z)
    elif t_max is None:
        t_max = float(t[-1])
    k = harmonic_set(len(z)) if harmonics is None else np.asarray(harmonics)
    t, omega = np.asarray(t, float), float(omega)
    T, design = fit_descriptors(z, omega, t, k)
    return TaskCurve(harmonics=k, T=T, omega=omega, t=t, t_max=float(t_max), basis=design)
