"""The orientations at which an input dyad reaches every position (Eq. 16 read geometrically, notes sec. 3).

An input dyad that carries the MIC (:mod:`linkage_lab.input_link`) turns the
path points into poses: at orientation ζ its moving pivot A = z + exp(jζ) a must
lie on its circle |A - A0| = l, which two orientations meet
(:func:`reaching_roots`). :func:`reaching_orientations` takes the one nearer
Eq. 16's estimate; :func:`fitting_orientations` the choice at which an output
dyad fits every position best (the G-manifold's residual, Eqs. 39-42). The
synthesis fits the output dyads to each.
"""

from __future__ import annotations

import cmath

import numpy as np

from .dyads import Dyad
from .gmanifold import COLUMN_SCALE, fit_manifold, manifold_rows, pencil_points
from .input_link import rr_dyad
from .quaternion import to_quaternion

__all__ = ["reaching_orientations", "reaching_roots", "reach_modulus", "fitting_orientations"]


def reaching_orientations(dyad: Dyad, z: np.ndarray, zeta: np.ndarray, pose_mask: np.ndarray,
                          pin: complex | None = None):
    """The orientations at which an input dyad's coupler point reaches each path point.

    Eq. 16 read geometrically (notes, sec. 3): at orientation ζ the input link's
    moving pivot is A = z + exp(jζ) a (a: its moving-frame pivot) and must lie on
    its circle |A - A0| = l. With d = z - A0 and w = conj(d) a that is
    |w| cos(ζ + arg w) = (l² - |d|² - |a|²) / 2: two orientations, of which the
    one nearer to ``zeta`` (the MSP's, Eq. 16) is taken. Where the circle is out
    of reach the nearest orientation is taken. Poses keep their given angles.

    Parameters
    ----------
    dyad : Dyad
        An RR input dyad.
    z : ndarray of complex
        Every position.
    zeta : ndarray
        The orientations of Eq. 16 (the given angles at poses).
    pose_mask : ndarray of bool
        Which positions are poses.
    pin : complex, optional
        The input link's moving pivot at position 1 (fixed frame) that a crank
        MIC prescribes: of the two orientations there, the one that puts it at
        ``pin`` is taken.

    Returns
    -------
    zeta : ndarray
        One angle per position.
    modulus : ndarray
        |A - A0| / l at each position: 1 where the dyad meets it, the measure of
        consistency of :meth:`linkage_lab.orientation.MSP.orientation`.

    Examples
    --------
    A pin on the unit circle about the origin, the coupler point 1 behind it (a = 1): the pose at
    -2 is met at angle 0, the path point 1 + j at angle π (pin at j):

    >>> d = rr_dyad(0j, 1 + 0j, 1.0)
    >>> zeta, modulus = reaching_orientations(d, np.array([-2 + 0j, 1 + 1j]), np.array([0.0, 2.0]),
    ...                                       np.array([True, False]))
    >>> zeta.round(9).tolist(), modulus.round(9).tolist()
    ([0.0, 3.141592654], [1.0, 1.0])
    """
    up, down, ok = reaching_roots(dyad, z)
    near_up = np.abs(np.angle(np.exp(1j * (up - zeta)))) <= np.abs(np.angle(np.exp(1j * (down - zeta))))
    out = np.where(pose_mask | ~ok, zeta, np.where(near_up, up, down))
    if pin is not None and not pose_mask[0] and dyad.moving_pivot != 0:
        out[0] = cmath.phase((pin - z[0]) / dyad.moving_pivot)
    return out, reach_modulus(dyad, z, out)


def reaching_roots(dyad: Dyad, z: np.ndarray):
    """The two orientations at which an RR input dyad's coupler point reaches each position.

    With d = z - A0 and w = conj(d) a, the circle |z + exp(jζ) a - A0| = l is
    |w| cos(ζ + arg w) = (l² - |d|² - |a|²) / 2, whose roots are
    ζ = -arg w ± arccos(...); out of reach, the arccos is clipped (the one
    nearest orientation, twice).

    Parameters
    ----------
    dyad : Dyad
    z : ndarray of complex

    Returns
    -------
    up, down : ndarray
        The roots -arg w + arccos and -arg w - arccos.
    ok : ndarray of bool
        Where w != 0 (z not at the fixed pivot, a != 0).

    Examples
    --------
    >>> up, down, ok = reaching_roots(rr_dyad(0j, 1 + 0j, 1.0), np.array([1 + 1j]))
    >>> up.round(9).tolist(), down.round(9).tolist(), ok.tolist()
    ([3.141592654], [-1.570796327], [True])
    """
    A0, a, l = dyad.fixed_pivot, dyad.moving_pivot, dyad.length
    d = np.asarray(z, dtype=complex) - A0
    w = np.conj(d) * a
    h = (l * l - np.abs(d) ** 2 - abs(a) ** 2) / 2
    ok = np.abs(w) > 0
    c = np.clip(np.divide(h, np.abs(w), out=np.zeros_like(h), where=ok), -1.0, 1.0)
    psi, turn = np.angle(w), np.arccos(c)
    return -psi + turn, -psi - turn, ok


def reach_modulus(dyad: Dyad, z: np.ndarray, zeta: np.ndarray) -> np.ndarray:
    """|A - A0| / l at each position: 1 where the input dyad meets it at orientation ζ.

    Parameters
    ----------
    dyad : Dyad
    z : ndarray of complex
    zeta : ndarray

    Returns
    -------
    ndarray

    Examples
    --------
    >>> reach_modulus(rr_dyad(0j, 1 + 0j, 1.0), np.array([1 + 1j, 0j]), np.array([np.pi, 0.0])).round(9).tolist()
    [1.0, 1.0]
    """
    return np.abs(np.asarray(z) + np.exp(1j * np.asarray(zeta)) * dyad.moving_pivot - dyad.fixed_pivot) / dyad.length


def fitting_orientations(dyad: Dyad, z: np.ndarray, zeta: np.ndarray, held: np.ndarray,
                         rows: np.ndarray | None = None, sense: int | None = None, most: int = 6,
                         same: float = 1e-6) -> list[np.ndarray]:
    """Of the two orientations at each path point, the choice at which an output dyad fits every position best.

    :func:`reaching_orientations` takes at each path point the root nearer to
    Eq. 16's estimate, which is only an estimate: where it lies between the two
    roots it may take the wrong one, and no output dyad then meets every
    position. Every choice of roots at the path points that lets the input
    link turn in ``sense`` over less than a turn along the positions (as a
    crank driving them in order must) turns the positions into poses; each
    choice's G-manifold fit (Eqs. 39-42) is scored by the least residual
    |A q| of its real dyads other than the input dyad itself, which meets
    every choice (q of unit length in the fit's scaled coordinates), and the
    choice of least residual is returned where it differs from ``zeta``. With five positions or fewer every choice admits
    dyads (Burmester's five poses) and the residual cannot tell them apart:
    every other choice is returned, for the simulation to judge. Nothing is
    where more than ``most`` path points are free (2 ** most fits, about 6 ms
    at the default).

    Parameters
    ----------
    dyad : Dyad
        The RR input dyad.
    z : ndarray of complex
        Every position.
    zeta : ndarray
        The orientations of :func:`reaching_orientations`.
    held : ndarray of bool
        The positions whose orientation is known: the poses, and position 1 where a crank MIC fixes it.
    rows : ndarray (c, 8), optional
        The motion constraints that bind the output (:func:`linkage_lab.dyads.motion_constraint_rows`).
    sense : int, optional
        +1 (counter-clockwise) or -1: the input link's sense along the positions.
    most : int
        The most path points whose roots are chosen.
    same : float
        A real point of a fit whose unit q is this near the input dyad's (either sign) is the input dyad.

    Returns
    -------
    list of ndarray
        The orientations of each choice returned.

    Examples
    --------
    Seven positions of a known four-bar, its input dyad given; at two path points the other root is taken
    (the wrong one): the choice that lets an output dyad fit them all is the mechanism's own.

    >>> from linkage_lab.mechanisms import random_grashof_fourbar
    >>> fb = random_grashof_fourbar(np.random.default_rng(3))
    >>> c = fb.circuits()[0]
    >>> z, true = fb.coupler_pose(np.linspace(0.3, 4.0, 7), c.sign)
    >>> up, down, _ = reaching_roots(fb.input, z)
    >>> other = np.where(np.abs(np.angle(np.exp(1j * (up - true)))) < 1e-9, down, up)
    >>> wrong = true.copy()
    >>> wrong[[2, 5]] = other[[2, 5]]
    >>> pose = np.array([True] + [False] * 6)
    >>> [found] = fitting_orientations(fb.input, z, wrong, pose)
    >>> float(np.max(np.abs(np.angle(np.exp(1j * (found - true)))))) < 1e-9
    True
    """
    z = np.asarray(z, dtype=complex)
    zeta = np.asarray(zeta, dtype=float)
    free = ~np.asarray(held, dtype=bool)
    up, down, ok = reaching_roots(dyad, z)
    free &= ok & (np.abs(np.angle(np.exp(1j * (up - down)))) > 1e-12)
    k = int(free.sum())
    if k == 0 or k > most:
        return []
    choices = (np.arange(2 ** k)[:, None] >> np.arange(k)) & 1  # every choice of roots, one row each
    stack = np.broadcast_to(zeta, (len(choices), len(z))).copy()
    stack[:, free] = np.where(choices == 1, up[free], down[free])
    other = ~np.all(np.abs(np.angle(np.exp(1j * (stack - zeta)))) < 1e-12, axis=1)
    if sense is not None:  # the input link turns one way over less than a turn along the positions
        arm = z + np.exp(1j * stack) * dyad.moving_pivot - dyad.fixed_pivot
        steps = np.mod(sense * np.angle(arm[:, 1:] / arm[:, :-1]), 2 * np.pi)
        keep = steps.sum(axis=1) < 2 * np.pi
        stack, other = stack[keep], other[keep]
    if len(z) <= 5 or not len(stack):
        return list(stack[other])
    A = manifold_rows(to_quaternion(np.broadcast_to(z.real, stack.shape), np.broadcast_to(z.imag, stack.shape),
                                    stack))
    fits = fit_manifold(A, rows)
    scaled = A * COLUMN_SCALE
    scaled /= np.linalg.norm(scaled, axis=-1, keepdims=True)
    own = rr_dyad(dyad.fixed_pivot, dyad.moving_pivot, dyad.length).q  # unit
    best, best_residual = None, np.inf
    for i in range(len(stack)):
        for q in pencil_points(fits.pencil[i]):
            unit = np.asarray(q) / np.linalg.norm(q)
            if min(np.linalg.norm(unit - own), np.linalg.norm(unit + own)) < same:
                continue  # the input dyad itself, which meets every choice it reaches
            y = np.asarray(q) / COLUMN_SCALE
            residual = np.linalg.norm(scaled[i] @ y) / np.linalg.norm(y)
            if residual < best_residual:
                best, best_residual = i, residual
    return [] if best is None or not other[best] else [stack[best]]
