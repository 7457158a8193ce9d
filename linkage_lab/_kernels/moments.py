"""The normal equations of the pure-path fit (:func:`linkage_lab.orientation.path_msp`) from moments.

The readable form is J^T J of the Jacobian rows (Re u, -Im u, Re ue, -Im ue, -1)
over the task-curve samples; :func:`normal_map` gets it as a fixed linear map of
a few moments of u (one product for all starts at once). Its doctest and
tests/test_orientation.py check it against J^T J written out.
"""

from __future__ import annotations

import numpy as np

__all__ = ["normal_map"]


def normal_map(e: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """J^T J of r(t) = |w(t)| - r, w = Q + z2 + z3 e, from moments of u = conj(w) / |w|
    (:func:`linkage_lab.orientation.path_msp`'s normal equations).

    The Jacobian rows in (Re z2, Im z2, Re z3, Im z3, r) are (Re u, -Im u,
    Re ue, -Im ue, -1) (Eq. 16: d|w| = Re(u dw)). Their products summed over
    the samples need, since |u| = 1, only the moments sum u^2 e^i (i = 0, 1, 2)
    and sum u e^i (i = 0, 1), and the constants N and sum e: J^T J flattened
    is Re([u^2, u] @ M) + c, a fixed linear map of u that costs one product
    (a sample with w = 0, where u is 0 and the derivative undefined, is
    counted as |u| = 1).

    Parameters
    ----------
    e : ndarray of complex (N,)
        exp(jωt) at the samples.

    Returns
    -------
    M : ndarray of complex (2N, 25)
    c : ndarray (25,)
        J^T J (flattened) = Re([u², u] @ M) + c for u (..., N).

    Examples
    --------
    >>> e = np.exp(2j * np.pi * np.linspace(0, 0.8, 16))
    >>> u = np.exp(1j * np.random.default_rng(0).uniform(0, 7, (2, 16)))
    >>> J = np.stack([u.real, -u.imag, (u * e).real, -(u * e).imag, -np.ones((2, 16))], axis=2)
    >>> M, c = normal_map(e)
    >>> A = (np.concatenate([u * u, u], axis=1) @ M).real + c
    >>> bool(np.allclose(A.reshape(2, 5, 5), J.transpose(0, 2, 1) @ J))
    True
    """
    Lc, c = _NORMAL_MOMENTS
    E = np.stack([np.ones_like(e), e, e * e], axis=1)
    E1 = e.sum()
    return np.vstack([E @ Lc[:3], E[:, :2] @ Lc[3:]]), len(e) * c[0] + E1.real * c[1] + E1.imag * c[2]


def _normal_from_moments(S0, S1, S2, V2, V3, N, E1) -> np.ndarray:
    """J^T J (flattened) of :func:`normal_map` from the moments S_i = sum u^2 e^i, V2 = sum u, V3 = sum u e,
    N and E1 = sum e (arrays, one row a probe)."""
    P, C, V = [[S0, S1], [S1, S2]], [[N, np.conj(E1)], [E1, N]], [V2, V3]  # sums of v_k v_l, v_k conj(v_l)
    A = np.zeros(S0.shape + (5, 5))
    for k in range(2):
        for l in range(2):
            p, c = P[k][l], C[k][l]  # Re a Re b = Re(ab + a conj b) / 2, and so on
            A[..., 2 * k, 2 * l] = 0.5 * np.real(p + c)
            A[..., 2 * k, 2 * l + 1] = -0.5 * np.imag(p - c)
            A[..., 2 * k + 1, 2 * l] = -0.5 * np.imag(p + c)
            A[..., 2 * k + 1, 2 * l + 1] = 0.5 * np.real(c - p)
        A[..., 2 * k, 4] = A[..., 4, 2 * k] = -np.real(V[k])
        A[..., 2 * k + 1, 4] = A[..., 4, 2 * k + 1] = np.imag(V[k])
    A[..., 4, 4] = N
    return A.reshape(S0.shape + (25,))


def _probe_normal() -> tuple[np.ndarray, np.ndarray]:
    """J^T J is linear in the real and imaginary parts of the five moments and of (N, E1): probe it with each.

    Returns Lc (5, 25), J^T J = Re(moments @ Lc) + the constant part, and that part for N = 1, E1 = 1, E1 = j.
    """
    probes = np.zeros((13, 5), dtype=complex)
    probes[3 + 2 * np.arange(5), np.arange(5)] = 1
    probes[4 + 2 * np.arange(5), np.arange(5)] = 1j
    N = np.array([1.0, 0, 0] + [0] * 10)
    E1 = np.array([0, 1.0, 1j] + [0] * 10)
    A = _normal_from_moments(*probes.T, N, E1)
    L = A[3:]
    return L[0::2] - 1j * L[1::2], A[:3]  # Re(F) L_re + Im(F) L_im = Re(F (L_re - j L_im))


_NORMAL_MOMENTS = _probe_normal()
