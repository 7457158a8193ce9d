"""Closed forms of the small problems of the pencil intersection, and their LAPACK references.

:func:`linkage_lab.gmanifold.intersect_pencils` is the readable intersection of
a pencil with the quadrics of Eq. 42 (numpy's ``eigvals``, ``eigh`` and
``solve`` on stacks of 3x3 matrices); :func:`linkage_lab.gmanifold.pencil_points`,
its fast form for one pencil, uses the closed forms here. On 3x3 and 2x2
matrices numpy's and LAPACK's fixed cost per call (microseconds) is many times
their arithmetic, so these are written out on Python floats:

- :func:`cubic_real_roots`: the real roots of the pencil's cubic det(Q1 + μ Q2)
  (reference: ``np.roots``; LAPACK's ``ggev`` through :func:`ggev_eigvals` where it declines);
- :func:`eig2`: the symmetric 2x2 eigenproblem (reference: ``eigh``);
- :func:`line_pair_points`: the real points of a degenerate conic (a line pair)
  on another conic (reference: :func:`linkage_lab.gmanifold.conic_points`, which
  decides where it returns :data:`RETRY`);
- :func:`polish_point`: Gauss-Newton onto both conics (reference: the stacked
  polish of :func:`~linkage_lab.gmanifold.intersect_pencils`).

Each declines (``None`` or :data:`RETRY`) where its closed form is not reliable;
tests/test_kernels.py and tests/test_gmanifold.py check each against its reference.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg
import scipy.linalg.lapack

__all__ = ["cubic_real_roots", "eig2", "RETRY", "sym_full", "sym_scaled", "sym_of", "pencil_cubic", "line_pair_points",
           "polish_point", "ggev_eigvals"]


def cubic_real_roots(c0: float, c1: float, c2: float, c3: float, sep: float = 1e-5):
    """Real roots of c0 + c1 x + c2 x² + c3 x³ in closed form, each refined by one Newton step.

    Three real roots by the trigonometric method, one by Cardano's (cosh or sinh
    form). Returns None where a closed form is unreliable: a root near infinity
    (|c3| small), or two roots closer than ``sep`` relative to their size (a
    double root, real or a complex pair nearly so), where the caller uses LAPACK.

    Parameters
    ----------
    c0, c1, c2, c3 : float
        The coefficients.
    sep : float
        Relative separation below which two roots count as double.

    Returns
    -------
    list of float, or None
        The real roots (one or three), or None where the closed form declines.

    Examples
    --------
    >>> [round(r, 12) for r in sorted(cubic_real_roots(-6.0, 11.0, -6.0, 1.0))]  # (x-1)(x-2)(x-3)
    [1.0, 2.0, 3.0]
    >>> [round(r, 12) for r in cubic_real_roots(-2.0, 1.0, -2.0, 1.0)]  # (x-2)(x²+1)
    [2.0]
    >>> cubic_real_roots(-4.0, 8.0, -5.0, 1.0) is None  # (x-1)(x-2)²: a double root
    True
    """
    scale = max(abs(c0), abs(c1), abs(c2), abs(c3))
    if not abs(c3) > 1e-6 * scale:  # also for scale 0 or NaN
        return None
    a, b, c = c2 / c3, c1 / c3, c0 / c3
    # x = y - a/3 gives the depressed cubic y³ + p y + q = 0
    p = b - a * a / 3
    q = (2 * a * a - 9 * b) * a / 27 + c
    shift = a / 3
    if p < 0:
        r = math.sqrt(-p / 3)  # y = 2 r cos θ (three real) or 2 r cosh θ (one real)
        h = q / (2 * r * r * r)  # cos 3θ = -h
        if abs(h) <= 1:
            phi = math.acos(-h) / 3
            roots = [2 * r * math.cos(phi - 2 * math.pi * k / 3) - shift for k in range(3)]
            pair = None
        else:
            y = -math.copysign(2 * r * math.cosh(math.acosh(abs(h)) / 3), q)
            roots, pair = [y - shift], y
    elif p > 0:
        r = math.sqrt(p / 3)
        y = -2 * r * math.sinh(math.asinh(q / (2 * r * r * r)) / 3)
        roots, pair = [y - shift], y
    else:
        y = -math.copysign(abs(q) ** (1 / 3), q)
        roots, pair = [y - shift], y
    big = max(1.0, max(abs(x) for x in roots))
    if pair is not None:
        # the other two roots of y³ + p y + q: y² + y0 y + (y0² + p) = 0, complex here
        disc = 3 * pair * pair + 4 * p  # minus the discriminant of that quadratic
        if not disc > (2 * sep * big) ** 2:  # imaginary part sqrt(disc) / 2
            return None
    else:
        roots.sort()
        if not min(roots[1] - roots[0], roots[2] - roots[1]) > sep * big:
            return None
    out = []
    for x in roots:  # one Newton step on the cubic as given (Horner) mends the rounding of the closed form
        d = (3 * c3 * x + 2 * c2) * x + c1
        out.append(x - (((c3 * x + c2) * x + c1) * x + c0) / d if d else x)
    return out


def eig2(p: float, r: float, s: float):
    """Eigen-decomposition of the symmetric 2x2 [[p, r], [r, s]]: (f0, f1), (g0, g1) with f0 <= f1.

    Closed form: f = (p+s)/2 ∓ hypot((p-s)/2, r), and the eigenvector of f1 at angle
    θ = atan2(2r, p-s)/2 (the eigenvector of f0 is it turned by 90°).

    Parameters
    ----------
    p, r, s : float
        The entries.

    Returns
    -------
    (f0, f1) : tuple of float
        The eigenvalues, ascending.
    (g0, g1) : tuple of (float, float)
        Their unit eigenvectors.

    Examples
    --------
    >>> f, g = eig2(2.0, 1.0, 2.0)
    >>> [round(v, 12) for v in f], [round(v, 12) for v in g[1]]
    ([1.0, 3.0], [0.707106781187, 0.707106781187])
    """
    mean, h = (p + s) / 2, math.hypot((p - s) / 2, r)
    theta = math.atan2(2 * r, p - s) / 2
    c, sn = math.cos(theta), math.sin(theta)
    return (mean - h, mean + h), ((-sn, c), (c, sn))


# -- the pencil's intersection in plain floats (3x3 and 2x2 closed forms) -------------------------
# The matrices here are 3x3 and 2x2: numpy's and LAPACK's fixed cost per call (microseconds) is many
# times their arithmetic, so they are written out on Python floats. A symmetric 3x3 matrix is the
# tuple of its upper triangle (s00, s01, s02, s11, s12, s22); a 3-vector is a tuple.
RETRY = object()  #: a closed form met a case it does not decide reliably: use the LAPACK route


def sym_full(S: tuple) -> tuple:
    """The 3x3 symmetric matrix (rows) of an upper triangle.

    Parameters
    ----------
    S : tuple of 6 float
        (s00, s01, s02, s11, s12, s22).

    Returns
    -------
    tuple of 3 tuples of 3 float

    Examples
    --------
    >>> sym_full((1, 2, 3, 4, 5, 6))
    ((1, 2, 3), (2, 4, 5), (3, 5, 6))
    """
    a, b, c, d, e, f = S
    return (a, b, c), (b, d, e), (c, e, f)


def sym_scaled(S: tuple, f: float) -> tuple:
    """The upper triangle S times f.

    Parameters
    ----------
    S : tuple of 6 float
    f : float

    Returns
    -------
    tuple of 6 float

    Examples
    --------
    >>> sym_scaled((1, 2, 3, 4, 5, 6), 0.5)
    (0.5, 1.0, 1.5, 2.0, 2.5, 3.0)
    """
    return S[0] * f, S[1] * f, S[2] * f, S[3] * f, S[4] * f, S[5] * f


def sym_of(M) -> tuple:
    """Upper triangle of a 3x3 matrix (nested sequences) as the tuple (m00, m01, m02, m11, m12, m22).

    Parameters
    ----------
    M : sequence of 3 sequences of 3 float

    Returns
    -------
    tuple of 6 float

    Examples
    --------
    >>> sym_of(((1, 2, 3), (2, 4, 5), (3, 5, 6)))
    (1, 2, 3, 4, 5, 6)
    """
    (a, b, c), (_, d, e), (_, _, f) = M
    return a, b, c, d, e, f


def _cofactors(S: tuple) -> tuple:
    """Cofactor matrix of the symmetric S (symmetric again, in the same upper-triangle order)."""
    a, b, c, d, e, f = S
    return d * f - e * e, c * e - b * f, b * e - c * d, a * f - c * c, b * c - a * e, a * d - b * b


def pencil_cubic(A: tuple, B: tuple) -> tuple[float, float, float, float]:
    """Coefficients (c0, c1, c2, c3) of det(A + μB) = c0 + c1 μ + c2 μ² + c3 μ³ for symmetric 3x3 A, B.

    c0 = det A and c3 = det B; c1 = tr(adj(A) B), c2 = tr(adj(B) A) (Jacobi's formula),
    each trace a sum of products of cofactors with the other matrix's entries.
    Reference: ``np.linalg.det`` at four values of μ (tests/test_gmanifold.py).

    Parameters
    ----------
    A, B : tuple of 6 float
        Upper triangles.

    Returns
    -------
    (c0, c1, c2, c3) : tuple of float

    Examples
    --------
    >>> pencil_cubic((1, 0, 0, 2, 0, 3), (1, 0, 0, 1, 0, 1))  # (1 + μ)(2 + μ)(3 + μ)
    (6, 11, 6, 1)
    """
    ca, cb = _cofactors(A), _cofactors(B)
    return (A[0] * ca[0] + A[1] * ca[1] + A[2] * ca[2], _trace_product(ca, B), _trace_product(cb, A),
            B[0] * cb[0] + B[1] * cb[1] + B[2] * cb[2])


def _trace_product(C: tuple, S: tuple) -> float:
    """tr(C S) for symmetric 3x3 C, S (upper triangles): the off-diagonal products count twice."""
    return C[0] * S[0] + C[3] * S[3] + C[5] * S[5] + 2 * (C[1] * S[1] + C[2] * S[2] + C[4] * S[4])


def _complement(v: tuple) -> tuple[tuple, tuple]:
    """An orthonormal basis (b0, b1) of the plane orthogonal to the non-zero 3-vector v (cross products)."""
    x, y, z = v
    n = math.hypot(x, y, z)
    x, y, z = x / n, y / n, z / n
    ax, ay, az = abs(x), abs(y), abs(z)
    # b0 = v × e_k for the axis e_k least aligned with v, then b1 = v × b0
    if ax <= ay and ax <= az:
        b0 = (0.0, z, -y)
    elif ay <= az:
        b0 = (-z, 0.0, x)
    else:
        b0 = (y, -x, 0.0)
    m = math.hypot(*b0)
    b0 = (b0[0] / m, b0[1] / m, b0[2] / m)
    return b0, (y * b0[2] - z * b0[1], z * b0[0] - x * b0[2], x * b0[1] - y * b0[0])


def _form(S: tuple, u: tuple, v: tuple) -> float:
    """uᵀ S v for the symmetric 3x3 S."""
    a, b, c, d, e, f = S
    return (u[0] * (a * v[0] + b * v[1] + c * v[2]) + u[1] * (b * v[0] + d * v[1] + e * v[2])
            + u[2] * (c * v[0] + e * v[1] + f * v[2]))


def _restrict(S: tuple, basis: tuple) -> tuple[float, float, float]:
    """The 2x2 matrix Bᵀ S B of S on the plane with orthonormal basis B = (b0, b1): (p, r, s)."""
    a, b, c, d, e, f = S
    (x0, x1, x2), (y0, y1, y2) = basis
    s0, s1, s2 = a * x0 + b * x1 + c * x2, b * x0 + d * x1 + e * x2, c * x0 + e * x1 + f * x2  # S b0
    t0, t1, t2 = a * y0 + b * y1 + c * y2, b * y0 + d * y1 + e * y2, c * y0 + e * y1 + f * y2  # S b1
    return x0 * s0 + x1 * s1 + x2 * s2, x0 * t0 + x1 * t1 + x2 * t2, y0 * t0 + y1 * t1 + y2 * t2


def _on_basis(basis: tuple, g: tuple) -> tuple:
    """The 3-vector g[0] b0 + g[1] b1."""
    (b0, b1), (s, t) = basis, g
    return (s * b0[0] + t * b1[0], s * b0[1] + t * b1[1], s * b0[2] + t * b1[2])


def line_pair_points(D: tuple, Q: tuple, tol: float, gap: float = 1e-4):
    """:func:`linkage_lab.gmanifold.conic_points` in closed form: real points of the degenerate conic D on Q.

    The lines of D = λ0 v0 v0ᵀ + λ1 v1 v1ᵀ (rank 2) meet in its null vector p, the
    largest column of adj(D) = λ0 λ1 p pᵀ; on the plane orthogonal to p, D is the
    2x2 form of eigenvalues λ0, λ1: of opposite signs two real lines
    l = √|λ0| v0 ± √|λ1| v1, of one sign two complex lines through the real point p.
    The points of a line l are span(p, m) with m ⊥ l in that plane; there Q is a
    2x2 form whose signature gives two points, a double point (tangency) or none.

    Returns ``RETRY`` where LAPACK should decide: D near rank 1 (|λ1| < ``gap`` |λ0|,
    the double-line case and its neighbourhood) or D not degenerate (μ inaccurate).

    Parameters
    ----------
    D, Q : tuple of 6 float
        Upper triangles of the line pair and of the conic.
    tol : float
        Relative tolerance of a tangency.
    gap : float
        |λ1| / |λ0| below which D counts as near a double line.

    Returns
    -------
    list of 3-tuples, or RETRY
        The real points (up to four), or :data:`RETRY`.

    Examples
    --------
    The lines x = ±y meet the circle x² + y² = 2 z² in (±1, ±1, 1):

    >>> pts = line_pair_points((1.0, 0.0, 0.0, -1.0, 0.0, 0.0), (1.0, 0.0, 0.0, 1.0, 0.0, -2.0), 1e-9)
    >>> sorted(tuple(round(abs(c / p[2]), 12) for c in p) for p in pts)
    [(1.0, 1.0, 1.0), (1.0, 1.0, 1.0), (1.0, 1.0, 1.0), (1.0, 1.0, 1.0)]
    """
    C = _cofactors(D)
    c0, c1, c2 = abs(C[0]), abs(C[3]), abs(C[5])
    if c0 >= c1 and c0 >= c2:
        p = C[0], C[1], C[2]
    elif c1 >= c2:
        p = C[1], C[3], C[4]
    else:
        p = C[2], C[4], C[5]
    if max(c0, c1, c2) == 0:
        return RETRY
    n = math.hypot(*p)
    p = (p[0] / n, p[1] / n, p[2] / n)
    b0, b1 = _complement(p)
    (f0, f1), (g0, g1) = eig2(*_restrict(D, (b0, b1)))
    (w0, v0), (w1, v1) = ((f0, g0), (f1, g1)) if abs(f0) >= abs(f1) else ((f1, g1), (f0, g0))
    if not abs(w1) > gap * abs(w0) or abs(_form(D, p, p)) > 1e-8 * abs(w0):
        return RETRY
    qa, qb, qc, qd, qe, qf = Q
    Qp = (qa * p[0] + qb * p[1] + qc * p[2], qb * p[0] + qd * p[1] + qe * p[2], qc * p[0] + qe * p[1] + qf * p[2])
    pQp = p[0] * Qp[0] + p[1] * Qp[1] + p[2] * Qp[2]
    if w0 * w1 > 0:  # two complex lines meeting in one real point
        return [p] if abs(pQp) <= 1e-8 * max(map(abs, Q)) else []
    a, b = math.sqrt(abs(w0)), math.sqrt(abs(w1))
    points = []
    for s in (b, -b):
        l0, l1 = a * v0[0] + s * v1[0], a * v0[1] + s * v1[1]  # the line, in the plane's basis (b0, b1)
        k = math.hypot(l0, l1)
        m0, m1 = l1 / k, -l0 / k  # m ⊥ l in the plane: the line's points are span(p, m)
        m = (m0 * b0[0] + m1 * b1[0], m0 * b0[1] + m1 * b1[1], m0 * b0[2] + m1 * b1[2])
        Qm = (qa * m[0] + qb * m[1] + qc * m[2], qb * m[0] + qd * m[1] + qe * m[2], qc * m[0] + qe * m[1] + qf * m[2])
        (h0, h1), (e0, e1) = eig2(pQp, m[0] * Qp[0] + m[1] * Qp[1] + m[2] * Qp[2],
                                   m[0] * Qm[0] + m[1] * Qm[1] + m[2] * Qm[2])
        hs = max(abs(h0), abs(h1))
        if hs == 0:
            continue
        if abs(h0) <= tol * hs or abs(h1) <= tol * hs:  # tangent: one double point
            points.append(_on_basis((p, m), e0 if abs(h0) <= abs(h1) else e1))
        elif h0 * h1 < 0:
            x, y = math.sqrt(abs(h1)), math.sqrt(abs(h0))
            points += [_on_basis((p, m), (x * e0[0] + y * e1[0], x * e0[1] + y * e1[1])),
                       _on_basis((p, m), (x * e0[0] - y * e1[0], x * e0[1] - y * e1[1]))]
    return points


def polish_point(x, Q1, Q2, steps: int = 4) -> tuple[tuple, float, float]:
    """Gauss-Newton on x^T Q1 x = x^T Q2 x = 0 with |x| = 1 (3-vectors, in plain floats).

    ``Q1``, ``Q2``: 3x3 (arrays or nested sequences). Returns the unit x and its two
    residuals f1 = x^T Q1 x, f2 = x^T Q2 x. The step solves J dx = (-f1, -f2, 0) with
    J = [2 Q1 x; 2 Q2 x; x^T] by Cramer's rule, written with cross products (a = Q1 x,
    b = Q2 x): dx = -(f1 b × x + f2 x × a) / (2 a · (b × x)). A step is taken only
    while it lowers the residual (at a double root J is singular: the better point is
    kept and the polish never steps away), and the polish stops once a step is below
    1e-14 (converged: the next one would be at round-off).

    Parameters
    ----------
    x : 3 floats (or an array)
        The start.
    Q1, Q2 : 3x3 (arrays or nested sequences)
        The conics.
    steps : int
        At most this many steps.

    Returns
    -------
    x : tuple of 3 float
        Unit.
    f1, f2 : float
        x^T Q1 x and x^T Q2 x there.

    Examples
    --------
    >>> Q1 = np.diag([1.0, -1.0, 0.0]); Q2 = np.diag([0.0, 1.0, -1.0])  # x0² = x1² = x2²
    >>> x, f1, f2 = polish_point((0.6, 0.55, 0.5), Q1, Q2)
    >>> [round(v * 3 ** 0.5, 12) for v in x], abs(f1) < 1e-15 and abs(f2) < 1e-15
    ([1.0, 1.0, 1.0], True)
    """
    (A0, A1, A2) = Q1.tolist() if isinstance(Q1, np.ndarray) else Q1
    (B0, B1, B2) = Q2.tolist() if isinstance(Q2, np.ndarray) else Q2

    def residual(v0, v1, v2):
        a0, a1, a2 = A0[0] * v0 + A0[1] * v1 + A0[2] * v2, A1[0] * v0 + A1[1] * v1 + A1[2] * v2, \
            A2[0] * v0 + A2[1] * v1 + A2[2] * v2
        b0, b1, b2 = B0[0] * v0 + B0[1] * v1 + B0[2] * v2, B1[0] * v0 + B1[1] * v1 + B1[2] * v2, \
            B2[0] * v0 + B2[1] * v1 + B2[2] * v2
        return a0, a1, a2, b0, b1, b2, a0 * v0 + a1 * v1 + a2 * v2, b0 * v0 + b1 * v1 + b2 * v2

    v0, v1, v2 = x.tolist() if isinstance(x, np.ndarray) else x
    n = math.hypot(v0, v1, v2)
    v0, v1, v2 = v0 / n, v1 / n, v2 / n
    a0, a1, a2, b0, b1, b2, f1, f2 = residual(v0, v1, v2)
    best = math.hypot(f1, f2)
    for _ in range(steps):
        if best == 0.0:
            break
        c0, c1, c2 = b1 * v2 - b2 * v1, b2 * v0 - b0 * v2, b0 * v1 - b1 * v0  # b × x
        e0, e1, e2 = v1 * a2 - v2 * a1, v2 * a0 - v0 * a2, v0 * a1 - v1 * a0  # x × a
        det = a0 * c0 + a1 * c1 + a2 * c2
        if det == 0.0:
            break
        h = -0.5 / det
        d0, d1, d2 = h * (f1 * c0 + f2 * e0), h * (f1 * c1 + f2 * e1), h * (f1 * c2 + f2 * e2)
        if d0 * d0 + d1 * d1 + d2 * d2 <= 1e-28:  # |dx| <= 1e-14: converged (the next step is at round-off)
            break
        y0, y1, y2 = v0 + d0, v1 + d1, v2 + d2
        n = math.sqrt(y0 * y0 + y1 * y1 + y2 * y2)
        y0, y1, y2 = y0 / n, y1 / n, y2 / n
        r = residual(y0, y1, y2)
        g = math.hypot(r[6], r[7])
        if not g < best:
            break
        v0, v1, v2, best = y0, y1, y2, g
        a0, a1, a2, b0, b1, b2, f1, f2 = r
    return (v0, v1, v2), f1, f2


def ggev_eigvals(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``scipy.linalg.eigvals(a, b)`` through LAPACK's ggev directly (same values, less overhead).

    Parameters
    ----------
    a, b : ndarray (n, n)

    Returns
    -------
    ndarray (n,)
        The generalized eigenvalues w (a v = w b v): complex where any is, inf
        where b is singular and a is not on that direction, NaN where both are.

    Examples
    --------
    >>> ggev_eigvals(np.diag([2.0, 3.0]), np.eye(2)).tolist()
    [2.0, 3.0]
    """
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
