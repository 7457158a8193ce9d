"""The closure equation in its one form: each dyad type's geometry met, and the fast forms against the readable one."""

import numpy as np
import pytest

from linkage_lab.closure import (closure, closure_affine, closure_constants, closure_real, closure_slope,
                                 coupler_angle, input_pivot)
from linkage_lab.dyads import Dyad
from linkage_lab.fourbar import FourBar


def _random_fourbar(rng, kind):
    A0 = complex(*rng.normal(size=2))
    a_m = complex(*rng.normal(size=2))
    crank = Dyad("RR", None, A0, a_m, float(rng.uniform(0.3, 1.0)))
    if kind == "RR":
        out = Dyad("RR", None, complex(*rng.normal(size=2) * 2), complex(*rng.normal(size=2)),
                   float(rng.uniform(1.5, 3.0)))
    elif kind == "PR":
        theta = rng.uniform(0, 2 * np.pi)
        out = Dyad("PR", None, moving_pivot=complex(*rng.normal(size=2)),
                   line=(np.cos(theta), np.sin(theta), float(rng.normal())))
    else:
        theta = rng.uniform(0, 2 * np.pi)
        out = Dyad("RP", None, fixed_pivot=complex(*rng.normal(size=2)),
                   line=(np.cos(theta), np.sin(theta), float(rng.normal())))
    return FourBar(crank, out)


@pytest.mark.parametrize("kind", ["RR", "PR", "RP"])
def test_the_coupler_angle_meets_the_output_dyads_geometry(kind):
    """Where the discriminant is >= 0, both solutions ζ put the output's joint where its dyad says."""
    rng = np.random.default_rng({"RR": 1, "PR": 2, "RP": 3}[kind])
    checked = 0
    for _ in range(40):
        fb = _random_fourbar(rng, kind)
        k = closure_constants(fb.input, fb.output)
        phi = np.linspace(0, 2 * np.pi, 97)
        A = input_pivot(k, phi)
        E, F, G = closure(k, A)
        ok = E**2 + F**2 - G**2 > 1e-9 * (E**2 + F**2)
        for sign in (1, -1):
            zeta = coupler_angle(E, F, G, sign)[ok]
            rot = np.exp(1j * zeta)
            P = A[ok] - fb.input.moving_pivot * rot  # coupler point: the input's pin seen from the moving frame
            out = fb.output
            if kind == "RR":  # the output's pin at its length from its fixed pivot
                residual = np.abs(P + rot * out.moving_pivot - out.fixed_pivot) - out.length
            elif kind == "PR":  # the slider's point on the fixed line
                B = P + rot * out.moving_pivot
                residual = out.line[0] * B.real + out.line[1] * B.imag + out.line[2]
            else:  # the fixed point on the moving line: in the moving frame, (B0 - P) turned back
                u = (out.fixed_pivot - P) / rot
                residual = out.line[0] * u.real + out.line[1] * u.imag + out.line[2]
            np.testing.assert_allclose(residual, 0, atol=1e-9)
            checked += len(zeta)
    assert checked > 1000


@pytest.mark.parametrize("kind", ["RR", "PR", "RP"])
def test_the_fast_forms_are_the_readable_closure(kind):
    rng = np.random.default_rng({"RR": 4, "PR": 5, "RP": 6}[kind])
    fbs = [_random_fourbar(rng, kind) for _ in range(30)]
    from linkage_lab.circuits import _coefficient_arrays

    k = _coefficient_arrays(fbs)
    k = type(k)(*(c[:, None] for c in k))
    phi = rng.uniform(-4, 4, size=(30, 50))
    A = input_pivot(k, phi)
    E, F, G = closure(k, A)
    ax, ay, Er, Fr, Gr = closure_real(k, np.cos(phi), np.sin(phi))
    scale = 1 + np.abs(E) + np.abs(F) + np.abs(G)
    np.testing.assert_allclose(ax + 1j * ay, A, atol=1e-12)
    for fast, slow in ((Er, E), (Fr, F), (Gr, G)):
        np.testing.assert_allclose(fast / scale, slow / scale, atol=1e-13)
    W0, W1, (s0, s1, s2), (G0, G1, G2) = closure_affine(k)
    w = k.wa * A + k.wb
    np.testing.assert_allclose(W0 + W1 * np.exp(1j * phi), w, atol=1e-12)
    np.testing.assert_allclose(s0 + s1 * np.cos(phi) + s2 * np.sin(phi), np.abs(w) ** 2, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose((G0 + G1 * np.cos(phi) + G2 * np.sin(phi)) / scale, G / scale, atol=1e-13)
    (Es, Fs, Gs), (dE, dF, dG) = closure_slope(k, phi)
    np.testing.assert_array_equal(Gs, G)
    h = 1e-6
    Eh, Fh, Gh = closure(k, input_pivot(k, phi + h))
    El, Fl, Gl = closure(k, input_pivot(k, phi - h))
    for d, hi, lo in ((dE, Eh, El), (dF, Fh, Fl), (dG, Gh, Gl)):
        np.testing.assert_allclose(d / scale, (hi - lo) / (2 * h) / scale, atol=1e-7)


def test_one_linkage_and_many_give_the_same_pose_to_the_last_bit():
    """FourBar.pivots and CircuitBatch.moving_pivots evaluate the one closure in the same arithmetic."""
    from linkage_lab.circuits import CircuitBatch
    from linkage_lab.mechanisms import random_grashof_fourbar

    rng = np.random.default_rng(7)
    circuits = [c for _ in range(6) for c in random_grashof_fourbar(rng).circuits()]
    s = np.linspace(0, 1, 13, endpoint=False)
    a, b = CircuitBatch(circuits).moving_pivots(np.broadcast_to(s, (len(circuits), 13)))
    for i, c in enumerate(circuits):
        phi, sign = c.parameters(s)
        piv = c.linkage.pivots(phi, sign)
        np.testing.assert_array_equal(a[i], piv["moving"][0])
        np.testing.assert_array_equal(b[i], piv["moving"][1])
