"""The closure on a grid of input angles that many linkages share: matrix products in place of trigonometry.

Fast forms of :mod:`linkage_lab.circuits`' readable evaluation. On a grid of
input angles φ shared by many linkages, the closure equation's terms
(:func:`linkage_lab.closure.closure_real`) and the assembly discriminant
E² + F² - G² are products of each linkage's coefficients with a table of
1, cos φ, sin φ (and cos 2φ, sin 2φ); the coupler point follows from them in
real arithmetic (:func:`coupler_halves`). Each doctest checks its function
against the readable form; tests/test_fourbar_metrics.py and tests/test_perf_equivalence.py check the sampled circuits.
"""

from __future__ import annotations

import numpy as np

from ..closure import Closure, closure_affine

__all__ = ["grid_discriminant", "closure_matrix", "coupler_halves"]

_TRIG: dict = {}


def grid_discriminant(k: Closure, grid: int) -> np.ndarray:
    """The discriminant E² + F² - G² at φ = 2π i / grid for each linkage: (linkages, grid).

    E + jF = w conj(g), so E² + F² = |g|² |w|²; with |w|² and G affine in cos φ,
    sin φ (:func:`~linkage_lab.closure.closure_affine`) the discriminant is a trigonometric
    polynomial of degree 2, evaluated as one product of its five coefficients
    with a cached table of 1, cos φ, sin φ, cos 2φ, sin 2φ.

    Parameters
    ----------
    k : Closure
        The linkages' closure constants, arrays (linkages,).
    grid : int
        Input angles a turn.

    Returns
    -------
    ndarray (linkages, grid)

    Examples
    --------
    Against the closure evaluated at each angle (Example 1's mechanism: a crank, positive everywhere):

    >>> from linkage_lab.closure import closure
    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> k = example1_mechanism().coefficients()
    >>> k = Closure(*(np.array([c]) for c in k))
    >>> d = grid_discriminant(k, 8)
    >>> E, F, G = closure(k, k.A0 + k.l * np.exp(2j * np.pi * np.arange(8) / 8))
    >>> bool(np.allclose(d, E ** 2 + F ** 2 - G ** 2, rtol=1e-12)), bool((d > 0).all())
    (True, True)
    """
    if grid not in _TRIG:
        phi = np.arange(grid) * 2 * np.pi / grid
        _TRIG[grid] = np.stack([np.ones(grid), np.cos(phi), np.sin(phi), np.cos(2 * phi), np.sin(2 * phi)])
    _, _, (s0, s1, s2), (G0, G1, G2) = closure_affine(k)
    g = k.g
    gg = g.real**2 + g.imag**2
    d = np.stack([gg * s0 - G0**2 - (G1**2 + G2**2) / 2, gg * s1 - 2 * G0 * G1, gg * s2 - 2 * G0 * G2,
                  (G2**2 - G1**2) / 2, -G1 * G2], axis=1)
    return d @ _TRIG[grid]


def closure_matrix(k: Closure) -> np.ndarray:
    """ax, ay, E, F, G of :func:`~linkage_lab.closure.closure_real` as affine functions of (1, cos φ, sin φ).

    A = A0 + l exp(jφ), E + jF = w conj(g) with w = W0 + W1 exp(jφ), and G from
    :func:`~linkage_lab.closure.closure_affine`: on a grid shared by many linkages the closure is
    one matrix product.

    Parameters
    ----------
    k : Closure
        The linkages' closure constants, arrays (linkages,).

    Returns
    -------
    ndarray (linkages, 5, 3)
        Rows ax, ay, E, F, G; columns the coefficients of 1, cos φ, sin φ.

    Examples
    --------
    >>> from linkage_lab.closure import closure_real
    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> k = Closure(*(np.array([c]) for c in example1_mechanism().coefficients()))
    >>> phi = np.linspace(0, 6, 7)
    >>> by_product = closure_matrix(k) @ np.stack([np.ones(7), np.cos(phi), np.sin(phi)])
    >>> bool(np.allclose(by_product[0], closure_real(k, np.cos(phi), np.sin(phi)), rtol=1e-12, atol=1e-12))
    True
    """
    A0, l, g = k.A0, k.l, k.g
    W0, W1, _, G = closure_affine(k)
    zero = np.zeros_like(l)
    return np.stack([A0.real, l, zero, A0.imag, zero, l,
                     W0.real * g.real + W0.imag * g.imag, W1 * g.real, W1 * g.imag,
                     W0.imag * g.real - W0.real * g.imag, -W1 * g.imag, W1 * g.real, *G], axis=-1).reshape(-1, 5, 3)


def coupler_halves(a_m, ax, ay, E, F, G) -> tuple:
    """The coupler point split by assembly sign, x = xb + sign xd and y = yb + sign yd, from the closure's terms.

    With e + jf = (E + jF)/R, R = √(E² + F²), and c = G/R clipped to [-1, 1],
    exp(jζ) = (e + jf)(c + j sign √(1 - c²)) and the point is A - a_m exp(jζ)
    (:func:`~linkage_lab.closure.coupler_angle`'s angle, in real arithmetic with
    no trigonometry); the two signs share everything but the last product, so a
    full-turn linkage's two circuits cost little more than one.

    Parameters
    ----------
    a_m : complex or ndarray of complex
        The input's moving pivot in the moving frame (:class:`~linkage_lab.closure.Closure`'s ``a_m``).
    ax, ay, E, F, G : ndarray
        The input's moving pivot A = ax + j ay and the closure's E, F, G (:func:`~linkage_lab.closure.closure_real`).

    Returns
    -------
    xb, xd, yb, yd : ndarray

    Examples
    --------
    Against the coupler pose of the four-bar (Example 1's mechanism, φ = π/4, both assemblies):

    >>> from linkage_lab.closure import closure_real
    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> fb = example1_mechanism()
    >>> xb, xd, yb, yd = coupler_halves(fb.coefficients().a_m, *closure_real(fb.coefficients(), 0.5 ** 0.5, 0.5 ** 0.5))
    >>> [bool(np.isclose(xb + s * xd + 1j * (yb + s * yd), fb.coupler_pose(np.pi / 4, s)[0])) for s in (1, -1)]
    [True, True]
    """
    R = np.sqrt(E * E + F * F)
    R = np.where(R > 0, R, 1.0)
    c = np.clip(G / R, -1.0, 1.0)
    sq = np.sqrt(1.0 - c * c)
    e, f = E / R, F / R
    u = a_m.real * e - a_m.imag * f
    v = a_m.real * f + a_m.imag * e
    return ax - c * u, sq * v, ay - c * v, -sq * u
