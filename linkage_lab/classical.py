"""Classical (Burmester) synthesis of RR dyads, and Roberts' cognates.

The chapters before the paper's method teach these, and a designer may use them
directly. Poses are rows ``(x, y, zeta)``: the moving frame's origin and angle, a
moving-frame point ``w`` sitting at ``(x + j y) + exp(j zeta) w`` in the fixed frame
(as a :class:`~linkage_lab.problem.Problem`'s poses; a Problem may be passed too).
Points come back as ``(x, y)`` rows.

* :func:`poles`: the pole of each displacement, the pole triangle of three poses.
* :func:`center_point` / :func:`circle_point`: 2-3 position synthesis (and its
  4-position form on the curves): the centre of a chosen circle point, or the
  circle point of a chosen centre.
* :func:`center_point_curve` / :func:`circle_point_curve`: four poses leave a
  one-parameter family of RR dyads, the Burmester curves.
* :func:`burmester_points`: the (up to four) RR dyads through five poses.
* :func:`cognates`: the two Roberts cognates of a four-bar's coupler curve.

One method serves them all: the G-manifold of the paper (Eqs. 30-42). An RR dyad
with centre (a, b) and circle point (u, v) (moving frame) has coefficients
``q = [1, -v, u, -b, a, q6, q7, q8]``, and each pose is one linear row of Eq. 30,
``A q = 0`` (:func:`linkage_lab.gmanifold.manifold_rows`). With the centre given,
the rows and the two conditions of Eq. 42 (linear in the rest once (a, b) is
known: ``q6 + a q2 + b q3 = 0`` and ``2 q7 + b q2 - a q3 = 0``) are a linear system
``K(a, b) [q2, q3, q6, q7, q8, 1] = 0`` of m + 2 rows. Three poses determine the
dyad (5 rows, 6 unknowns); for four poses K is square and the centre points are the
zeros of ``det K(a, b)``: the G-manifold's one-parameter family of dyads through
four poses (the null space of A has four dimensions instead of five poses' three),
read off as a cubic curve. Five poses leave the pencil of
:func:`linkage_lab.gmanifold.fit_manifold`, which :func:`~linkage_lab.gmanifold.intersect_pencil`
cuts with Eq. 42: the Burmester points, exactly as the synthesis finds its dyads.
Circle points are the centre points of the inverted motion (the fixed frame seen
from the coupler), so one routine gives both curves.
"""

from __future__ import annotations

import numpy as np

from .dyads import dyad_from_q
from .errors import ProblemError
from .gmanifold import fit_manifold, intersect_pencil, manifold_rows
from .quaternion import to_quaternion

__all__ = ["poles", "center_point", "circle_point", "center_point_curve", "circle_point_curve",
           "burmester_points", "cognates"]

# Two poses closer than this, relative to the task's extent, are one pose: their displacement
# (and every dyad condition it gives) is lost in the rounding of the numbers that define them.
_SAME_POSE = 1e-9

# A centre is on the curve of four poses when K's smallest singular value is below this fraction of
# its largest. The fraction is about the point's distance from the curve in task extents: the curve's
# own points are good to 1e-12; this admits a point typed in with seven significant digits.
_ON_CURVE = 1e-7
# A second singular value this small means a family of circle points for one centre (a pole of every
# displacement): far above the rounding of K's entries (1e-16), far below a real singular value.
_FAMILY = 1e-9


def _as_poses(poses, counts: tuple[int, ...], what: str) -> np.ndarray:
    """Poses as an (m, 3) float array of (x, y, zeta), m one of ``counts``; refused otherwise."""
    if hasattr(poses, "positions"):  # a Problem: its poses, in order
        poses = [(p.x, p.y, p.angle) for p in poses.positions if p.is_pose]
    try:
        P = np.asarray(poses, dtype=float)
    except (TypeError, ValueError):
        raise ProblemError("poses", "are not numbers", "give rows (x, y, angle)") from None
    if P.ndim != 2 or P.shape[1] != 3:
        raise ProblemError("poses", f"have shape {P.shape}", "give an (m, 3) array of rows (x, y, angle)")
    if len(P) not in counts:
        want = " or ".join(map(str, counts))
        raise ProblemError("poses", f"are {len(P)}", f"{what} needs exactly {want} poses")
    if not np.all(np.isfinite(P)):
        raise ProblemError("poses", "hold a NaN or infinite number", "give finite x, y and angle")
    extent = _extent(P)
    for i in range(len(P)):
        for j in range(i):
            dz = abs(complex(*P[i, :2]) - complex(*P[j, :2])) / extent
            if dz < _SAME_POSE and abs(np.angle(np.exp(1j * (P[i, 2] - P[j, 2])))) < _SAME_POSE:
                raise ProblemError(f"poses {j + 1} and {i + 1}", "coincide", "give distinct poses")
    return P


def _extent(P: np.ndarray) -> float:
    """The task's extent: the largest distance between two pose origins (1 if they all coincide)."""
    z = P[:, 0] + 1j * P[:, 1]
    extent = float(np.max(np.abs(z[:, None] - z[None, :])))
    return extent if extent > 0 else 1.0


def _task_frame(P: np.ndarray) -> tuple[complex, float]:
    """The centroid of the pose origins and the task's extent."""
    return complex(np.mean(P[:, 0] + 1j * P[:, 1])), _extent(P)


def _normalized(P: np.ndarray, frame: tuple[complex, float] | None = None) -> tuple[np.ndarray, complex, float]:
    """Poses with origins centred and scaled (by default to the poses' own centroid and unit extent).

    A fixed-frame point X is (X - centre) / scale in the new coordinates, a moving-frame
    point w is w / scale; the G-manifold's rows are then of comparable size.
    """
    z = P[:, 0] + 1j * P[:, 1]
    centre, scale = frame if frame is not None else _task_frame(P)
    zn = (z - centre) / scale
    return np.column_stack([zn.real, zn.imag, P[:, 2]]), centre, scale


def _relative_to_first(P: np.ndarray) -> np.ndarray:
    """The same motion with the fixed frame at pose 1 as moving frame: pose 1 becomes (0, 0, 0).

    A moving point's coordinates are then its fixed-frame position at pose 1.
    """
    z = P[:, 0] + 1j * P[:, 1]
    theta = P[:, 2] - P[0, 2]
    o = z - np.exp(1j * theta) * z[0]
    return np.column_stack([o.real, o.imag, theta])


def _inverted(P: np.ndarray) -> np.ndarray:
    """The inverse motion (the fixed frame moving against the coupler), relative to pose 1.

    Its centre points are the circle points of ``P`` at pose 1, and conversely.
    """
    R = _relative_to_first(P)
    o = -np.exp(-1j * R[:, 2]) * (R[:, 0] + 1j * R[:, 1])
    return np.column_stack([o.real, o.imag, -R[:, 2]])


def _system(A: np.ndarray, a, b) -> np.ndarray:
    """K(a, b): the rows of Eq. 30 with the centre (a, b) given, and Eq. 42, on [q2, q3, q6, q7, q8, 1].

    ``a`` and ``b`` may be arrays (one system per centre); the result has shape
    ``a.shape + (m + 2, 6)``.
    """
    a, b = np.broadcast_arrays(np.asarray(a, dtype=float), np.asarray(b, dtype=float))
    m = len(A)
    K = np.zeros(a.shape + (m + 2, 6))
    K[..., :m, :5] = A[:, [1, 2, 5, 6, 7]]
    K[..., :m, 5] = A[:, 0] - b[..., None] * A[:, 3] + a[..., None] * A[:, 4]  # q1 = 1, q4 = -b, q5 = a
    K[..., m, 0], K[..., m, 1], K[..., m, 2] = a, b, 1.0  # Eq. 42: q1 q6 + q2 q5 - q3 q4 = 0
    K[..., m + 1, 0], K[..., m + 1, 1], K[..., m + 1, 3] = b, -a, 2.0  # Eq. 42: 2 q1 q7 - q2 q4 - q3 q5 = 0
    return K


def _rows(P: np.ndarray) -> np.ndarray:
    """Eq. 30's rows of the poses P, each of unit length (a pose's row is defined up to scale)."""
    A = manifold_rows(to_quaternion(P[:, 0], P[:, 1], P[:, 2]))
    return A / np.linalg.norm(A, axis=1, keepdims=True)


def _circle_of(P: np.ndarray, centre: complex) -> complex:
    """The circle point (moving frame) of the RR dyad with this centre through the (normalized) poses P."""
    K = _system(_rows(P), centre.real, centre.imag)
    _, s, Vt = np.linalg.svd(K)
    if len(P) == 4 and s[-1] > _ON_CURVE * s[0]:
        raise ProblemError("center", "is not on the centre-point curve of these four poses",
                           "pick a point of center_point_curve(poses)")
    if s[-2] < _FAMILY * s[0]:
        raise ProblemError("center", "does not determine one circle point (it is the pole of the displacements)",
                           "pick another centre")
    x = Vt[-1]
    if abs(x[5]) < 1e-12 * np.max(np.abs(x)):  # zero to rounding: the last unknown, 1, scales to infinity
        raise ProblemError("center", "leaves the circle point at infinity (a slider, not an RR dyad)",
                           "pick another centre")
    q2, q3 = x[0] / x[5], x[1] / x[5]
    return complex(q3, -q2)  # u = q3, v = -q2


def _xy(z) -> np.ndarray:
    z = np.asarray(z, dtype=complex)
    return np.stack([z.real, z.imag], axis=-1)


def _point(p, name: str) -> complex:
    try:
        x, y = (float(v) for v in p)
    except (TypeError, ValueError):
        raise ProblemError(name, f"is {p!r}", "give a point (x, y)") from None
    if not (np.isfinite(x) and np.isfinite(y)):
        raise ProblemError(name, "is not finite", "give a finite point (x, y)")
    return complex(x, y)


def poles(poses) -> np.ndarray:
    """The poles P_ij of the displacements between every two poses.

    The displacement from pose i to pose j turns the plane by
    ``theta_ij = zeta_j - zeta_i`` about its pole, the one point it leaves in place:
    ``P_ij = (d_j - exp(j theta_ij) d_i) / (1 - exp(j theta_ij))`` with d the frame
    origins as complex numbers.

    Parameters
    ----------
    poses : array_like (m, 3) or Problem
        Rows (x, y, zeta), m >= 2.

    Returns
    -------
    ndarray (m, m, 2)
        ``P[i, j]`` = ``P[j, i]`` the pole of poses i and j (0-based), NaN on the diagonal.

    Raises
    ------
    ProblemError
        Two poses at the same angle: a translation, whose pole is at infinity.

    Examples
    --------
    Turning by a quarter turn about (1, 1): the frame origin moves from (0, 0) to (2, 0).

    >>> P = poles([(0, 0, 0), (2, 0, np.pi / 2)])
    >>> P[0, 1].round(12).tolist()
    [1.0, 1.0]
    """
    P = _as_poses(poses, tuple(range(2, 1000)), "poles")
    d = P[:, 0] + 1j * P[:, 1]
    m = len(P)
    out = np.full((m, m), np.nan + 1j * np.nan)
    for i in range(m):
        for j in range(i + 1, m):
            rot = np.exp(1j * (P[j, 2] - P[i, 2]))
            if abs(1 - rot) < _SAME_POSE:
                raise ProblemError(f"poses {i + 1} and {j + 1}", "have the same angle: their pole is at infinity",
                                   "turn one of them (a pure translation has no finite pole)")
            out[i, j] = out[j, i] = (d[j] - rot * d[i]) / (1 - rot)
    return _xy(out)


def center_point(poses, circle_point) -> np.ndarray:
    """The centre (fixed pivot) of a circle point: 3-position synthesis.

    The circle point's three positions lie on a circle about the centre (the
    graphical construction intersects two perpendicular bisectors); solved here as
    the circle point's RR dyad through the poses.

    Parameters
    ----------
    poses : array_like (3, 3) or (4, 3)
        With four poses the circle point must lie on :func:`circle_point_curve`.
    circle_point : (x, y)
        The moving pivot in the fixed frame at pose 1.

    Returns
    -------
    ndarray (2,)

    Examples
    --------
    Three poses of Example 1's coupler on the circuit of Table 2 (B at (-1, 4) where the crank is at pi/4):

    >>> from linkage_lab.mechanisms import example1_circuit, example1_mechanism
    >>> fb = example1_mechanism()
    >>> point, zeta = fb.coupler_pose(np.array([np.pi / 4, 2.0, 3.0]), example1_circuit().sign)
    >>> poses = np.column_stack([point.real, point.imag, zeta])
    >>> center_point(poses, (-1, 4)).round(9).tolist()
    [2.0, 1.0]
    """
    P = _as_poses(poses, (3, 4), "center_point")
    X = _point(circle_point, "circle_point")
    # the centre of X is the circle point of X in the inverted motion, whose pose 1 is the identity
    Q, c, s = _normalized(_inverted(P))
    return _xy(s * _circle_of(Q, (X - c) / s))  # a moving-frame point of the inverted motion: scaled, not shifted


def circle_point(poses, center) -> np.ndarray:
    """The circle point (moving pivot, fixed frame at pose 1) of a centre: 3-position synthesis.

    Parameters
    ----------
    poses : array_like (3, 3) or (4, 3)
        With four poses the centre must lie on :func:`center_point_curve`.
    center : (x, y)
        The fixed pivot.

    Returns
    -------
    ndarray (2,)

    Examples
    --------
    >>> from linkage_lab.mechanisms import example1_circuit, example1_mechanism
    >>> fb = example1_mechanism()
    >>> point, zeta = fb.coupler_pose(np.array([np.pi / 4, 2.0, 3.0]), example1_circuit().sign)
    >>> circle_point(np.column_stack([point.real, point.imag, zeta]), (-3, 0)).round(9).tolist()
    [-2.0, 1.0]
    """
    P = _as_poses(poses, (3, 4), "circle_point")
    C = _point(center, "center")
    Q, c, s = _normalized(P)
    w = s * _circle_of(Q, (C - c) / s)  # moving frame
    return _xy(P[0, 0] + 1j * P[0, 1] + np.exp(1j * P[0, 2]) * w)


def _cubic_points(P: np.ndarray, reach: float, spacing: float) -> np.ndarray:
    """Zeros of det K(a, b) (four normalized poses) within ``reach`` of the origin, as complex numbers.

    det K is a cubic in (a, b) (three of its rows are linear in the centre, the rest
    constant), so along any line it is a cubic polynomial of the line's parameter: it
    is interpolated at four points and solved. Lines run in both directions at
    ``spacing``; a curve's points then lie at most ``spacing * sqrt(2)`` apart along it.
    """
    A = _rows(P)
    levels = np.arange(-reach, reach + spacing / 2, spacing)
    nodes = reach * np.cos(np.pi * (np.arange(4) + 0.5) / 4)  # Chebyshev nodes: a well-posed interpolation
    V = np.vander(nodes / reach, 4, increasing=True)
    found = []
    for horizontal in (True, False):
        lv, nd = np.meshgrid(levels, nodes, indexing="ij")
        a, b = (nd, lv) if horizontal else (lv, nd)
        det = np.linalg.det(_system(A, a, b))  # (lines, 4)
        c0, c1, c2, c3 = np.linalg.solve(V, det.T)  # the cubic in t = s / reach on each line
        # its roots, all lines at once: eigenvalues of the companion matrices (a line where the
        # curve's cubic terms vanish, c3 = 0, meets the curve at fewer finite points: those are lost
        # on this family and found on the other)
        lead = np.where(np.abs(c3) > 1e-12 * (np.abs(c0) + np.abs(c1) + np.abs(c2) + np.abs(c3)), c3, np.nan)
        companion = np.zeros((len(levels), 3, 3))
        companion[:, 1, 0] = companion[:, 2, 1] = 1.0
        companion[:, :, 2] = -np.column_stack([c0, c1, c2]) / lead[:, None]
        ok = np.isfinite(lead)
        t = np.linalg.eigvals(companion[ok])
        level = np.broadcast_to(levels[ok][:, None], t.shape)
        # simple real roots come out with imaginary parts at rounding level; a pair of roots near a
        # tangency splits into a complex pair of about sqrt(rounding) = 1e-8 and is dropped here: the
        # lines of the other direction cross the curve there and find it
        real = (np.abs(t.imag) < 1e-9) & (np.abs(t.real) <= 1)
        s, level = reach * t.real[real], level[real]
        found.append(s + 1j * level if horizontal else level + 1j * s)
    z = np.concatenate(found)
    return z[np.abs(z) <= reach]


def center_point_curve(poses, reach: float = 10.0, spacing: float = 0.01) -> np.ndarray:
    """Points of the centre-point curve of four poses: every fixed pivot of an RR dyad through them.

    The curve is the cubic ``det K(a, b) = 0`` of the module's docstring, the G-manifold's
    one-parameter family of dyads through four poses; it passes through the six
    poles (Burmester). Pair a point with its moving pivot by :func:`circle_point`.

    Parameters
    ----------
    poses : array_like (4, 3) or Problem
    reach : float
        Points within ``reach`` task extents (the largest distance between two pose
        origins) of the origins' centroid are returned: the curve runs to infinity.
    spacing : float
        Neighbouring points lie at most ``spacing * sqrt(2)`` task extents apart along
        the curve. The default, a hundredth of the task, is finer than a line drawn at
        the task's scale.

    Returns
    -------
    ndarray (N, 2)
        Points on the curve, not in order along it (draw them as dots); none when the
        whole curve lies farther (four poses close together, e.g. near a dead centre,
        put every pivot far away).

    Examples
    --------
    The fixed pivots of a simulated four-bar lie on the curve of four of its poses:

    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> fb = example1_mechanism()
    >>> point, zeta = fb.coupler_pose(np.array([0.3, 1.2, 2.4, 4.0]), fb.circuits()[0].sign)
    >>> curve = center_point_curve(np.column_stack([point.real, point.imag, zeta]))
    >>> [bool(np.min(np.hypot(*(curve - [p.real, p.imag]).T)) < 0.05) for p in (-3, 2 + 1j)]
    [True, True]
    """
    P = _as_poses(poses, (4,), "center_point_curve")
    if reach <= 0 or spacing <= 0 or reach / spacing > 1e5:
        raise ProblemError("reach, spacing", f"are {reach}, {spacing}",
                           "give positive numbers with reach / spacing at most 1e5")
    Q, c, s = _normalized(P)
    return _xy(c + s * _cubic_points(Q, reach, spacing))


def circle_point_curve(poses, reach: float = 10.0, spacing: float = 0.01) -> np.ndarray:
    """Points of the circle-point curve of four poses, in the fixed frame at pose 1.

    Every moving pivot of an RR dyad through the poses, where it sits at pose 1 (as
    the synthesis reports dyads): the centre-point curve of the inverted motion.
    Pair a point with its fixed pivot by :func:`center_point`.

    Parameters
    ----------
    poses : array_like (4, 3) or Problem
        Four poses (x, y, angle).
    reach : float
        Points within ``reach`` task extents of the pose origins' centroid are returned.
    spacing : float
        Neighbouring points lie at most ``spacing * sqrt(2)`` task extents apart (as
        :func:`center_point_curve`).

    Returns
    -------
    ndarray (N, 2)
        Points on the curve, not in order along it.

    Examples
    --------
    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> fb = example1_mechanism()
    >>> phi = np.array([0.3, 1.2, 2.4, 4.0]); sign = fb.circuits()[0].sign
    >>> point, zeta = fb.coupler_pose(phi, sign)
    >>> curve = circle_point_curve(np.column_stack([point.real, point.imag, zeta]))
    >>> B = fb.pivots(phi[:1], sign)["moving"][1][0]  # output moving pivot at pose 1
    >>> bool(np.min(np.hypot(*(curve - [B.real, B.imag]).T)) < 0.05)
    True
    """
    P = _as_poses(poses, (4,), "circle_point_curve")
    if reach <= 0 or spacing <= 0 or reach / spacing > 1e5:
        raise ProblemError("reach, spacing", f"are {reach}, {spacing}",
                           "give positive numbers with reach / spacing at most 1e5")
    # the inverted motion's fixed frame is the frame at pose 1: measured in the task's own centre and extent
    Q, c, s = _normalized(_inverted(P), _task_frame(P))
    return _xy(c + s * _cubic_points(Q, reach, spacing))


def burmester_points(poses) -> tuple[np.ndarray, np.ndarray]:
    """The RR dyads through five poses: Burmester's centre and circle points.

    Five poses leave a pencil of G-manifold coefficients (Eqs. 31-41, the three
    smallest singular vectors); its points on both quadrics of Eq. 42 are the dyads,
    none, two or four of them real (the synthesis' own route,
    :func:`~linkage_lab.gmanifold.fit_manifold` and :func:`~linkage_lab.gmanifold.intersect_pencil`).
    Dyads whose centre lies at infinity (sliders) are left out.

    Parameters
    ----------
    poses : array_like (5, 3) or Problem

    Returns
    -------
    centers, circle_points : ndarray (k, 2)
        Fixed pivots, and the matching moving pivots in the fixed frame at pose 1.

    Examples
    --------
    Five poses of Example 1's mechanism: its two dyads are among the Burmester pairs.

    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> fb = example1_mechanism()
    >>> point, zeta = fb.coupler_pose(np.array([0.3, 1.2, 2.4, 4.0, 5.1]), fb.circuits()[0].sign)
    >>> centers, circles = burmester_points(np.column_stack([point.real, point.imag, zeta]))
    >>> len(centers), [bool(np.any(np.hypot(*(centers - p).T) < 1e-9)) for p in ([-3, 0], [2, 1])]
    (4, [True, True])
    """
    P = _as_poses(poses, (5,), "burmester_points")
    Q, c, s = _normalized(P)
    fit = fit_manifold(manifold_rows(to_quaternion(Q[:, 0], Q[:, 1], Q[:, 2])))
    centers, circles = [], []
    for q in intersect_pencil(fit.pencil):
        d = dyad_from_q(q)
        if d is None or d.type != "RR":
            continue
        centers.append(c + s * d.fixed_pivot)
        circles.append(P[0, 0] + 1j * P[0, 1] + np.exp(1j * P[0, 2]) * s * d.moving_pivot)
    return _xy(np.array(centers, dtype=complex)).reshape(-1, 2), _xy(np.array(circles, dtype=complex)).reshape(-1, 2)


def cognates(linkage: dict) -> tuple[dict, dict]:
    """The two Roberts cognates: the other four-bars drawing the same coupler curve.

    With crank u = A - A0, coupler w = B - A, rocker v = B - B0 and the coupler point
    P = A + kappa w (kappa complex: the coupler triangle's shape), the third fixed
    pivot is C0 = A0 + kappa (B0 - A0) (triangle A0 B0 C0 similar to A B P), and

    * cognate 1: A0 - A1 - C1 - C0 with A1 = A0 + kappa w (parallelogram A0 A P A1),
      C1 = C0 + kappa v; its coupler turns with the crank;
    * cognate 2: C0 - C2 - B2 - B0 with C2 = C0 + (1 - kappa) u, B2 = B0 + (kappa - 1) w
      (parallelogram B0 B P B2); its coupler turns with the rocker, its input link
      C0 C2 with the crank (a crank-rocker's cognate 2 has a crank).

    Each reaches P with every configuration of the original (Cayley's diagram).

    Parameters
    ----------
    linkage : dict
        A linkage object of the ``--json`` output (or of ``SynthesisResult.to_dict()``):
        ``fixed_pivots`` [A0, B0], ``moving_pivots`` [A, B] (fixed frame),
        ``coupler_point`` P and ``coupler_angle``, each point an (x, y) pair.

    Returns
    -------
    tuple of two dict
        The cognates in the same form: input dyad first, in the configuration given,
        with the original's coupler angle (each cognate's coupler frame coincides with the
        original's there and turns with its own coupler).

    Examples
    --------
    >>> ex1 = {"fixed_pivots": [[-3, 0], [2, 1]], "moving_pivots": [[-2, 1], [-1, 4]],
    ...        "coupler_point": [1, -1], "coupler_angle": 0.0}
    >>> one, two = cognates(ex1)
    >>> one["fixed_pivots"][0], two["fixed_pivots"][1]
    ([-3.0, 0.0], [2.0, 1.0])
    """
    if not isinstance(linkage, dict):
        raise ProblemError("linkage", f"is a {type(linkage).__name__}",
                           "pass a linkage object of the --json output (a dict)")
    keys = ("fixed_pivots", "moving_pivots", "coupler_point", "coupler_angle")
    for k in keys:
        if k not in linkage:
            raise ProblemError("linkage", f"has no {k!r}", "pass a linkage object of the --json output ("
                               + ", ".join(keys) + ")")
    fixed, moving = linkage["fixed_pivots"], linkage["moving_pivots"]
    if len(fixed) != 2 or len(moving) != 2 or any(p is None for p in (*fixed, *moving)):
        raise ProblemError("linkage", "is not an RR-RR four-bar",
                           "cognates are drawn for four-bars with four revolute joints")
    A0, B0 = (_point(p, "fixed_pivots") for p in fixed)
    A, B = (_point(p, "moving_pivots") for p in moving)
    P = _point(linkage["coupler_point"], "coupler_point")
    angle = float(linkage["coupler_angle"])
    if abs(B - A) <= 1e-12 * max(abs(A), abs(B), 1.0):
        raise ProblemError("moving_pivots", "coincide", "give a coupler with two distinct pivots")
    kappa = (P - A) / (B - A)
    u, w, v = A - A0, B - A, B - B0
    C0 = A0 + kappa * (B0 - A0)

    def linkage_dict(f1, m1, f2, m2):
        return {"fixed_pivots": _xy([f1, f2]).tolist(), "moving_pivots": _xy([m1, m2]).tolist(),
                "coupler_point": _xy(P).tolist(), "coupler_angle": angle}

    return (linkage_dict(A0, A0 + kappa * w, C0, C0 + kappa * v),
            linkage_dict(C0, C0 + (1 - kappa) * u, B0, B0 + (kappa - 1) * w))
