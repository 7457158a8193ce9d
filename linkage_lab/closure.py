"""The closure equation of a four-bar, E cos ζ + F sin ζ = G, in one form for every dyad type.

The input's moving pivot A(φ) = A0 + l exp(jφ) fixes where the coupler can turn;
the second dyad then reads E cos ζ + F sin ζ = G in the coupler angle ζ. For
each output type (RR: |B - B0| = l_B; PR: B on a fixed line; RP: the moving
line through a fixed point) the equation has one form,

    w = wa A + wb,    E + jF = w conj(g),    G = g0 + gw |w|² + Re(conj(h) A),

with nine constants (:class:`Closure`, from :func:`closure_constants`). Its
solutions ζ = atan2(F, E) ± acos(G / √(E²+F²)) are the two assembly modes
(:func:`coupler_angle`); they exist where E² + F² - G² >= 0.

:func:`closure` is the readable form, the one the four-bar
(:mod:`linkage_lab.fourbar`), the circuits of many linkages
(:mod:`linkage_lab.circuits`) and the refinement (:mod:`linkage_lab.refine`)
evaluate. Beside it, the same equation written for speed and tested against it
(tests/test_closure.py): :func:`closure_real` from cos φ and sin φ in real
arithmetic, :func:`closure_affine` as affine functions of cos φ and sin φ (one
matrix product on a grid shared by many linkages), and :func:`closure_slope`
with its derivative by φ.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["Closure", "closure_constants", "rr_closure", "input_pivot", "closure", "closure_real",
           "closure_affine", "closure_slope", "coupler_angle"]


class Closure(NamedTuple):
    """The nine constants of the closure equation of one four-bar (or arrays of them, one entry a linkage).

    Attributes
    ----------
    A0 : complex
        Input fixed pivot.
    l : float
        Input length.
    a_m : complex
        Input moving pivot in the moving frame (at the coupler point).
    wa, wb : float, complex
        w = wa A + wb.
    g : complex
        E + jF = w conj(g).
    g0, gw : float
        G = g0 + gw |w|² + Re(conj(h) A).
    h : complex

    Examples
    --------
    >>> k = rr_closure(0j, 1.0, 1 + 0j, 3 + 0j, 1 + 0j, 2.0)
    >>> k.wb, k.g, k.g0, k.gw
    ((-3-0j), (2+0j), 3.0, -1.0)
    """

    A0: complex
    l: float
    a_m: complex
    wa: float
    wb: complex
    g: complex
    g0: float
    gw: float
    h: complex


def rr_closure(A0, l, a_m, B0, c, l_b) -> Closure:
    """The closure of an RR output: |A + c exp(jζ) - B0| = l_B with c = b_m - a_m.

    Squared: 2 Re(conj(A - B0) c exp(jζ)) = l_B² - |A - B0|² - |c|², so w = A - B0,
    g = 2c, G = l_B² - |c|² - |w|². Arrays broadcast (one entry a linkage).

    Parameters
    ----------
    A0, l, a_m : complex, float, complex (or arrays)
        The input dyad: fixed pivot, length, moving pivot (moving frame).
    B0, c, l_b : complex, complex, float (or arrays)
        The output's fixed pivot, b_m - a_m and its length.

    Returns
    -------
    Closure

    Examples
    --------
    The input's pivot at A = 0, B0 = 3, c = 1 and l_B = 2: |exp(jζ) - 3| = 2 holds
    only at ζ = 0, and the closure reads -6 cos ζ = -6:

    >>> k = rr_closure(-1 + 0j, 1.0, 1 + 0j, 3 + 0j, 1 + 0j, 2.0)
    >>> [float(v[0]) for v in closure(k, np.array([0j]))]
    [-6.0, 0.0, -6.0]
    """
    return Closure(A0, l, a_m, 1.0, -B0, 2 * c, l_b**2 - abs(c) ** 2, -1.0, 0j)


def closure_constants(input, output) -> Closure:
    """The :class:`Closure` of the four-bar of two dyads, by the output's type.

    RR: :func:`rr_closure`. PR (the output's moving pivot B = A + (b_m - a_m) exp(jζ)
    on the line L1 x + L2 y + L3 = 0): w = L1 + j L2 (a constant), g = b_m - a_m,
    G = -L3 - Re(conj(L1 + j L2) A). RP (the moving line M1 x + M2 y + M3 = 0 of the
    coupler through the fixed point B0): w = B0 - A, g = M1 + j M2,
    G = -(M1 Re a_m + M2 Im a_m + M3).

    Parameters
    ----------
    input : Dyad
        RR.
    output : Dyad
        RR, PR or RP.

    Returns
    -------
    Closure

    Examples
    --------
    >>> from linkage_lab.dyads import Dyad
    >>> crank = Dyad("RR", None, -3 + 0j, -3 + 2j, 1.4142135623730951)
    >>> rocker = Dyad("RR", None, 2 + 1j, -2 + 5j, 4.242640687119285)
    >>> closure_constants(crank, rocker).g
    (2+6j)
    """
    A0, l, a_m = complex(input.fixed_pivot), float(input.length), complex(input.moving_pivot)
    if output.type == "RR":
        return rr_closure(A0, l, a_m, output.fixed_pivot, output.moving_pivot - a_m, output.length)
    if output.type == "PR":
        L1, L2, L3 = output.line
        return Closure(A0, l, a_m, 0.0, complex(L1, L2), output.moving_pivot - a_m, -L3, 0.0, complex(-L1, -L2))
    M1, M2, M3 = output.line
    return Closure(A0, l, a_m, -1.0, output.fixed_pivot, complex(M1, M2), -(M1 * a_m.real + M2 * a_m.imag + M3),
                   0.0, 0j)


def input_pivot(k: Closure, phi):
    """The input's moving pivot A(φ) = A0 + l exp(jφ) in the fixed frame.

    Parameters
    ----------
    k : Closure
    phi : float or array
        Input angle.

    Returns
    -------
    complex ndarray

    Examples
    --------
    >>> input_pivot(rr_closure(1j, 2.0, 0j, 0j, 1 + 0j, 1.0), np.pi / 2).round(12)
    np.complex128(3j)
    """
    return k.A0 + k.l * np.exp(1j * np.asarray(phi, dtype=float))


def closure(k: Closure, A):
    """E, F, G of the closure equation E cos ζ + F sin ζ = G at the input moving pivot A.

    w = wa A + wb, E + jF = w conj(g), G = g0 + gw |w|² + Re(conj(h) A).

    Parameters
    ----------
    k : Closure
        Scalars for one linkage, or arrays broadcasting against A for many.
    A : complex or array of complex
        The input's moving pivot (:func:`input_pivot`).

    Returns
    -------
    E, F, G : arrays shaped like A

    Examples
    --------
    >>> k = rr_closure(-1 + 0j, 1.0, 1 + 0j, 3 + 0j, 1 + 0j, 2.0)
    >>> E, F, G = closure(k, np.array([1j]))
    >>> E.tolist(), F.tolist(), G.tolist()
    ([-6.0], [2.0], [-7.0])
    """
    w = k.wa * A + k.wb
    K = np.conj(w) * k.g
    G = k.g0 + k.gw * (w.real**2 + w.imag**2) + (k.h.real * A.real + k.h.imag * A.imag)
    return K.real, -K.imag, G


def closure_real(k: Closure, cos_phi, sin_phi):
    """:func:`closure` at input angle φ from cos φ and sin φ, in real arithmetic: A = (ax, ay), E, F, G.

    Parameters
    ----------
    k : Closure
    cos_phi, sin_phi : array

    Returns
    -------
    ax, ay, E, F, G : arrays

    Examples
    --------
    >>> k = rr_closure(-1 + 0j, 1.0, 1 + 0j, 3 + 0j, 1 + 0j, 2.0)
    >>> [float(v) for v in closure_real(k, np.array(0.0), np.array(1.0))]
    [-1.0, 1.0, -8.0, 2.0, -14.0]
    """
    A0, l, a_m, wa, wb, g, g0, gw, h = k
    ax = A0.real + l * cos_phi
    ay = A0.imag + l * sin_phi
    wx, wy = wa * ax + wb.real, wa * ay + wb.imag
    E = wx * g.real + wy * g.imag
    F = wy * g.real - wx * g.imag
    G = g0 + gw * (wx * wx + wy * wy) + (h.real * ax + h.imag * ay)
    return ax, ay, E, F, G


def closure_affine(k: Closure):
    """|w|² and G as affine functions of cos φ and sin φ: (W0, W1, (s0, s1, s2), (G0, G1, G2)).

    With u = exp(jφ), A = A0 + l u and w = wa A + wb = W0 + W1 u (W1 = wa l), so
    |w|² = |W0|² + W1² + 2 W1 Re(conj(W0) u) = s0 + s1 cos φ + s2 sin φ and
    G = g0 + gw |w|² + Re(conj(h) A) = G0 + G1 cos φ + G2 sin φ; E + jF = w conj(g)
    is affine in u too.

    Parameters
    ----------
    k : Closure

    Returns
    -------
    W0, W1, (s0, s1, s2), (G0, G1, G2)

    Examples
    --------
    >>> k = rr_closure(-1 + 0j, 1.0, 1 + 0j, 3 + 0j, 1 + 0j, 2.0)
    >>> _, _, _, (G0, G1, G2) = closure_affine(k)
    >>> float(G0 + G1 * 0.0 + G2 * 1.0) == float(closure(k, np.array(-1 + 1j))[2])
    True
    """
    A0, l, a_m, wa, wb, g, g0, gw, h = k
    W0, W1 = wa * A0 + wb, wa * l
    s = W0.real**2 + W0.imag**2 + W1**2, 2 * W1 * W0.real, 2 * W1 * W0.imag
    G = g0 + gw * s[0] + (h.real * A0.real + h.imag * A0.imag), gw * s[1] + l * h.real, gw * s[2] + l * h.imag
    return W0, W1, s, G


def closure_slope(k: Closure, phi):
    """:func:`closure` at input angle φ and its derivative by φ: (E, F, G), (dE, dF, dG).

    dA = j l exp(jφ), dw = wa dA, and each term of E, F, G differentiated.

    Parameters
    ----------
    k : Closure
    phi : array

    Returns
    -------
    (E, F, G), (dE, dF, dG)

    Examples
    --------
    >>> k = rr_closure(-1 + 0j, 1.0, 1 + 0j, 3 + 0j, 1 + 0j, 2.0)
    >>> (E, F, G), (dE, dF, dG) = closure_slope(k, np.array([0.3]))
    >>> h = 1e-6
    >>> bool(abs(dG[0] - (closure(k, input_pivot(k, 0.3 + h))[2] - G[0]) / h) < 1e-4)
    True
    """
    A0, l, a_m, wa, wb, g, g0, gw, h = k
    e = l * np.exp(1j * phi)
    A = A0 + e
    dA = 1j * e
    w, dw = wa * A + wb, wa * dA
    K, dK = np.conj(w) * g, np.conj(dw) * g
    G = g0 + gw * (w.real**2 + w.imag**2) + (h.real * A.real + h.imag * A.imag)
    dG = 2 * gw * (w.real * dw.real + w.imag * dw.imag) + (h.real * dA.real + h.imag * dA.imag)
    return (K.real, -K.imag, G), (dK.real, -dK.imag, dG)


def coupler_angle(E, F, G, sign, R=None):
    """ζ = atan2(F, E) ± acos(G / √(E²+F²)) on assembly sign ±1 (clipped where the linkage cannot assemble).

    Parameters
    ----------
    E, F, G : array
        Of :func:`closure`.
    sign : int or array of ±1
        The assembly mode.
    R : array, optional
        √(E² + F²), where the caller has it.

    Returns
    -------
    array
        The coupler angle ζ, which solves E cos ζ + F sin ζ = G where E² + F² >= G².

    Examples
    --------
    >>> E, F, G = np.array([1.0]), np.array([1.0]), np.array([1.0])
    >>> [float(np.round(E * np.cos(z) + F * np.sin(z) - G, 12)[0]) for z in (coupler_angle(E, F, G, 1),
    ...                                                                       coupler_angle(E, F, G, -1))]
    [0.0, 0.0]
    """
    R = np.hypot(E, F) if R is None else R
    # np.minimum(np.maximum(.)) is np.clip's value with less overhead per call on small arrays
    return np.arctan2(F, E) + sign * np.arccos(np.minimum(np.maximum(G / np.where(R > 0, R, 1), -1.0), 1.0))
