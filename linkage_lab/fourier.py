"""Fourier task curve through the ordered positions (Eqs. 18-23).

The task curve is the trigonometric polynomial

    z(t) = sum_k T_k exp(j k ω t),   t in [0, t_max],  t_max < 1        (Eq. 18)

with ω = ±2π (the sign is the sense in which the crank turns along the input
order). Its descriptors T_k minimise Δ = sum_i |z_i - z(t_i)|^2 (Eq. 19); the
normal equations Ω X = Y (Eqs. 20-23) are solved here as the equivalent
least-squares problem on the design matrix, which is better conditioned.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

P_MAX = 5  # up to eleven descriptors, k in [-5, 5] (Sec. 3)


def chord_parameters(z: np.ndarray) -> tuple[np.ndarray, float]:
    """Chord-length parameters t_i of ordered positions, with the closing chord.

    t_i is the chord length travelled up to position i divided by the length
    of the closed polygon, so t_1 = 0 and t_max = L / (L + |z_N - z_1|), where
    L is the open polygon's length.

    Examples
    --------
    >>> t, t_max = chord_parameters(np.array([0, 1, 1 + 1j, 1j]))
    >>> t.round(3).tolist(), round(t_max, 3)
    ([0.0, 0.25, 0.5, 0.75], 0.75)
    """
    z = np.asarray(z, dtype=complex)
    chords = np.abs(np.diff(z))
    closing = abs(z[-1] - z[0])
    total = chords.sum() + closing
    t = np.concatenate([[0.0], np.cumsum(chords)]) / total
    return t, float(t[-1])


def harmonic_set(count: int, p_max: int = P_MAX) -> np.ndarray:
    """Frequency indices k used for ``count`` positions.

    p = min(p_max, (count - 1) // 2) gives 2p + 1 <= count descriptors, the
    symmetric set -p..p. At exactly four positions the unsymmetric set
    {-1, 0, 1, 2} interpolates them (Table 1, '*').

    Examples
    --------
    >>> harmonic_set(4).tolist(), harmonic_set(8).tolist()
    ([-1, 0, 1, 2], [-3, -2, -1, 0, 1, 2, 3])
    """
    if count < 4:
        raise ValueError(f"a Fourier task curve needs at least 4 positions, got {count}")
    if count == 4:
        return np.array([-1, 0, 1, 2])
    p = min(p_max, (count - 1) // 2)
    return np.arange(-p, p + 1)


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
    """

    harmonics: np.ndarray
    T: np.ndarray
    omega: float
    t: np.ndarray
    t_max: float

    def __call__(self, t) -> np.ndarray:
        """z(t) = sum_k T_k exp(j k ω t) (Eq. 18)."""
        t = np.asarray(t, dtype=float)
        return np.exp(1j * self.omega * np.multiply.outer(t, self.harmonics)) @ self.T

    def descriptor(self, k: int) -> complex:
        """P_k, zero for a k outside the fitted set."""
        hit = np.flatnonzero(self.harmonics == k)
        return complex(self.T[hit[0]]) if hit.size else 0j

    def sample(self, count: int = 200) -> np.ndarray:
        """The curve at ``count`` parameters evenly spread over [0, t_max]."""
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
        Parameters of the positions; chord length with the closing chord by default.
    harmonics : optional
        Frequency indices; :func:`harmonic_set` by default.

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
    design = np.exp(1j * omega * np.multiply.outer(t, k))
    T, *_ = np.linalg.lstsq(design, z, rcond=None)
    return TaskCurve(harmonics=k, T=T, omega=float(omega), t=np.asarray(t, float), t_max=float(t_max))
