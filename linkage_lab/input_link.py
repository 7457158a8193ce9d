"""The input dyad the mixed synthesis constraints (MIC) fix (notes, sec. 3).

Eq. 16 read geometrically: with z2 = -A0 and z3 = -l2 exp(j(θ1 + φ0)), the
bracket z2 + z3 exp(jωt) + P(t) is the vector from the input link's moving
pivot A(t) to the coupler point, of constant length r = 1 / |z1|. The MSP are
therefore a whole RR dyad (:func:`msp_dyad`):

* fixed pivot A0 = -z2,
* link length l2 = |z3|,
* moving pivot -1 / z1 in the moving frame (A = P - exp(jζ) / z1, so the
  coupler point is r from it, in the direction δ - α of the frame).

A fixed-pivot MIC is z2, a crank MIC z3 (length and direction at t = 0, the
first position), a coupler MIC z1: the MSP dyad carries each exactly. The
orientation of every position being known (given at poses, from Eq. 16 at path
points), :func:`held_dyad` fits the dyad's remaining unknowns to all positions
with the MIC held exactly -- the circle condition |P_i + exp(jζ_i) a - A0| = l is
linear in them once the MIC are substituted (the G-manifold fit of the RR
dyad with the MIC as its constraints). These are the candidate input dyads
(:func:`mic_dyads`); the synthesis pairs them with the G-manifold dyads of the
same orientations, and of the orientations at which each reaches every path
point (:mod:`linkage_lab.reach`). With a crank MIC and a second one the dyad is
fixed but for the orientation at position 1, which the poses fix
(:func:`first_orientations`).
"""

from __future__ import annotations

import cmath
import math

import numpy as np
import scipy.linalg

from .dyads import Dyad, q_rr_values
from .orientation import MSP
from .problem import MixedConstraints

__all__ = ["MIC_KINDS", "given_mic", "rr_dyad", "msp_dyad", "held_dyad", "poses_first", "first_orientations",
           "mic_dyads", "carried_mic"]

#: The MIC an input dyad can carry, in the order of Eqs. 13-15's z2, z3, z1.
MIC_KINDS = ("fixed_pivot", "crank", "coupler")


def given_mic(mic: MixedConstraints) -> tuple[str, ...]:
    """The names of the MIC given, out of :data:`MIC_KINDS`.

    Parameters
    ----------
    mic : MixedConstraints

    Returns
    -------
    tuple of str

    Examples
    --------
    >>> given_mic(MixedConstraints(fixed_pivot=(1.0, 3.0)))
    ('fixed_pivot',)
    """
    return tuple(k for k in MIC_KINDS if getattr(mic, k) is not None)


def rr_dyad(fixed_pivot: complex, moving_pivot: complex, length: float) -> Dyad:
    """An RR dyad with its unit G-manifold coefficients (notes, sec. 1).

    Parameters
    ----------
    fixed_pivot : complex
    moving_pivot : complex
        In the moving frame.
    length : float

    Returns
    -------
    Dyad

    Examples
    --------
    >>> d = rr_dyad(1j, 2 + 0j, 0.5)
    >>> d.type, d.fixed_pivot, round(float(np.linalg.norm(d.q)), 12)
    ('RR', 1j, 1.0)
    """
    q = q_rr_values(complex(fixed_pivot), complex(moving_pivot), float(length))
    norm = math.hypot(*q)
    return Dyad("RR", np.array([v / norm for v in q]), complex(fixed_pivot), complex(moving_pivot), float(length))


def msp_dyad(msp: MSP) -> Dyad | None:
    """The input dyad of the MSP: fixed pivot -z2, moving pivot -1/z1 (moving frame), length |z3|.

    None where the MSP are no dyad (z1 = 0: the coupler point at infinity, or a crank of zero length).

    Parameters
    ----------
    msp : MSP

    Returns
    -------
    Dyad or None

    Examples
    --------
    A crank of length 0.5 about 1j, the coupler point 2 from its pin, frame along A -> P:

    >>> d = msp_dyad(MSP(z1=0.5, z2=-1j, z3=-0.5, case="fully constrained"))
    >>> d.fixed_pivot, d.moving_pivot, d.length
    (1j, (-2+0j), 0.5)
    """
    if msp.z1 == 0 or msp.z3 == 0 or not all(map(cmath.isfinite, (msp.z1, msp.z2, msp.z3))):
        return None
    return rr_dyad(-msp.z2, -1 / msp.z1, abs(msp.z3))


def held_dyad(mic: MixedConstraints, z: np.ndarray, zeta: np.ndarray, pose_mask=None,
              constraints=()) -> Dyad | None:
    """The RR dyad that carries the MIC exactly and fits the rest to every position.

    The moving pivot of a dyad with moving-frame pivot a is A_i = z_i + exp(jζ_i) a
    at position i; it stays on the circle |A_i - A0| = l. With the MIC held:

    * fixed pivot A0 given: |d_i + E_i a|² = l², d_i = z_i - A0, E_i = exp(jζ_i), is
      linear in a and k = |a|² - l²: 2 Re(conj(d_i) E_i a) + k = -|d_i|²;
    * coupler given (a = -1/z1): |B_i - A0|² = l², B_i = z_i + E_i a, is linear in A0
      and k = |A0|² - l²: -2 Re(conj(B_i) A0) + k = -|B_i|² (a circle fit);
    * both: l² is the mean of |B_i - A0|²;
    * crank given (l2 and its direction u = exp(j(θ1 + φ0)) at position 1):
      A0 = A_1 - l2 u, so |(z_i - z_1 + l2 u) + (E_i - E_1) a|² = l2², linear in a and
      s = |a|²; with the fixed pivot or the coupler given as well, the dyad is fixed.

    The poses are data, the orientations of path points only Eq. 16's estimate:
    the conditions at the poses are met exactly as far as they go (the least
    squares of the path points' conditions in what the poses leave free,
    :func:`poses_first`), all of them in the least-squares sense where the poses
    alone over-determine the dyad. None where the fit gives no real dyad
    (l² <= 0) or needs a position's orientation that is unknown (NaN).

    Parameters
    ----------
    mic : MixedConstraints
    z : ndarray of complex
        Every position.
    zeta : ndarray
        Every position's orientation (given at poses, from Eq. 16 at path points).
    pose_mask : ndarray of bool, optional
        Which positions are poses (default: none; every condition counts alike).
    constraints : sequence of MotionConstraint
        Motion constraints that bind the input dyad: met exactly (they are linear in
        the unknowns, notes sec. 2), the fit made in what they leave free.

    Returns
    -------
    Dyad or None

    Examples
    --------
    The moving pivot of a dyad about 1j, read back from three of its poses:

    >>> zeta = np.array([0.0, 0.7, 1.5])
    >>> A = 1j + 0.5 * np.exp(1j * np.array([0.2, 1.1, 2.0]))
    >>> z = A - np.exp(1j * zeta) * (0.3 - 0.4j)
    >>> d = held_dyad(MixedConstraints(fixed_pivot=(0.0, 1.0)), z, zeta)
    >>> complex(round(d.moving_pivot.real, 12), round(d.moving_pivot.imag, 12)), round(d.length, 12)
    ((0.3-0.4j), 0.5)
    """
    z = np.asarray(z, dtype=complex)
    E = np.exp(1j * np.asarray(zeta, dtype=float))
    if not np.all(np.isfinite(E)):
        return None
    pose = np.zeros(len(z), dtype=bool) if pose_mask is None else np.asarray(pose_mask, dtype=bool)
    A0 = None if mic.fixed_pivot is None else complex(*mic.fixed_pivot)
    a = None if mic.coupler is None else -1 / mic.z1
    # The unknowns x (three reals) and the pivots as affine maps of them: A0 = c + C @ x, a = m + W @ x.
    zero, ones = np.zeros(3, dtype=complex), np.ones(len(z))
    unit = np.array([1, 1j, 0])
    if mic.crank is not None:
        l2 = mic.crank.length
        u = cmath.exp(1j * (mic.crank.theta1 + mic.crank.phi0))
        if A0 is not None and a is None:
            a = (A0 + l2 * u - z[0]) / E[0]
        elif a is not None and A0 is None:
            A0 = z[0] + E[0] * a - l2 * u
        if a is not None:
            return _real_dyad(A0, a, l2 * l2)
        d, c = z - z[0] + l2 * u, E - E[0]
        w = np.conj(d) * c
        M, b = np.column_stack([2 * w.real, -2 * w.imag, np.abs(c) ** 2]), l2 * l2 - np.abs(d) ** 2
        pivots = (z[0] - l2 * u, E[0] * unit, 0j, unit)  # x = (Re a, Im a, |a|²)
        length = lambda x, A0, a: l2 * l2  # noqa: E731
    elif A0 is not None and a is not None:
        return _real_dyad(A0, a, float(np.mean(np.abs(z + E * a - A0) ** 2)))
    elif A0 is not None:
        w = np.conj(z - A0) * E
        M, b = np.column_stack([2 * w.real, -2 * w.imag, ones]), -np.abs(z - A0) ** 2
        pivots = (A0, zero, 0j, unit)  # x = (Re a, Im a, |a|² - l²)
        length = lambda x, A0, a: abs(a) ** 2 - x[2]  # noqa: E731
    elif a is not None:
        B = z + E * a
        M, b = np.column_stack([-2 * B.real, -2 * B.imag, ones]), -np.abs(B) ** 2
        pivots = (0j, unit, a, zero)  # x = (Re A0, Im A0, |A0|² - l²)
        length = lambda x, A0, a: abs(A0) ** 2 - x[2]  # noqa: E731
    else:
        return None
    C, d = _constraint_rows(constraints, *pivots)
    x = _hard_first(M, b, pose, C, d)
    c0, Cx, m0, Wx = pivots
    A0, a = complex(c0 + Cx @ x), complex(m0 + Wx @ x)
    return _real_dyad(A0, a, float(length(x, A0, a)))


def _constraint_rows(constraints, c0: complex, C: np.ndarray, m0: complex, W: np.ndarray):
    """Rows (R, r) with R x = r for the motion constraints on a dyad whose fixed pivot is c0 + C x and whose
    moving pivot (moving frame) is m0 + W x (notes, sec. 2: each is linear in the pivots)."""
    rows, rhs = [], []
    for k in constraints:
        base, coef = (c0, C) if k.type.startswith("fixed") else (m0, W)
        if k.point is not None:
            rows += [coef.real, coef.imag]
            rhs += [k.point[0] - base.real, k.point[1] - base.imag]
        else:
            L1, L2, L3 = k.line()
            rows.append(L1 * coef.real + L2 * coef.imag)
            rhs.append(-(L1 * base.real + L2 * base.imag + L3))
    keep = [i for i, r in enumerate(rows) if np.any(r != 0)]  # a row on a given pivot: met or not, nothing to fit
    return np.array([rows[i] for i in keep]).reshape(-1, 3), np.array([rhs[i] for i in keep])


def _hard_first(M: np.ndarray, b: np.ndarray, pose: np.ndarray, C: np.ndarray, d: np.ndarray) -> np.ndarray:
    """:func:`poses_first` of M x = b within the solutions of the motion constraints C x = d (met exactly)."""
    if not len(C):
        return poses_first(M, b, pose)
    x_c, *_ = np.linalg.lstsq(C, d, rcond=None)
    N = scipy.linalg.null_space(C, rcond=1e-12)
    if not N.shape[1]:
        return x_c
    return x_c + N @ poses_first(M @ N, b - M @ x_c, pose)


def poses_first(M: np.ndarray, b: np.ndarray, pose: np.ndarray) -> np.ndarray:
    """Least squares of M x = b with the rows of the poses met exactly, as far as they determine x.

    x = x_p + N y: x_p the least-squares solution of the pose rows, N their null
    space, y the least squares of the other rows there. Where the pose rows
    leave nothing free (rank equal to the unknowns), x is theirs alone when they
    are consistent, else every row's least squares.

    Parameters
    ----------
    M : ndarray (rows, unknowns)
    b : ndarray (rows,)
    pose : ndarray of bool (rows,)
        The rows met first.

    Returns
    -------
    ndarray (unknowns,)

    Examples
    --------
    Two rows met exactly, the third (inconsistent) fitted in what they leave:

    >>> M = np.array([[1.0, 0, 0], [0, 1.0, 0], [1.0, 1.0, 1.0]])
    >>> poses_first(M, np.array([1.0, 2.0, 4.0]), np.array([True, True, False])).round(12).tolist()
    [1.0, 2.0, 1.0]
    """
    P = M[pose]
    if not len(P):
        return np.linalg.lstsq(M, b, rcond=None)[0]
    x_p, *_ = np.linalg.lstsq(P, b[pose], rcond=None)
    s = np.linalg.svd(P, compute_uv=False)
    rank = int(np.sum(s > 1e-12 * s[0])) if len(s) else 0
    if rank >= M.shape[1]:
        return x_p if len(P) == rank else np.linalg.lstsq(M, b, rcond=None)[0]
    N = scipy.linalg.null_space(P, rcond=1e-12)
    y, *_ = np.linalg.lstsq(M[~pose] @ N, b[~pose] - M[~pose] @ x_p, rcond=None)
    return x_p + N @ y


def first_orientations(mic: MixedConstraints, z: np.ndarray, zeta: np.ndarray, pose_mask=None) -> np.ndarray:
    """The orientations at position 1 that a crank MIC with a second MIC leaves, met at every pose.

    The crank MIC with the fixed pivot (or the coupler) fixes the whole input
    dyad but for the orientation ζ1 of the moving frame at position 1: the
    input link's moving pivot there is A1 = A0 + l2 u (u = exp(j(θ1 + φ0))), and

    * fixed pivot given: a = exp(-jζ1) (A1 - z_1);
    * coupler given: A0 = z_1 + exp(jζ1) a - l2 u.

    Where position 1 is a pose, ζ1 is given. Where it is a path point, each pose
    k puts the moving pivot on the crank circle, |z_k + exp(jζ_k) a - A0| = l2,
    which is Re(w_k x) = h_k in the unit number x = exp(-jζ1) (fixed pivot) or
    exp(jζ1) (coupler): two roots a pose. Each root is polished to the least
    squares of all poses' conditions (Gauss-Newton in the angle); the distinct
    ones are returned. Without a pose, or without a second MIC, ``zeta[0]``
    (Eq. 16's estimate; without a pose the frame's orientation is free).

    Parameters
    ----------
    mic : MixedConstraints
    z : ndarray of complex
        Every position.
    zeta : ndarray
        Every position's orientation (given at poses).
    pose_mask : ndarray of bool, optional
        Which positions are poses (default: none).

    Returns
    -------
    ndarray
        The candidate orientations ζ1, one or more.

    Examples
    --------
    A crank of length 0.5 about 1j pointing along +x at position 1, a moving-frame pivot 0.5 exp(1.3j):
    position 1 (a path point) at orientation 0.4, and one pose at orientation 0.6 with the crank at 2.2 rad.
    Of the two roots the pose leaves, one is 0.4:

    >>> from linkage_lab.problem import Crank
    >>> A0, a = 1j, 0.5 * np.exp(1.3j)
    >>> z = np.array([A0 + 0.5 - np.exp(0.4j) * a, A0 + 0.5 * np.exp(2.2j) - np.exp(0.6j) * a])
    >>> mic = MixedConstraints(fixed_pivot=(0.0, 1.0), crank=Crank(0.5, 0.0, 0.0))
    >>> roots = first_orientations(mic, z, np.array([0.0, 0.6]), np.array([False, True]))
    >>> len(roots), bool(np.min(np.abs(np.angle(np.exp(1j * (roots - 0.4))))) < 1e-12)
    (2, True)
    """
    z = np.asarray(z, dtype=complex)
    zeta = np.asarray(zeta, dtype=float)
    pose = np.zeros(len(z), dtype=bool) if pose_mask is None else np.asarray(pose_mask, dtype=bool)
    crank, by_pivot = mic.crank, mic.fixed_pivot is not None
    if crank is None or (by_pivot == (mic.coupler is not None)) or pose[0] or not pose.any():
        return zeta[:1].copy()
    l2 = crank.length
    u = cmath.exp(1j * (crank.theta1 + crank.phi0))
    zk, Ek = z[pose], np.exp(1j * zeta[pose])
    if by_pivot:
        A0 = complex(*mic.fixed_pivot)
        c, g = zk - A0, Ek * (A0 + l2 * u - z[0])
        w, h = np.conj(c) * g, (l2 * l2 - np.abs(c) ** 2 - np.abs(g) ** 2) / 2
    else:
        a = -1 / mic.z1
        B = zk + Ek * a - z[0] + l2 * u
        w, h = np.conj(B) * a, (np.abs(B) ** 2 + abs(a) ** 2 - l2 * l2) / 2
    turn = np.arccos(np.clip(h / np.where(np.abs(w) > 0, np.abs(w), np.inf), -1.0, 1.0))
    roots = []
    for phi in np.concatenate([-np.angle(w) + turn, -np.angle(w) - turn]):
        for _ in range(50):  # Gauss-Newton on the angle: r_k = Re(w_k e^{jφ}) - h_k
            e = w * cmath.exp(1j * phi)
            r, dr = e.real - h, -e.imag
            step = float(r @ dr) / max(float(dr @ dr), 1e-300)
            phi -= step
            if abs(step) < 1e-15:
                break
        if not any(abs(cmath.exp(1j * (phi - q)) - 1) < 1e-9 for q in roots):
            roots.append(phi)
    return np.array([-q if by_pivot else q for q in roots])


def _real_dyad(A0: complex, a: complex, l2: float) -> Dyad | None:
    if not (cmath.isfinite(A0) and cmath.isfinite(a) and math.isfinite(l2)) or l2 <= 0:
        return None
    return rr_dyad(A0, a, math.sqrt(l2))


def mic_dyads(msp: MSP | None, mic: MixedConstraints, z: np.ndarray, zeta: np.ndarray, pose_mask=None,
              constraints=(), same: float = 1e-9) -> list[Dyad]:
    """The candidate input dyads that carry the MIC: :func:`msp_dyad` and :func:`held_dyad`, the latter
    with every position's condition alike and, given ``pose_mask``, with the poses' met first; with a crank
    MIC and a second one, at each orientation of position 1 that the poses leave (:func:`first_orientations`).

    Which is best depends on how far the MSP (their orientations at the path points) are off: the
    synthesis scores them all.

    Parameters
    ----------
    msp : MSP or None
    mic : MixedConstraints
    z : ndarray of complex
        Every position.
    zeta : ndarray
        Every position's orientation.
    pose_mask : ndarray of bool, optional
        Which positions are poses.
    constraints : sequence of MotionConstraint
        The motion constraints that bind the input, held by :func:`held_dyad`
        (the MSP's own dyad meets them or not).
    same : float
        Two dyads whose unit coefficients differ by less than this are one.

    Returns
    -------
    list of Dyad

    Examples
    --------
    Three poses of a dyad about 1j: its MSP dyad and its fit agree.

    >>> zeta = np.array([0.0, 0.7, 1.5])
    >>> A = 1j + 0.5 * np.exp(1j * np.array([0.2, 1.1, 2.0]))
    >>> z = A - np.exp(1j * zeta) * (0.3 - 0.4j)
    >>> [round(d.length, 9) for d in mic_dyads(None, MixedConstraints(fixed_pivot=(0.0, 1.0)), z, zeta)]
    [0.5]
    """
    out: list[Dyad] = []
    fits = []
    for zeta1 in first_orientations(mic, z, zeta, pose_mask):
        held = np.concatenate([[zeta1], np.asarray(zeta, dtype=float)[1:]])
        fits += [held_dyad(mic, z, held, None, constraints)] + (
            [held_dyad(mic, z, held, pose_mask, constraints)] if pose_mask is not None else [])
    for d in [None if msp is None else msp_dyad(msp)] + fits:
        if d is not None and not any(np.linalg.norm(d.q - e.q) < same for e in out):
            out.append(d)
    return out


def carried_mic(dyad: Dyad, mic: MixedConstraints, tol: float, pin: complex | None = None) -> tuple[str, ...]:
    """The MIC that an RR input dyad carries, within ``tol`` (a length), out of those given.

    The fixed pivot at the fixed-pivot MIC; the crank MIC's length, and its
    direction θ1 + φ0 at position 1: the input link's moving pivot there, ``pin``
    (the linkage's configuration at position 1, fixed frame), at
    A0 + l2 exp(j(θ1 + φ0)) -- without ``pin`` the crank MIC is not carried, its
    direction being a matter of the configuration, not of the dyad alone; the
    moving pivot at -1/z1 (moving frame) of the coupler MIC, r and δ - α.

    Parameters
    ----------
    dyad : Dyad
    mic : MixedConstraints
    tol : float
    pin : complex, optional
        The input link's moving pivot at position 1, fixed frame.

    Returns
    -------
    tuple of str
        In the order of :data:`MIC_KINDS`.

    Examples
    --------
    >>> mic = MixedConstraints(fixed_pivot=(1.0, 3.0))
    >>> carried_mic(rr_dyad(1 + 3j, 2j, 1.5), mic, 1e-9), carried_mic(rr_dyad(1 + 2j, 2j, 1.5), mic, 1e-9)
    (('fixed_pivot',), ())

    A crank of length 1.5 pointing along +x at position 1 (pin at 2.5 + 3j), not along +y:

    >>> from linkage_lab.problem import Crank
    >>> mic = MixedConstraints(fixed_pivot=(1.0, 3.0), crank=Crank(1.5, 0.0, 0.0))
    >>> d = rr_dyad(1 + 3j, 2j, 1.5)
    >>> carried_mic(d, mic, 1e-9, 2.5 + 3j), carried_mic(d, mic, 1e-9, 1 + 4.5j), carried_mic(d, mic, 1e-9)
    (('fixed_pivot', 'crank'), ('fixed_pivot',), ('fixed_pivot',))
    """
    if dyad.type != "RR":
        return ()
    crank = mic.crank
    held = {"fixed_pivot": mic.fixed_pivot is not None and abs(dyad.fixed_pivot - complex(*mic.fixed_pivot)) <= tol,
            "crank": crank is not None and pin is not None and abs(dyad.length - crank.length) <= tol
            and abs(pin - dyad.fixed_pivot + mic.z3) <= tol,  # -z3 = l2 exp(j(θ1 + φ0))
            "coupler": mic.coupler is not None and abs(dyad.moving_pivot + 1 / mic.z1) <= tol}
    return tuple(k for k in MIC_KINDS if held[k])
