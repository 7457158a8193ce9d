import numpy as np
import pytest

from linkage_lab.dyads import dyad_from_q, q_from_rr
from linkage_lab.gmanifold import G1, G2, fit_manifold, intersect_pencil, manifold_rows
from linkage_lab.mechanisms import random_grashof_fourbar
from linkage_lab.quaternion import to_quaternion


@pytest.mark.parametrize("seed", range(10))
def test_five_exact_poses_give_back_both_dyads(seed):
    rng = np.random.default_rng(seed)
    fb = random_grashof_fourbar(rng)
    phi = np.sort(rng.uniform(0, 2 * np.pi, 5))
    P, zeta = fb.coupler_pose(phi, fb.circuits()[0].sign)
    fit = fit_manifold(manifold_rows(to_quaternion(P.real, P.imag, zeta)))
    dyads = [dyad_from_q(q) for q in intersect_pencil(fit.pencil)]
    dyads = [d for d in dyads if d is not None and d.type == "RR"]
    for true in (fb.input, fb.output):
        err = min(max(abs(d.fixed_pivot - true.fixed_pivot), abs(d.moving_pivot - true.moving_pivot),
                      abs(d.length - true.length)) for d in dyads)
        assert err < 1e-8


def test_pencil_intersection_finds_all_four_real_points_in_any_chart(rng):
    # a pencil spanned by four known solutions' combinations: build q's from 4 RR dyads of
    # 5 exact poses, then rotate the pencil basis so no coordinate chart is special
    fb = random_grashof_fourbar(rng)
    phi = np.sort(rng.uniform(0, 2 * np.pi, 5))
    P, zeta = fb.coupler_pose(phi, fb.circuits()[0].sign)
    fit = fit_manifold(manifold_rows(to_quaternion(P.real, P.imag, zeta)))
    base = intersect_pencil(fit.pencil)
    for _ in range(5):
        Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        again = intersect_pencil(fit.pencil @ Q)
        assert len(again) == len(base)
        for q in base:
            assert min(1 - abs(q @ r) for r in again) < 1e-10
    for q in base:
        assert abs(q @ G1 @ q) < 1e-12 and abs(q @ G2 @ q) < 1e-12


def test_roots_on_the_line_at_infinity_of_a_chart_are_not_missed(rng):
    # basis the pencil by two of its own solutions: both have lambda_3 = 0, the line that
    # the affine chart lambda_3 = 1 sends to infinity
    fb = random_grashof_fourbar(rng)
    phi = np.sort(rng.uniform(0, 2 * np.pi, 5))
    P, zeta = fb.coupler_pose(phi, fb.circuits()[0].sign)
    fit = fit_manifold(manifold_rows(to_quaternion(P.real, P.imag, zeta)))
    base = intersect_pencil(fit.pencil)
    assert len(base) >= 2
    third = fit.pencil @ np.linalg.svd((fit.pencil.T @ np.stack(base[:2], axis=1)).T)[2][-1]
    again = intersect_pencil(np.stack([base[0], base[1], third], axis=1))
    assert len(again) == len(base)
    for q in base:
        assert min(1 - abs(q @ r) for r in again) < 1e-10


def test_fit_does_not_depend_on_the_turn_of_the_fixed_frame(rng):
    P = rng.normal(size=7) + 1j * rng.normal(size=7)
    zeta = rng.uniform(-np.pi, np.pi, 7)
    P -= P.mean()
    s1 = fit_manifold(manifold_rows(to_quaternion(P.real, P.imag, zeta))).singular_values
    beta = 0.7
    Pr = P * np.exp(1j * beta)
    s2 = fit_manifold(manifold_rows(to_quaternion(Pr.real, Pr.imag, zeta + beta))).singular_values
    assert np.allclose(s1, s2, atol=1e-12)


# -- the closed forms of intersect_pencil against LAPACK and against independent truth ----------
import itertools  # noqa: E402

import scipy.linalg  # noqa: E402

from linkage_lab import gmanifold  # noqa: E402
from linkage_lab._kernels.small import RETRY as _RETRY  # noqa: E402
from linkage_lab._kernels.small import _complement  # noqa: E402
from linkage_lab._kernels.small import cubic_real_roots as _cubic_real_roots  # noqa: E402
from linkage_lab._kernels.small import eig2 as _eig2  # noqa: E402
from linkage_lab._kernels.small import line_pair_points as _line_pair_points  # noqa: E402
from linkage_lab._kernels.small import pencil_cubic as _pencil_cubic  # noqa: E402
from linkage_lab._kernels.small import polish_point as _polish  # noqa: E402
from linkage_lab._kernels.small import sym_full as _full  # noqa: E402
from linkage_lab._kernels.small import sym_of as _sym  # noqa: E402
from linkage_lab.gmanifold import conic_points, intersect_pencils  # noqa: E402


def _conic_points(D, Q, tol):
    """The readable :func:`gmanifold.conic_points` (LAPACK's eigh) as a list of its real points."""
    pts, ok = conic_points(D, Q, tol)
    return [p for p, o in zip(pts, ok) if o]


def _random_sym(rng):
    M = rng.normal(size=(3, 3))
    return (M + M.T) / 2


@pytest.mark.parametrize("seed", range(20))
def test_cubic_roots_are_the_known_ones(seed):
    rng = np.random.default_rng(seed)
    # three real roots: the polynomial built from them, scaled arbitrarily
    r = np.sort(rng.uniform(-5, 5, 3))
    if np.min(np.diff(r)) < 0.1:
        r += np.array([-0.2, 0.0, 0.2])
    c = rng.uniform(0.5, 2) * np.poly(r)[::-1]  # c0, c1, c2, c3
    got = sorted(_cubic_real_roots(*c))
    assert np.allclose(got, r, atol=1e-12 * max(1, np.abs(r).max()))
    # one real root and a complex pair, the pair well away from the real axis
    x, re, im = rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(0.5, 3)
    c = np.real(np.poly([x, re + 1j * im, re - 1j * im]))[::-1] * rng.choice([-1, 1])
    got = _cubic_real_roots(*c)
    assert len(got) == 1 and abs(got[0] - x) < 1e-12 * max(1, abs(x))


def test_cubic_refuses_what_it_cannot_decide():
    assert _cubic_real_roots(-4.0, 8.0, -5.0, 1.0) is None  # (x-1)(x-2)²
    assert _cubic_real_roots(*np.real(np.poly([1, 2 + 1e-9j, 2 - 1e-9j]))[::-1]) is None  # nearly double
    assert _cubic_real_roots(1.0, 2.0, 3.0, 1e-9) is None  # a root near infinity
    assert _cubic_real_roots(0.0, 0.0, 0.0, 0.0) is None
    assert _cubic_real_roots(np.nan, 1.0, 1.0, 1.0) is None


@pytest.mark.parametrize("seed", range(10))
def test_pencil_cubic_is_the_determinant(seed):
    rng = np.random.default_rng(seed)
    A, B = _random_sym(rng), _random_sym(rng)
    c = _pencil_cubic(_sym(A), _sym(B))
    for mu in rng.normal(size=5):
        assert np.polyval(c[::-1], mu) == pytest.approx(np.linalg.det(A + mu * B), abs=1e-12)


@pytest.mark.parametrize("seed", range(20))
def test_eig2_agrees_with_eigh(seed):
    rng = np.random.default_rng(seed)
    p, r, s = rng.normal(size=3) * (10.0 ** rng.integers(-3, 3))
    if seed == 0:
        r = 0.0  # already diagonal
    f, g = _eig2(p, r, s)
    w, V = np.linalg.eigh(np.array([[p, r], [r, s]]))
    assert np.allclose(f, w, atol=1e-14 * np.abs(w).max())
    M = np.array([[p, r], [r, s]])
    for fk, gk in zip(f, g):
        assert np.allclose(M @ gk, fk * np.array(gk), atol=1e-13 * np.abs(w).max())
        assert abs(np.hypot(*gk) - 1) < 1e-15


@pytest.mark.parametrize("v", [(1.0, 0, 0), (0, 1.0, 0), (0, 0, 1.0), (0.3, -2.0, 5.0), (1e-300, 1e-300, 0), (-1, -1, -1)])
def test_complement_is_an_orthonormal_basis(v):
    b0, b1 = _complement(v)
    u = np.array(v) / np.abs(v).max()
    B = np.array([b0, b1, u / np.linalg.norm(u)])
    assert np.allclose(B @ B.T, np.eye(3), atol=1e-15)


def _line_pair(l, m, sign=1.0):
    """The degenerate conic (l mᵀ + m lᵀ)/2 of two lines, or l lᵀ + m mᵀ (two complex lines) for sign -1."""
    l, m = np.asarray(l, float), np.asarray(m, float)
    return (np.outer(l, m) + np.outer(m, l)) / 2 if sign > 0 else np.outer(l, l) + np.outer(m, m)


def _same_points(a, b, tol=1e-9):
    """Two lists of projective points (3-vectors) are the same set up to scale and sign."""
    if len(a) != len(b):
        return False
    unit = lambda p: np.asarray(p) / np.linalg.norm(p)
    return all(min(1 - abs(unit(p) @ unit(q)) for q in b) < tol for p in a)


@pytest.mark.parametrize("seed", range(30))
def test_line_pair_points_agree_with_lapack(seed):
    rng = np.random.default_rng(seed)
    Q = _random_sym(rng)
    Q /= np.abs(Q).max()
    l, m = rng.normal(size=3), rng.normal(size=3)
    for sign in (1.0, -1.0):
        D = _line_pair(l, m, sign)
        D /= np.abs(D).max()
        got = _line_pair_points(_sym(D), _sym(Q), 1e-9)
        want = _conic_points(D, Q, 1e-9)
        assert got is not _RETRY
        assert _same_points(got, want)
        for p in got:  # independent truth: on both lines (or the real point of the complex pair) and on Q
            p = np.asarray(p) / np.linalg.norm(p)
            assert abs(p @ D @ p) < 1e-12
            if sign > 0:
                assert abs(p @ Q @ p) < 1e-12 and min(abs(p @ l), abs(p @ m)) < 1e-12 * np.linalg.norm(l + m)


def test_line_pair_points_leave_double_lines_and_tangency_to_lapack():
    l = np.array([0.3, -1.0, 0.5])
    assert _line_pair_points(_sym(np.outer(l, l)), _sym(np.eye(3)), 1e-9) is _RETRY  # a double line
    D = _line_pair(l, l + 1e-7 * np.array([1.0, 2.0, 3.0]))  # nearly a double line
    assert _line_pair_points(_sym(D / np.abs(D).max()), _sym(np.eye(3)), 1e-9) is _RETRY
    # a line tangent to the conic x² + y² - z² = 0 (the line x = z touches it at (1, 0, 1))
    Q = np.diag([1.0, 1.0, -1.0])
    D = _line_pair([1.0, 0.0, -1.0], [0.0, 1.0, 0.3])
    got = _line_pair_points(_sym(D), _sym(Q), 1e-9)
    assert _same_points(got, _conic_points(D, Q, 1e-9))
    assert any(1 - abs(np.asarray(p) @ np.array([1, 0, 1]) / np.linalg.norm(p) / np.sqrt(2)) < 1e-12 for p in got)


def _lapack_route(monkeypatch, pencil):
    """intersect_pencil with every closed form refused: ggev for the pencil, eigh for each member."""
    with monkeypatch.context() as mp:
        mp.setattr(gmanifold, "cubic_real_roots", lambda *c: None)
        mp.setattr(gmanifold, "line_pair_points", lambda D, Q, tol: _RETRY)
        return intersect_pencil(pencil)


def _same_q(a, b, tol=1e-10):
    return len(a) == len(b) and all(min(1 - abs(q @ r) for r in b) < tol for q in a)


@pytest.mark.parametrize("seed", range(40))
def test_intersect_pencil_agrees_with_the_lapack_route(monkeypatch, seed):
    rng = np.random.default_rng(seed)
    if seed % 2:  # a random pencil: any number (0, 2 or 4) of real points
        pencil, _ = np.linalg.qr(rng.normal(size=(8, 3)))
    else:  # the pencil of five exact poses of a four-bar: its two dyads are among the points
        fb = random_grashof_fourbar(rng)
        P, zeta = fb.coupler_pose(np.sort(rng.uniform(0, 2 * np.pi, 5)), fb.circuits()[0].sign)
        pencil = fit_manifold(manifold_rows(to_quaternion(P.real, P.imag, zeta))).pencil
    got, want = intersect_pencil(pencil), _lapack_route(monkeypatch, pencil)
    assert _same_q(got, want)
    for q in got:  # independent truth: unit, in the pencil, on both quadrics
        assert abs(np.linalg.norm(q) - 1) < 1e-12
        assert np.linalg.norm(q - pencil @ (pencil.T @ q)) < 1e-12
        assert abs(q @ G1 @ q) < 1e-12 and abs(q @ G2 @ q) < 1e-12


def test_intersect_pencil_counts_real_points_as_lapack_does(monkeypatch):
    counts = {}
    rng = np.random.default_rng(7)
    for _ in range(200):
        pencil, _ = np.linalg.qr(rng.normal(size=(8, 3)))
        got = intersect_pencil(pencil)
        assert _same_q(got, _lapack_route(monkeypatch, pencil))
        counts[len(got)] = counts.get(len(got), 0) + 1
    assert {0, 2, 4} <= set(counts)  # every case met


def test_degenerate_pencils_fall_back_to_lapack(monkeypatch):
    # a pencil whose second conic is itself degenerate (det Q2 = 0: μ = ∞ is a root) and one
    # where the two conics touch (a double root of the cubic): both go the LAPACK way, same answer
    q0 = q_from_rr(0.3 - 0.2j, 1.0 + 0.5j, 2.0)
    q0 /= np.linalg.norm(q0)
    grads = np.vstack([G1 @ q0, G2 @ q0, q0])
    v1 = scipy.linalg.null_space(grads)[:, 0]
    touching, _ = np.linalg.qr(np.column_stack([q0, v1, np.random.default_rng(2).normal(size=8)]))
    rng = np.random.default_rng(5)
    e = np.eye(8)
    # q6 alone is on neither quadric's support in Eq. 42's second condition: det Q2 = 0, a root at μ = ∞;
    # q8 alone is on both (an orientation condition only): det(Q1 + μ Q2) vanishes for every μ
    at_infinity = np.linalg.qr(np.column_stack([e[5], rng.normal(size=(8, 2))]))[0]
    everywhere = np.linalg.qr(np.column_stack([e[7], rng.normal(size=(8, 2))]))[0]
    ggev = []
    with monkeypatch.context() as mp:
        mp.setattr(gmanifold, "ggev_eigvals", lambda a, b: ggev.append(1) or gmanifold.scipy.linalg.eigvals(a, b))
        for pencil in (touching, at_infinity, everywhere):
            before = len(ggev)
            got = intersect_pencil(pencil)
            assert len(ggev) == before + 1  # the closed form refused: LAPACK found the pencil's roots
            assert _same_q(got, _lapack_route(monkeypatch, pencil), tol=1e-8)
            for q in got:
                assert abs(q @ G1 @ q) < 1e-9 and abs(q @ G2 @ q) < 1e-9
    # pencils on which a quadric vanishes identically: no conic to intersect
    for pencil in (np.column_stack([e[3], e[4], e[7]]), np.column_stack([e[0], e[6], e[1]])):
        assert intersect_pencil(pencil) == []


def test_polish_reaches_the_intersection_and_keeps_a_double_root():
    rng = np.random.default_rng(3)
    Q1, Q2 = np.diag([1.0, -1.0, 0.0]), np.diag([0.0, 1.0, -1.0])
    x, f1, f2 = _polish((1.0, 1.0, 1.0) + 1e-3 * rng.normal(size=3), Q1, Q2)
    assert abs(f1) < 1e-15 and abs(f2) < 1e-15 and np.allclose(np.abs(x), 3 ** -0.5, atol=1e-15)
    # x0² = x1 x2, x1² = 0: the conics touch at (0, 0, 1); J is singular there, the point is kept
    Q1, Q2 = np.array([[1.0, 0, 0], [0, 0, -0.5], [0, -0.5, 0]]), np.diag([0.0, 1.0, 0.0])
    x, f1, f2 = _polish((0.0, 0.0, 1.0), Q1, Q2)
    assert x == (0.0, 0.0, 1.0) and f1 == f2 == 0.0


@pytest.mark.parametrize("seed", range(6))
def test_the_fast_intersection_of_one_pencil_is_the_stacked_readable_one(seed):
    """pencil_points (Python floats, closed forms) against intersect_pencils (numpy on a stack of pencils)."""
    rng = np.random.default_rng(100 + seed)
    pencils = []
    for i in range(60):
        if i % 2:  # random pencils: 0, 2 or 4 real points
            pencils.append(np.linalg.qr(rng.normal(size=(8, 3)))[0])
        else:  # noisy poses of a four-bar
            fb = random_grashof_fourbar(rng)
            P, zeta = fb.coupler_pose(np.sort(rng.uniform(0, 2 * np.pi, 6)), fb.circuits()[0].sign)
            P = P + 0.01 * (rng.normal(size=6) + 1j * rng.normal(size=6))
            pencils.append(fit_manifold(manifold_rows(to_quaternion(P.real, P.imag, zeta))).pencil)
    q, valid = intersect_pencils(np.array(pencils))
    counts = set()
    for P, qi, vi in zip(pencils, q, valid):
        fast = [np.array(p) for p in gmanifold.pencil_points(P)]
        assert _same_q(fast, list(qi[vi]), tol=1e-10)
        counts.add(len(fast))
    assert {2, 4} <= counts  # pencils with two and with four real points (and some with none)
