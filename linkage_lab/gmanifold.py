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

import math

import numpy as np
import scipy.linalg
import scipy.linalg.lapack

# Eq. 42 as symmetric matrices: q^T G1 q = q1 q6 + q2 q5 - q3 q4, q^T G2 q = 2 q1 q7 - q2 q4 - q3 q5.
G1 = np.zeros((8, 8))
G1[0, 5] = G1[5, 0] = 0.5
G1[1, 4] = G1[4, 1] = 0.5
G1[2, 3] = G1[3, 2] = -0.5
G2 = np.zeros((8, 8))
G2[0, 6] = G2[6, 0] = 1.0
G2[1, 3] = G2[3, 1] = -0.5
G2[2, 4] = G2[4, 2] = -0.5

# Fitted coefficients are q' = S^-1 q with column 6 doubled (see module docstring).
_COLUMN_SCALE = np.array([1, 1, 1, 1, 1, 2, 1, 1], dtype=float)


def manifold_rows(Z: np.ndarray) -> np.ndarray:
    """Rows of A, one per pose (Eqs. 34-41).

    Examples
    --------
    >>> from linkage_lab.quaternion import to_quaternion
    >>> manifold_rows(to_quaternion([2.0], [0.0], [0.0])).tolist()
    [[1.0, 0.0, 1.0, 0.0, -1.0, 0.0, -1.0, 1.0]]
    """
    Z = np.atleast_2d(Z)
    Z1, Z2, Z3, Z4 = Z[..., 0], Z[..., 1], Z[..., 2], Z[..., 3]
    return np.stack([Z1**2 + Z2**2, Z1 * Z3 - Z2 * Z4, Z2 * Z3 + Z1 * Z4, Z1 * Z3 + Z2 * Z4,
                     Z2 * Z3 - Z1 * Z4, Z3 * Z4, Z3**2 - Z4**2, Z3**2 + Z4**2], axis=-1)


def quadric_residuals(q: np.ndarray) -> np.ndarray:
    """The two conditions of Eq. 42 at q (zero for a physical dyad)."""
    q = np.asarray(q, dtype=float)
    return np.array([q @ G1 @ q, q @ G2 @ q])


@dataclass(frozen=True)
class ManifoldFit:
    """Result of the constrained SVD of A.

    Attributes
    ----------
    singular_values : ndarray
        Singular values of A restricted to the MOC null space, descending.
    pencil : ndarray (8, 3)
        q-space basis of the pencil: the right singular vectors of the three
        smallest singular values, mapped back through the MOC null space.
    dimension : int
        Dimension of the q-space the fit lives in (8 minus the MOC rows).
    """

    singular_values: np.ndarray
    pencil: np.ndarray
    dimension: int

    @property
    def free_directions(self) -> int:
        """Number of (numerically) zero singular values: more than 3 leaves a family of dyads."""
        s = self.singular_values
        return int(np.sum(s <= 1e-9 * max(s[0], 1e-300)))


def fit_manifold(A: np.ndarray, C: np.ndarray | None = None) -> ManifoldFit:
    """Constrained least-squares fit: min |A q| over q = N y, |y| = 1, C N = 0.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> fit = fit_manifold(rng.normal(size=(5, 8)))
    >>> fit.pencil.shape, fit.dimension
    ((8, 3), 8)
    """
    A = np.asarray(A, dtype=float) * _COLUMN_SCALE
    A = A / np.linalg.norm(A, axis=1, keepdims=True)
    if C is None or len(C) == 0:
        N = np.eye(8)
    else:
        C = np.asarray(C, dtype=float) / _COLUMN_SCALE
        N = scipy.linalg.null_space(C)
    AN = A @ N
    dim = N.shape[1]
    if AN.shape[0] < dim:
        AN = np.vstack([AN, np.zeros((dim - AN.shape[0], dim))])
    _, s, Vt = np.linalg.svd(AN, full_matrices=False)
    Y = Vt[-3:].T
    pencil = (N @ Y) * _COLUMN_SCALE[:, None]
    pencil, _ = np.linalg.qr(pencil)
    return ManifoldFit(singular_values=s, pencil=pencil, dimension=dim)


def _conic_points(D: np.ndarray, Q: np.ndarray, tol: float) -> list[np.ndarray]:
    """Real points of the degenerate conic D (a line pair) that lie on the conic Q."""
    w, V = np.linalg.eigh(D)
    order = np.argsort(-np.abs(w))
    w, V = w[order], V[:, order]
    scale = abs(w[0])
    if scale == 0:
        return []
    lines = []
    if abs(w[1]) <= tol * scale:  # a double line
        lines.append(V[:, 0])
    elif w[0] * w[1] < 0:  # two real lines
        a, b = np.sqrt(abs(w[0])), np.sqrt(abs(w[1]))
        lines += [a * V[:, 0] + b * V[:, 1], a * V[:, 0] - b * V[:, 1]]
    else:  # two complex lines meeting in one real point
        p = V[:, 2]
        return [p] if abs(p @ Q @ p) <= 1e-8 * np.abs(Q).max() else []
    points = []
    for line in lines:
        basis = _line_basis(line)  # (3, 2): points s b0 + t b1 on the line
        M = basis.T @ Q @ basis
        f, g = np.linalg.eigh(M)
        fs = np.abs(f).max()
        if fs == 0:
            continue
        if abs(f[0]) <= tol * fs or abs(f[1]) <= tol * fs:  # tangent: one double point
            k = 0 if abs(f[0]) <= abs(f[1]) else 1
            points.append(basis @ g[:, k])
        elif f[0] * f[1] < 0:
            a, b = np.sqrt(abs(f[1])), np.sqrt(abs(f[0]))
            points += [basis @ (a * g[:, 0] + b * g[:, 1]), basis @ (a * g[:, 0] - b * g[:, 1])]
    return points


def _solve3(J, b):
    """x with J x = b for a 3x3 J (nested sequences), Gaussian elimination with partial pivoting.

    None if a pivot vanishes (as LAPACK's ``gesv`` refuses an exactly singular J).
    Unrolled: each row keeps only the entries later steps read.
    """
    r0, r1, r2 = (*J[0], b[0]), (*J[1], b[1]), (*J[2], b[2])
    if abs(r1[0]) > abs(r0[0]):  # the first row of largest |pivot|, as max() picks it
        if abs(r2[0]) > abs(r1[0]):
            r0, r2 = r2, r0
        else:
            r0, r1 = r1, r0
    elif abs(r2[0]) > abs(r0[0]):
        r0, r2 = r2, r0
    p = r0[0]
    if p == 0.0:
        return None
    f = r1[0] / p
    if f:
        r1 = (0.0, r1[1] - f * r0[1], r1[2] - f * r0[2], r1[3] - f * r0[3])
    f = r2[0] / p
    if f:
        r2 = (0.0, r2[1] - f * r0[1], r2[2] - f * r0[2], r2[3] - f * r0[3])
    if abs(r2[1]) > abs(r1[1]):
        r1, r2 = r2, r1
    if r1[1] == 0.0:
        return None
    f = r2[1] / r1[1]
    if f:
        r2 = (0.0, 0.0, r2[2] - f * r1[2], r2[3] - f * r1[3])
    if r2[2] == 0.0:
        return None
    x2 = r2[3] / r2[2]
    x1 = (r1[3] - r1[2] * x2) / r1[1]
    x0 = (r0[3] - r0[1] * x1 - r0[2] * x2) / r0[0]
    return x0, x1, x2


def _polish(x: np.ndarray, Q1: np.ndarray, Q2: np.ndarray, steps: int = 4) -> np.ndarray:
    """Gauss-Newton on x^T Q1 x = x^T Q2 x = 0 with |x| = 1 (3-vectors, in plain floats).

    A step is taken only while it lowers the residual: at a double root J is
    singular, so the better point is kept and the polish never steps away.
    """
    (A0, A1, A2), (B0, B1, B2) = Q1.tolist(), Q2.tolist()

    def residual(v0, v1, v2):
        a = (A0[0] * v0 + A0[1] * v1 + A0[2] * v2, A1[0] * v0 + A1[1] * v1 + A1[2] * v2,
             A2[0] * v0 + A2[1] * v1 + A2[2] * v2)
        b = (B0[0] * v0 + B0[1] * v1 + B0[2] * v2, B1[0] * v0 + B1[1] * v1 + B1[2] * v2,
             B2[0] * v0 + B2[1] * v1 + B2[2] * v2)
        return a, b, a[0] * v0 + a[1] * v1 + a[2] * v2, b[0] * v0 + b[1] * v1 + b[2] * v2

    v0, v1, v2 = x.tolist()
    n = math.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
    x = (v0 / n, v1 / n, v2 / n)
    a, b, f1, f2 = residual(*x)
    best = math.hypot(f1, f2)
    for _ in range(steps):
        dx = _solve3(((2 * a[0], 2 * a[1], 2 * a[2]), (2 * b[0], 2 * b[1], 2 * b[2]), x), (-f1, -f2, 0.0))
        if dx is None:
            break
        y0, y1, y2 = x[0] + dx[0], x[1] + dx[1], x[2] + dx[2]
        n = math.sqrt(y0 * y0 + y1 * y1 + y2 * y2)
        y = (y0 / n, y1 / n, y2 / n)
        ya, yb, g1, g2 = residual(*y)
        r = math.hypot(g1, g2)
        if not r < best:
            break
        x, a, b, f1, f2, best = y, ya, yb, g1, g2, r
    return np.array(x)


def _eigvals(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``scipy.linalg.eigvals(a, b)`` through LAPACK's ggev directly (same values, less overhead)."""
    alphar, alphai, beta, *_, info = scipy.linalg.lapack.dggev(a, b, compute_vl=0, compute_vr=0)
    if info != 0:
        return scipy.linalg.eigvals(a, b)
    alpha = alphar + 1j * alphai if np.any(alphai != 0) else alphar
    w = np.empty_like(alpha)
    nonzero = beta != 0
    w[nonzero] = alpha[nonzero] / beta[nonzero]
    w[~nonzero & (alpha != 0)] = np.inf
    w[~nonzero & (alpha == 0)] = np.nan
    return w


def _line_basis(line: np.ndarray) -> np.ndarray:
    """``scipy.linalg.null_space(line[None, :])`` for a non-zero 3-vector: (3, 2)."""
    _, s, Vt = np.linalg.svd(line[None, :])
    if not s[0] > 0:
        return scipy.linalg.null_space(line[None, :])
    return Vt[1:].T


def intersect_pencil(pencil: np.ndarray, tol: float = 1e-9) -> list[np.ndarray]:
    """Real points of the pencil span(pencil) on both quadrics of Eq. 42.

    In pencil coordinates λ (q = pencil @ λ) the two quadrics are conics of the
    projective plane. A real degenerate member D = Q1 + μ Q2 of their pencil
    (a real generalized eigenvalue) is a pair of lines through all common
    points; intersecting each line with a conic gives every real point, with no
    affine chart whose line at infinity could hide a root. Each point is
    polished by Gauss-Newton and duplicates are merged.

    Returns
    -------
    list of ndarray (8,)
        Unit q vectors, up to four.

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
    Q1 = pencil.T @ G1 @ pencil
    Q2 = pencil.T @ G2 @ pencil
    n1, n2 = np.abs(Q1).max(), np.abs(Q2).max()
    if n1 == 0 or n2 == 0:
        return []
    Q1, Q2 = Q1 / n1, Q2 / n2
    mus = _eigvals(Q1, -Q2)
    candidates: list[tuple[float, list[np.ndarray]]] = []
    for mu in mus:
        if not np.isfinite(mu):
            D, other = Q2, Q1
        elif abs(mu.imag) > 1e-8 * max(1.0, abs(mu)):
            continue
        else:
            mu = mu.real
            D, other = (Q1 + mu * Q2, Q2) if abs(mu) <= 1 else (Q1 / mu + Q2, Q1)
        pts = _conic_points(D, other, tol)
        candidates.append((len(pts), pts))
        if len(pts) == 4:  # no member has more: the choice below would be this one
            break
    if not candidates:
        return []
    # the degenerate member with the most real points sees them all
    _, pts = max(candidates, key=lambda c: c[0])
    out: list[np.ndarray] = []
    for p in pts:
        lam = _polish(p, Q1, Q2)
        if abs(lam @ Q1 @ lam) > 1e-6 or abs(lam @ Q2 @ lam) > 1e-6:
            continue
        q = pencil @ lam
        q = q / np.linalg.norm(q)
        if any(abs(abs(q @ r) - 1) < 1e-9 for r in out):
            continue
        out.append(q)
    return out
