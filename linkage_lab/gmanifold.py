"""Algebraic fitting of the generalized (G-) manifold (Eqs. 30-42).

Every dyad type constrains the planar quaternion Z of the coupler by one
homogeneous quadratic (Eq. 30),

    q1 (Z1²+Z2²) + q2 (Z1Z3 - Z2Z4) + q3 (Z2Z3 + Z1Z4) + q4 (Z1Z3 + Z2Z4)
      + q5 (Z2Z3 - Z1Z4) + q6 Z3Z4 + q7 (Z3² - Z4²) + q8 (Z3² + Z4²) = 0,

linear in q. Stacking one row per pose gives A q = 0 (Eqs. 31-41); the right
singular vectors of the smallest singular values span the candidate dyads,
which must also satisfy the two quadrics of Eq. 42

    q1 q6 + q2 q5 - q3 q4 = 0,    2 q1 q7 - q2 q4 - q3 q5 = 0.

Motion constraints (MOC) are linear rows C q = 0, imposed exactly by fitting in
the null space of C (notes, sec. 2). Two choices make the fit independent of
the coordinates: column 6 is fitted as 2 Z3 Z4 = sin ζ, so that turning the
fixed frame acts on q orthogonally, and every row is scaled to unit length, so
each pose weighs the same wherever it lies (the caller centres and scales the
positions).
"""

from __future__ import annotations

from dataclasses import dataclass

import cmath
import math

import numpy as np
import scipy.linalg
import scipy.linalg.lapack

from ._kernels.small import (RETRY, cubic_real_roots, ggev_eigvals, line_pair_points, pencil_cubic, polish_point,
                             sym_full, sym_of, sym_scaled)

__all__ = ["G1", "G2", "COLUMN_SCALE", "manifold_rows", "quadric_residuals", "ManifoldFit", "fit_manifold",
           "conic_points", "pencil_members", "intersect_pencils", "intersect_pencil", "pencil_points"]

# Eq. 42 as symmetric matrices: q^T G1 q = q1 q6 + q2 q5 - q3 q4, q^T G2 q = 2 q1 q7 - q2 q4 - q3 q5.
G1 = np.zeros((8, 8))
G1[0, 5] = G1[5, 0] = 0.5
G1[1, 4] = G1[4, 1] = 0.5
G1[2, 3] = G1[3, 2] = -0.5
G2 = np.zeros((8, 8))
G2[0, 6] = G2[6, 0] = 1.0
G2[1, 3] = G2[3, 1] = -0.5
G2[2, 4] = G2[4, 2] = -0.5

_G12 = np.vstack([G1, G2])  # both quadrics stacked: one product gives G1 P and G2 P

# Eq. 30's eight monomials as signed sums of the products Zi Zj (row 4 i + j of _ROW_MAP, 0-based):
# Z1²+Z2², Z1Z3-Z2Z4, Z2Z3+Z1Z4, Z1Z3+Z2Z4, Z2Z3-Z1Z4, Z3Z4, Z3²-Z4², Z3²+Z4²
_ROW_MAP = np.zeros((16, 8))
for _col, _terms in enumerate([((0, 0, 1), (1, 1, 1)), ((0, 2, 1), (1, 3, -1)), ((1, 2, 1), (0, 3, 1)),
                               ((0, 2, 1), (1, 3, 1)), ((1, 2, 1), (0, 3, -1)), ((2, 3, 1),),
                               ((2, 2, 1), (3, 3, -1)), ((2, 2, 1), (3, 3, 1))]):
    for _i, _j, _sign in _terms:
        _ROW_MAP[4 * _i + _j, _col] = _sign

# Fitted coefficients are q' = S^-1 q with column 6 doubled (see module docstring).
COLUMN_SCALE = np.array([1, 1, 1, 1, 1, 2, 1, 1], dtype=float)


def manifold_rows(Z: np.ndarray) -> np.ndarray:
    """Rows of A, one per pose (Eqs. 34-41).

    Parameters
    ----------
    Z : array (..., N, 4)
        Planar quaternions of the poses.

    Returns
    -------
    ndarray (..., N, 8)
        The rows of A (Eq. 41), so that A q = 0 for a dyad q through every pose.

    Examples
    --------
    >>> from linkage_lab.quaternion import to_quaternion
    >>> manifold_rows(to_quaternion([2.0], [0.0], [0.0])).tolist()
    [[1.0, 0.0, 1.0, 0.0, -1.0, 0.0, -1.0, 1.0]]
    """
    Z = Z if isinstance(Z, np.ndarray) and Z.ndim >= 2 else np.atleast_2d(Z)
    # every entry is a sum of at most two products Zi Zj: all products at once, then the signs of Eq. 30
    products = (Z[..., :, None] * Z[..., None, :]).reshape(Z.shape[:-1] + (16,))
    return products @ _ROW_MAP


def quadric_residuals(q: np.ndarray) -> np.ndarray:
    """The two conditions of Eq. 42 at q (zero for a physical dyad).

    Parameters
    ----------
    q : array (..., 8)

    Returns
    -------
    ndarray (..., 2)
        q^T G1 q and q^T G2 q.

    Examples
    --------
    >>> from linkage_lab.dyads import q_from_rr
    >>> bool(np.abs(quadric_residuals(q_from_rr(1 + 2j, -1 + 0.5j, 2.0))).max() < 1e-12)
    True
    """
    q = np.asarray(q, dtype=float)
    return np.array([q @ G1 @ q, q @ G2 @ q])


@dataclass(frozen=True)
class ManifoldFit:
    """Result of the constrained SVD of A (of one fit, or of a stack of fits: leading batch axes).

    Attributes
    ----------
    singular_values : ndarray (..., dimension)
        Singular values of A restricted to the MOC null space, descending.
    pencil : ndarray (..., 8, 3)
        q-space basis of the pencil: the right singular vectors of the three
        smallest singular values, mapped back through the MOC null space (orthonormal).
    dimension : int
        Dimension of the q-space the fit lives in (8 minus the MOC rows).

    Examples
    --------
    >>> from linkage_lab.mechanisms import random_grashof_fourbar
    >>> from linkage_lab.quaternion import to_quaternion
    >>> fb = random_grashof_fourbar(np.random.default_rng(0))
    >>> P, zeta = fb.coupler_pose(np.linspace(0, 5, 6), 1)
    >>> fit = fit_manifold(manifold_rows(to_quaternion(P.real, P.imag, zeta)))
    >>> fit.pencil.shape, bool(fit.singular_values[-2:].max() < 1e-9)   # six exact poses: both dyads fit
    ((8, 3), True)
    """

    singular_values: np.ndarray
    pencil: np.ndarray
    dimension: int

    @property
    def free_directions(self):
        """Number of (numerically) zero singular values: more than 3 leaves a family of dyads.

        An int for one fit, an int array (...) for a stack.
        """
        s = self.singular_values
        if s.ndim == 1:  # one fit: eight plain floats
            s = s.tolist()
            floor = 1e-9 * max(s[0], 1e-300)
            return sum(v <= floor for v in s)
        return (s <= 1e-9 * np.maximum(s[..., :1], 1e-300)).sum(-1)


def fit_manifold(A: np.ndarray, C: np.ndarray | None = None) -> ManifoldFit:
    """Constrained least-squares fit: min |A q| over q = N y, |y| = 1, C N = 0 (with leading batch axes).

    The columns are scaled (column 6 doubled, see the module docstring) and
    every row to unit length; the pencil is the three right singular vectors of
    least singular value in the constraints' null space (Eqs. 39-41), made
    orthonormal in q-space. Fewer rows than unknowns are padded with zero rows.

    Parameters
    ----------
    A : ndarray (..., N, 8)
        The rows of :func:`manifold_rows`, one fit or a stack of fits.
    C : ndarray (c, 8), optional
        The MOC rows (:func:`linkage_lab.dyads.motion_constraint_rows`), held
        exactly, the same for every fit of a stack.

    Returns
    -------
    ManifoldFit
        Singular values (..., dimension) and pencils (..., 8, 3).

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> fit = fit_manifold(rng.normal(size=(5, 8)))
    >>> fit.pencil.shape, fit.dimension
    ((8, 3), 8)
    >>> fit_manifold(rng.normal(size=(4, 2, 6, 8))).pencil.shape   # a stack of fits
    (4, 2, 8, 3)
    """
    A = np.asarray(A, dtype=float) * COLUMN_SCALE
    A = A / np.sqrt(np.einsum("...ij,...ij->...i", A, A))[..., None]  # unit rows
    if C is None or len(C) == 0:
        N = None
        AN, dim = A, 8
    else:
        C = np.asarray(C, dtype=float) / COLUMN_SCALE
        N = scipy.linalg.null_space(C)
        AN, dim = A @ N, N.shape[1]
    if AN.shape[-2] < dim:
        AN = np.concatenate([AN, np.zeros(AN.shape[:-2] + (dim - AN.shape[-2], dim))], axis=-2)
    if AN.ndim == 2:  # one fit: LAPACK's gesdd as numpy's svd calls it, without numpy's wrapper
        _, s, Vt, info = scipy.linalg.lapack.dgesdd(AN, compute_uv=1, full_matrices=0)
        if info != 0:
            _, s, Vt = np.linalg.svd(AN, full_matrices=False)
    else:
        _, s, Vt = np.linalg.svd(AN, full_matrices=False)
    Y = np.swapaxes(Vt[..., -3:, :], -1, -2)
    pencil = _orthonormal((Y if N is None else N @ Y) * COLUMN_SCALE[:, None])
    return ManifoldFit(singular_values=s, pencil=pencil, dimension=dim)


# -- the pencil's intersection with the quadrics of Eq. 42 ---------------------------------------
# The readable form works on stacks of pencils (leading batch axes) with numpy's linear algebra;
# pencil_points is its fast form for one pencil, on Python floats (linkage_lab._kernels.small).
def _sorted_eigh(D: np.ndarray):
    """eigh of symmetric matrices (..., 3, 3), eigenvalues by decreasing magnitude."""
    w, V = np.linalg.eigh(D)
    order = np.argsort(-np.abs(w), axis=-1)
    return np.take_along_axis(w, order, -1), np.take_along_axis(V, order[..., None, :], -1)


def _line_points(line: np.ndarray, Q: np.ndarray, tol: float):
    """Up to two real points of the conic Q on each line: (..., 2, 3) and validity (..., 2).

    The line's points are s b0 + t b1 for an orthonormal basis (b0, b1) of the
    plane orthogonal to ``line``; there Q is a 2x2 form whose signature gives two
    points, a double point (tangency) or none.
    """
    _, _, Vt = np.linalg.svd(line[..., None, :])
    basis = np.swapaxes(Vt[..., 1:, :], -1, -2)  # (..., 3, 2)
    M = np.swapaxes(basis, -1, -2) @ Q @ basis
    f, g = np.linalg.eigh(M)
    fs = np.abs(f).max(axis=-1)
    f0, f1 = f[..., 0], f[..., 1]
    tangent = (np.abs(f0) <= tol * fs) | (np.abs(f1) <= tol * fs)
    cross = ~tangent & (f0 * f1 < 0)
    a, b = np.sqrt(np.abs(f1)), np.sqrt(np.abs(f0))
    g0, g1 = g[..., :, 0], g[..., :, 1]
    k = np.where(np.abs(f0) <= np.abs(f1), 0, 1)
    gt = np.where((k == 0)[..., None], g0, g1)
    p1 = np.where(tangent[..., None], gt, a[..., None] * g0 + b[..., None] * g1)
    p2 = a[..., None] * g0 - b[..., None] * g1
    pts = np.stack([basis @ p1[..., None], basis @ p2[..., None]], axis=-3)[..., 0]
    ok = np.stack([tangent | cross, cross], axis=-1) & (fs > 0)[..., None]
    return pts, ok


def conic_points(D: np.ndarray, Q: np.ndarray, tol: float = 1e-9):
    """Real points of the degenerate conic D (a line pair) on the conic Q, with leading batch axes.

    D = λ0 v0 v0ᵀ + λ1 v1 v1ᵀ (+ λ2 v2 v2ᵀ, λ2 ≈ 0): a double line v0 where
    |λ1| <= tol |λ0|; two real lines √|λ0| v0 ± √|λ1| v1 where λ0 λ1 < 0; else two
    complex lines meeting in the one real point v2. Each line meets Q in up to two
    real points.

    Parameters
    ----------
    D, Q : ndarray (..., 3, 3)
        Symmetric; D degenerate.
    tol : float
        Relative tolerance of a double line or tangency.

    Returns
    -------
    points : ndarray (..., 4, 3)
    valid : ndarray of bool (..., 4)
        Which points are real points of both.

    Examples
    --------
    The lines x = ±y meet the circle x² + y² = 2 z² in (±1, ±1, 1):

    >>> pts, ok = conic_points(np.diag([1.0, -1.0, 0.0]), np.diag([1.0, 1.0, -2.0]))
    >>> ok.tolist(), sorted(np.round(np.abs(pts / pts[:, 2:]), 12).tolist()) == [[1.0, 1.0, 1.0]] * 4
    ([True, True, True, True], True)
    """
    w, V = _sorted_eigh(D)
    scale = np.abs(w[..., 0])
    double = np.abs(w[..., 1]) <= tol * scale
    two = ~double & (w[..., 0] * w[..., 1] < 0)
    single = ~double & ~two
    a, b = np.sqrt(np.abs(w[..., 0]))[..., None], np.sqrt(np.abs(w[..., 1]))[..., None]
    V0, V1, V2 = V[..., :, 0], V[..., :, 1], V[..., :, 2]
    line1 = np.where(double[..., None], V0, a * V0 + b * V1)
    line2 = a * V0 - b * V1
    p1, ok1 = _line_points(line1, Q, tol)
    p2, ok2 = _line_points(np.where(two[..., None], line2, V0), Q, tol)
    pts = np.concatenate([p1, p2], axis=-2)
    ok = np.concatenate([ok1 & (double | two)[..., None], ok2 & two[..., None]], axis=-1)
    # two complex lines meeting in one real point
    on_q = np.abs(np.einsum("...i,...ij,...j->...", V2, Q, V2)) <= 1e-8 * np.abs(Q).max(axis=(-1, -2))
    pts[..., 0, :] = np.where(single[..., None], V2, pts[..., 0, :])
    ok[..., 0] = np.where(single, on_q, ok[..., 0])
    ok &= (scale > 0)[..., None]
    return pts, ok


def pencil_members(Q1: np.ndarray, Q2: np.ndarray):
    """The degenerate members α Q1 + β Q2 (max(|α|, |β|) = 1) of a pencil of conics, with leading batch axes.

    det(Q1 + μ Q2) = c0 + c1 μ + c2 μ² + c3 μ³ (its coefficients from four values of
    μ), made monic in μ or, where c3 is the smaller end, in ν = 1/μ; its roots are
    the eigenvalues of the companion matrix.

    Parameters
    ----------
    Q1, Q2 : ndarray (..., 3, 3)
        Symmetric.

    Returns
    -------
    alpha, beta : ndarray (..., 3)
    real : ndarray of bool (..., 3)
        Which roots are real.

    Examples
    --------
    >>> alpha, beta, real = pencil_members(np.diag([1.0, 2.0, 3.0]), -np.eye(3))
    >>> sorted(np.round(beta / alpha, 12).tolist()), real.tolist()  # α diag(1, 2, 3) - β I singular: β/α = 1, 2, 3
    ([1.0, 2.0, 3.0], [True, True, True])
    """
    mus = np.array([-1.0, 0.0, 1.0, 2.0])
    dets = np.linalg.det(Q1[..., None, :, :] + mus[:, None, None] * Q2[..., None, :, :])  # (..., 4)
    c = dets @ np.linalg.inv(np.vander(mus, 4, increasing=True)).T
    in_mu = np.abs(c[..., 3]) >= np.abs(c[..., 0])
    lead = np.where(in_mu, c[..., 3], c[..., 0])
    lead = np.where(lead == 0, 1.0, lead)
    # monic cubic in μ (or in ν = 1/μ): x³ + p2 x² + p1 x + p0
    p2 = np.where(in_mu, c[..., 2], c[..., 1]) / lead
    p1 = np.where(in_mu, c[..., 1], c[..., 2]) / lead
    p0 = np.where(in_mu, c[..., 0], c[..., 3]) / lead
    comp = np.zeros(c.shape[:-1] + (3, 3))
    comp[..., 0, :] = np.stack([-p2, -p1, -p0], axis=-1)
    comp[..., 1, 0] = comp[..., 2, 1] = 1.0
    roots = np.linalg.eigvals(comp)  # (..., 3)
    real = np.abs(roots.imag) <= 1e-8 * np.maximum(1.0, np.abs(roots))
    r = roots.real
    big = np.abs(r) > 1
    safe = np.where(big, r, 1.0)
    # in μ: (1, μ) or (1/μ, 1); in ν: (ν, 1) or (1, 1/ν)
    im = in_mu[..., None]
    alpha = np.where(im, np.where(big, 1 / safe, 1.0), np.where(big, 1.0, r))
    beta = np.where(im, np.where(big, 1.0, r), np.where(big, 1 / safe, 1.0))
    return alpha, beta, real


def _polish(x: np.ndarray, Q1: np.ndarray, Q2: np.ndarray, ok: np.ndarray, steps: int = 4) -> np.ndarray:
    """Gauss-Newton on x^T Q1 x = x^T Q2 x = 0, |x| = 1, for points x (..., k, 3); ``ok`` marks the real ones."""
    x = x / np.where(ok, np.linalg.norm(x, axis=-1), 1.0)[..., None]
    active = ok.copy()
    eye = np.eye(3)
    for _ in range(steps):
        a = np.einsum("...ij,...kj->...ki", Q1, x)
        b = np.einsum("...ij,...kj->...ki", Q2, x)
        F = np.stack([(a * x).sum(-1), (b * x).sum(-1), np.zeros(x.shape[:-1])], axis=-1)
        J = np.stack([2 * a, 2 * b, x], axis=-2)
        singular = np.linalg.det(J) == 0
        active &= ~singular
        J = np.where(active[..., None, None], J, eye)
        dx = np.linalg.solve(J, np.where(active[..., None], -F, 0.0)[..., None])[..., 0]
        x = x + dx
        x = x / np.where(ok, np.linalg.norm(x, axis=-1), 1.0)[..., None]
    return x


def intersect_pencils(pencil: np.ndarray, tol: float = 1e-9):
    """Real points of pencils span(pencil) on both quadrics of Eq. 42, with leading batch axes.

    In pencil coordinates λ (q = pencil @ λ) the two quadrics are conics Q1, Q2 of
    the projective plane. A real degenerate member D = α Q1 + β Q2 of their pencil
    (:func:`pencil_members`) is a pair of lines through all common points;
    intersecting each line with a conic (:func:`conic_points`) gives every real
    point, with no affine chart whose line at infinity could hide a root. The
    member with the most real points sees them all; each point is polished by
    Gauss-Newton and repeated roots are merged.

    Parameters
    ----------
    pencil : ndarray (..., 8, 3)
        Orthonormal bases of the pencils (:attr:`ManifoldFit.pencil`).
    tol : float
        Relative tolerance of a double line or tangency.

    Returns
    -------
    q : ndarray (..., 4, 8)
        Unit q of each point.
    valid : ndarray of bool (..., 4)
        Which slots hold a real point (at most four).

    Examples
    --------
    Five poses of a moving body: a known RR dyad is among the solutions.

    >>> from linkage_lab.quaternion import to_quaternion
    >>> rng = np.random.default_rng(1)
    >>> a, b, u, v, l = 0.3, -0.2, 1.0, 0.5, 2.0  # fixed pivot, moving pivot, length
    >>> phi = rng.uniform(0, 2 * np.pi, 5); zeta = rng.uniform(-1, 1, 5)
    >>> B = a + 1j * b + l * np.exp(1j * phi)  # moving pivot in the fixed frame
    >>> d = B - (u + 1j * v) * np.exp(1j * zeta)  # frame origin
    >>> fit = fit_manifold(manifold_rows(to_quaternion(d.real, d.imag, zeta)))
    >>> q, valid = intersect_pencils(fit.pencil[None])
    >>> any(np.allclose(p[[2, 4]] / p[0], [u, a]) for p in q[0][valid[0]])
    True
    """
    P = pencil
    Q1 = np.swapaxes(P, -1, -2) @ G1 @ P
    Q2 = np.swapaxes(P, -1, -2) @ G2 @ P
    n1 = np.abs(Q1).max(axis=(-1, -2))
    n2 = np.abs(Q2).max(axis=(-1, -2))
    good = (n1 > 0) & (n2 > 0)
    Q1 = Q1 / np.where(good, n1, 1.0)[..., None, None]  # each conic to unit size
    Q2 = Q2 / np.where(good, n2, 1.0)[..., None, None]
    alpha, beta, real = pencil_members(Q1, Q2)
    D = alpha[..., None, None] * Q1[..., None, :, :] + beta[..., None, None] * Q2[..., None, :, :]  # (..., 3, 3, 3)
    other = np.where((np.abs(alpha) >= np.abs(beta))[..., None, None], Q2[..., None, :, :], Q1[..., None, :, :])
    pts, ok = conic_points(D, other, tol)  # (..., 3 members, 4, 3)
    ok &= real[..., None]
    best = np.argmax(ok.sum(-1), axis=-1)  # the degenerate member with the most real points sees them all
    pts = np.take_along_axis(pts, best[..., None, None, None], -3)[..., 0, :, :]
    ok = np.take_along_axis(ok, best[..., None, None], -2)[..., 0, :] & good[..., None]
    lam = _polish(pts, Q1, Q2, ok)
    r1 = np.abs(np.einsum("...ki,...ij,...kj->...k", lam, Q1, lam))
    r2 = np.abs(np.einsum("...ki,...ij,...kj->...k", lam, Q2, lam))
    ok &= (r1 <= 1e-6) & (r2 <= 1e-6)
    q = np.einsum("...ij,...kj->...ki", P, lam)
    q = q / np.where(ok, np.linalg.norm(q, axis=-1), 1.0)[..., None]
    keep = np.zeros_like(ok)
    for j in range(4):  # merge repeated roots, keeping the first
        dup = np.zeros(ok.shape[:-1], dtype=bool)
        for i in range(j):
            dup |= keep[..., i] & (np.abs(np.abs((q[..., i, :] * q[..., j, :]).sum(-1)) - 1) < 1e-9)
        keep[..., j] = ok[..., j] & ~dup
    return q, keep


def intersect_pencil(pencil: np.ndarray, tol: float = 1e-9) -> list[np.ndarray]:
    """Real points of one pencil span(pencil) on both quadrics of Eq. 42: :func:`intersect_pencils` for one.

    Computed by :func:`pencil_points`, the fast form for one pencil (tested
    against :func:`intersect_pencils` in tests/test_gmanifold.py).

    Parameters
    ----------
    pencil : ndarray (8, 3)
        A basis of the pencil (:attr:`ManifoldFit.pencil`).
    tol : float
        Relative tolerance of a double line or tangency.

    Returns
    -------
    list of ndarray (8,)
        Unit q of every real point, at most four.

    Examples
    --------
    Five poses of a moving body give the pencil of its dyads; a known RR dyad
    is among the solutions:

    >>> from linkage_lab.quaternion import to_quaternion
    >>> rng = np.random.default_rng(1)
    >>> a, b, u, v, l = 0.3, -0.2, 1.0, 0.5, 2.0  # fixed pivot, moving pivot, length
    >>> phi = rng.uniform(0, 2 * np.pi, 5); zeta = rng.uniform(-1, 1, 5)
    >>> B = a + 1j * b + l * np.exp(1j * phi)  # moving pivot in the fixed frame
    >>> d = B - (u + 1j * v) * np.exp(1j * zeta)  # frame origin
    >>> fit = fit_manifold(manifold_rows(to_quaternion(d.real, d.imag, zeta)))
    >>> qs = [q / q[0] for q in intersect_pencil(fit.pencil)]
    >>> any(np.allclose(q[[2, 4]], [u, a]) for q in qs)
    True
    """
    return [np.array(q) for q in pencil_points(_orthonormal(np.asarray(pencil, dtype=float)), tol)]


def _orthonormal(M: np.ndarray) -> np.ndarray:
    """The Q of a QR decomposition of M (..., 8, 3), as numpy's qr computes it (one M: LAPACK's geqrf, then
    orgqr, without numpy's wrapper)."""
    if M.ndim != 2:
        return np.linalg.qr(M)[0]
    qr, tau, _, info = scipy.linalg.lapack.dgeqrf(M)
    if info == 0:
        Q, _, info = scipy.linalg.lapack.dorgqr(qr, tau)
        if info == 0:
            return Q
    return np.linalg.qr(M)[0]


def pencil_points(P: np.ndarray, tol: float = 1e-9) -> list[list[float]]:
    """:func:`intersect_pencils` for one orthonormal pencil P (8, 3), fast: unit q vectors as lists of floats.

    The same steps on Python floats (closed forms of :mod:`linkage_lab._kernels.small`:
    the cubic det(Q1 + μ Q2) = 0, each line pair by its adjugate and 2x2
    eigen-decompositions, the polish by Cramer's rule). Where a closed form is
    unreliable -- a root of the cubic near infinity or nearly double (tangent
    conics), a member near a double line -- LAPACK decides (``ggev``, and
    :func:`conic_points`). With orthonormal columns |P λ| = |λ|, and q · r = λ · ρ:
    the points are unit and told apart in pencil coordinates.

    Parameters
    ----------
    P : ndarray (8, 3)
        Orthonormal columns.
    tol : float
        As in :func:`intersect_pencils`.

    Returns
    -------
    list of list of 8 float

    Examples
    --------
    >>> rng = np.random.default_rng(1)
    >>> P = np.linalg.qr(rng.normal(size=(8, 3)))[0]
    >>> all(abs(np.hypot.reduce(q) - 1) < 1e-12 for q in pencil_points(P))
    True
    """
    Q1, Q2 = np.matmul(P.T, (_G12 @ P).reshape(2, 8, 3)).tolist()  # Pᵀ G1 P and Pᵀ G2 P
    A, B = sym_of(Q1), sym_of(Q2)
    n1, n2 = max(map(abs, A)), max(map(abs, B))
    if n1 == 0 or n2 == 0:
        return []
    A, B = sym_scaled(A, 1 / n1), sym_scaled(B, 1 / n2)  # each conic to unit size
    S1, S2 = sym_full(A), sym_full(B)
    mus = cubic_real_roots(*pencil_cubic(A, B))  # det(Q1 + μ Q2) = 0 in closed form
    if mus is None:  # a root near infinity or a (nearly) double root: LAPACK's ggev
        mus = ggev_eigvals(np.array(S1), -np.array(S2)).tolist()
    candidates: list[tuple[int, list]] = []
    for mu in mus:
        if isinstance(mu, complex):  # from ggev
            if not cmath.isfinite(mu):
                mu = math.inf
            elif abs(mu.imag) > 1e-8 * max(1.0, abs(mu)):
                continue
            else:
                mu = mu.real
        if not math.isfinite(mu):  # ggev's infinite eigenvalue: Q2 itself is degenerate
            D, other = B, A
        elif abs(mu) <= 1:
            D, other = (A[0] + mu * B[0], A[1] + mu * B[1], A[2] + mu * B[2], A[3] + mu * B[3], A[4] + mu * B[4],
                        A[5] + mu * B[5]), B
        else:
            D, other = (A[0] / mu + B[0], A[1] / mu + B[1], A[2] / mu + B[2], A[3] / mu + B[3], A[4] / mu + B[4],
                        A[5] / mu + B[5]), A
        pts = line_pair_points(D, other, tol)
        if pts is RETRY:  # near a double line: LAPACK's eigh decides
            found, ok = conic_points(np.array(sym_full(D)), np.array(sym_full(other)), tol)
            pts = [tuple(p) for p, o in zip(found.tolist(), ok.tolist()) if o]
        candidates.append((len(pts), pts))
        if len(pts) == 4:  # no member has more: the choice below would be this one
            break
    if not candidates:
        return []
    # the degenerate member with the most real points sees them all
    _, pts = max(candidates, key=lambda c: c[0])
    lams: list[tuple] = []
    for p in pts:
        lam, f1, f2 = polish_point(p, S1, S2)
        if abs(f1) > 1e-6 or abs(f2) > 1e-6:
            continue
        for r in lams:
            if abs(abs(lam[0] * r[0] + lam[1] * r[1] + lam[2] * r[2]) - 1) < 1e-9:
                break  # a repeated root
        else:
            lams.append(lam)
    return (np.array(lams) @ P.T).tolist() if lams else []  # q = pencil @ λ, one a row
