"""Circuits of four-bars, traced and sampled for many linkages at once.

A *circuit* is a connected piece of the configuration curve: where the input turns fully,
each assembly sign is one; where it rocks over an arc [φa, φb], the two signs meet at the
arc's ends in one closed circuit. :func:`trace_circuits` finds the circuits of many
four-bars at once; :class:`CircuitBatch` samples many circuits and finds the coupler point
of each nearest to given points (the paper's path errors, Sec. 6).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ._kernels.grid import closure_matrix, coupler_halves, grid_discriminant
from .closure import Closure, closure, closure_real, closure_slope, coupler_angle
from .nearest import nearest_samples, other_passes

__all__ = ["TWO_PI", "frac", "Circuit", "CircuitBatch", "trace_circuits"]
TWO_PI = 2 * np.pi


def frac(s) -> np.ndarray:
    """s mod 1, the loop parameter on [0, 1): s - floor(s) (``np.mod(s, 1.0)`` to the last bit).

    Parameters
    ----------
    s : float or array

    Returns
    -------
    ndarray

    Examples
    --------
    >>> frac([1.25, -0.25, -2.0]).tolist()
    [0.25, 0.75, 0.0]
    """
    s = np.asarray(s, dtype=float)
    return s - np.floor(s)


@dataclass(frozen=True)
class Circuit:
    """One closed circuit of a four-bar, parametrized by s in [0, 1).

    For a full-turn input s maps to φ = 2π s on one assembly sign; for a rocking
    input the first half runs the arc on one sign (cosine-spaced, so the dead
    centres at the ends are well sampled), the second half returns on the other.

    Attributes
    ----------
    linkage : FourBar
    arc : (float, float) or None
        The input's arc [φa, φb] of a rocking input; None where it turns fully.
    sign : int
        The assembly sign of a full-turn circuit.

    Examples
    --------
    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> c = example1_mechanism().circuits()[0]
    >>> c.arc, c.sign, c.parameters(np.array([0.25]))[0].round(6).tolist()
    (None, 1, [1.570796])
    """

    linkage: object  # the FourBar (linkage_lab.fourbar)
    arc: tuple[float, float] | None  # None: the input turns fully
    sign: int = 1  # assembly sign for a full-turn circuit

    def parameters(self, s):
        """Input angle φ and assembly sign at loop parameter s.

        Parameters
        ----------
        s : array
            Loop parameters (taken mod 1).

        Returns
        -------
        phi, sign : arrays shaped like s

        Examples
        --------
        >>> from linkage_lab.mechanisms import example1_mechanism
        >>> circuit = example1_mechanism().circuits()[1]  # Example 1's crank-rocker, the assembly of position 1
        >>> phi, sign = circuit.parameters(np.array([0.125, 1.125]))  # a full turn: φ = 2π s
        >>> phi.round(6).tolist(), sign.tolist()
        ([0.785398, 0.785398], [-1, -1])
        """
        s = frac(s)
        if self.arc is None:
            return TWO_PI * s, np.full(s.shape, self.sign)
        a, b = self.arc
        u = np.where(s < 0.5, 2 * s, 2 - 2 * s)
        return a + (b - a) * (1 - np.cos(np.pi * u)) / 2, np.where(s < 0.5, 1, -1)

    def at(self, s):
        """Coupler point (complex) and coupler angle ζ at loop parameter s.

        Parameters
        ----------
        s : array

        Returns
        -------
        point : complex array
        zeta : array

        Examples
        --------
        >>> from linkage_lab.mechanisms import example1_mechanism
        >>> circuit = example1_mechanism().circuits()[1]  # Example 1's crank-rocker, the assembly of position 1
        >>> point, zeta = circuit.at(np.array([0.125]))  # φ = π/4: position 1 of the paper's Table 2
        >>> np.round(point, 9).tolist(), np.round(zeta, 9).tolist()
        ([(1-1j)], [0.0])
        """
        phi, sign = self.parameters(s)
        return self.linkage.coupler_pose(phi, sign)

    def sample(self, count: int = 720):
        """Loop parameters, coupler points and angles at ``count`` even steps of s.

        Parameters
        ----------
        count : int

        Returns
        -------
        s, point, angle : arrays (count,)

        Examples
        --------
        >>> from linkage_lab.mechanisms import example1_mechanism
        >>> circuit = example1_mechanism().circuits()[1]  # Example 1's crank-rocker, the assembly of position 1
        >>> s, point, angle = circuit.sample(8)
        >>> s.tolist(), point.shape
        ([0.0, 0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875], (8,))
        """
        s = np.arange(count) / count
        point, angle = self.at(s)
        return s, point, angle

    def nearest(self, z, count: int = 720, newton_steps: int = 6):
        """Loop parameter of the coupler point nearest to each of the points ``z``.

        Dense sampling finds the nearest sample; Newton's method on |P(s) - z|²
        with finite differences then converges onto the curve, from it and from
        the best sample of any other pass of the curve that could come nearer. The
        work is done by :class:`CircuitBatch`, which runs many circuits at once.

        Parameters
        ----------
        z : array of complex (N,)
            The points.
        count : int
            Samples of the circuit.
        newton_steps : int
            Newton steps from the nearest sample.

        Returns
        -------
        ndarray (N,)
            Loop parameters in [0, 1).

        Examples
        --------
        >>> from linkage_lab.mechanisms import example1_mechanism
        >>> circuit = example1_mechanism().circuits()[1]  # Example 1's crank-rocker, the assembly of position 1
        >>> circuit.nearest(np.array([1 - 1j])).round(9).tolist()  # position 1 lies on it at φ = π/4
        [0.125]
        """
        return CircuitBatch([self]).nearest(z, count, newton_steps)[0]


# -- many linkages at once ------------------------------------------------------------
def _coefficient_arrays(fourbars) -> Closure:
    """The :class:`~linkage_lab.closure.Closure` of each linkage, stacked: nine arrays of shape (F,)."""
    rows = [fb.coefficients() for fb in fourbars]
    cols = list(zip(*rows)) if rows else [()] * 9
    kinds = (complex, float, complex, float, complex, complex, float, float, complex)
    return Closure(*(np.array(c, dtype=k) for c, k in zip(cols, kinds)))


def _take(k: Closure, rows) -> Closure:
    """The closures of the linkages ``rows``."""
    return Closure(*(c[rows] for c in k))


def _discriminant(k, phi):
    A = k.A0 + k.l * np.exp(1j * phi)
    E, F, G = closure(k, A)
    return E**2 + F**2 - G**2


def _pose(k, phi, sign):
    """Coupler point and angle ζ at input angle φ on assembly sign ±1."""
    A = k.A0 + k.l * np.exp(1j * phi)
    zeta = coupler_angle(*closure(k, A), sign)
    return A - k.a_m * np.exp(1j * zeta), zeta


def _points(k, cos_phi, sin_phi, sign):
    """Coupler points only (no angle) from cos φ and sin φ, in real arithmetic with no trigonometry.

    The same point as :func:`_pose`: exp(jζ) = (E + jF)/R (c ± j sqrt(1 - c²))
    with c = G / R clipped to [-1, 1]; computed through :func:`_point_halves`.
    """
    xb, xd, yb, yd = _point_halves(k, cos_phi, sin_phi)
    return xb + sign * xd, yb + sign * yd


def _point_halves(k, cos_phi, sin_phi):
    """The coupler point split by assembly sign: x = xb + sign xd, y = yb + sign yd.

    With e + jf = (E + jF)/R and c = G/R clipped, the point of :func:`_points` is
    A - a_m (e + jf)(c + j sign sqrt(1 - c²)); the two signs share everything but
    the last product, so a full-turn linkage's two circuits cost little more than one.
    """
    return coupler_halves(k.a_m, *closure_real(k, cos_phi, sin_phi))


def _refine_edges(k, lo, hi, steps: int = 5):
    """Where the discriminant changes sign in [lo, hi], for many brackets at once.

    Matches :meth:`FourBar._edge`: lo if the discriminant vanishes there, hi if
    it vanishes at hi or does not change sign; otherwise the root, found by a
    secant start and safeguarded Newton steps on the analytic derivative.
    """
    flo, fhi = _discriminant(k, lo), _discriminant(k, hi)
    root = flo * fhi < 0
    with np.errstate(divide="ignore", invalid="ignore"):
        x = np.where(root, lo - flo * (hi - lo) / np.where(root, fhi - flo, 1.0), hi)
    for _ in range(steps):
        (E, F, G), (dE, dF, dG) = closure_slope(k, x)
        f = E**2 + F**2 - G**2
        df = 2 * (E * dE + F * dF - G * dG)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(df != 0, -f / np.where(df != 0, df, 1.0), 0.0)
        x = np.where(root, np.clip(x + step, lo, hi), x)
    return np.where(flo == 0, lo, x)


def trace_circuits(fourbars, grid: int = 720) -> list[list[Circuit]]:
    """The circuits of many linkages at once, stored as each one's ``circuits()``.

    The discriminant is evaluated on one (linkages, grid) array and the ends of
    every rocking arc are refined together, with no Python loop over samples.

    Parameters
    ----------
    fourbars : sequence of FourBar
    grid : int
        Input angles sampled per turn to find where each linkage assembles.

    Returns
    -------
    list of list of Circuit
        Each linkage's circuits (empty where it cannot be assembled), also kept
        as its ``circuits()``.

    Examples
    --------
    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> [[c.sign for c in cs] for cs in trace_circuits([example1_mechanism()])]
    [[1, -1]]
    """
    todo = [fb for fb in fourbars if "circuits" not in fb._cache]
    if todo:
        k = _coefficient_arrays(todo)
        phi = np.arange(grid) * TWO_PI / grid
        ok = grid_discriminant(k, grid) >= 0
        full = ok.all(axis=1)
        # each change of sign between grid points i and i + 1, in the order of a walk once around
        # from the first grid point outside the arcs (so edges come in (on, off) pairs)
        change = np.empty_like(ok)
        np.not_equal(ok[:, :-1], ok[:, 1:], out=change[:, :-1])
        np.not_equal(ok[:, -1], ok[:, 0], out=change[:, -1])
        rows, cols = np.divmod(np.flatnonzero(change), grid)
        start = np.argmin(ok, axis=1)  # first grid point outside
        order = np.lexsort(((cols - start[rows]) % grid, rows))
        rows, cols = rows[order], cols[order]
        ends = np.empty(0)
        if len(rows):
            lo = phi[cols]
            ends = _refine_edges(_take(k, rows), lo, lo + TWO_PI / grid).tolist()
        first = np.searchsorted(rows, np.arange(len(todo))).tolist()
        last = np.searchsorted(rows, np.arange(len(todo)), side="right").tolist()
        for i, fb in enumerate(todo):
            if full[i]:
                result = [Circuit(fb, None, 1), Circuit(fb, None, -1)]
            else:
                result = []
                for j in range(first[i], last[i], 2):
                    a, b = ends[j], ends[j + 1]
                    if b <= a:
                        b += TWO_PI
                    result.append(Circuit(fb, (a, b)))
            fb._cache["circuits"] = result
    return [fb._cache["circuits"] for fb in fourbars]


_GRIDS: dict = {}


def _sample_grid(count: int) -> dict:
    """Per-sample constants of the loop parameter s = i / count (cached).

    A rocking circuit's first half runs its arc on one sign and the second half
    returns over the same input angles on the other: sample i and count - i share
    φ, so the arc is evaluated at ``w`` (i = 0 .. count // 2) only.
    """
    if count not in _GRIDS:
        phi = TWO_PI * (np.arange(count) / count)
        half = np.arange(count // 2 + 1)
        _GRIDS[count] = {"basis": np.stack([np.ones(count), np.cos(phi), np.sin(phi)]),
                         "w": (1 - np.cos(np.pi * (2 * half / count))) / 2}
    return _GRIDS[count]


class CircuitBatch:
    """Many circuits (of one or many linkages) evaluated through stacked arrays.

    Parameters
    ----------
    circuits : sequence of Circuit

    Examples
    --------
    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> batch = CircuitBatch(example1_mechanism().circuits())
    >>> s = batch.nearest([1 - 1j])
    >>> point, zeta = batch.at(s)
    >>> round(float(np.abs(point - (1 - 1j)).min()), 9)
    0.0
    """

    def __init__(self, circuits):
        self.circuits = list(circuits)
        self._full = np.array([c.arc is None for c in self.circuits], dtype=bool)[:, None]
        self._sign = np.array([c.sign for c in self.circuits], dtype=float)[:, None]
        arcs = np.array([c.arc if c.arc is not None else (0.0, 0.0) for c in self.circuits], dtype=float)
        arcs = arcs.reshape(-1, 2)
        self._a, self._b = arcs[:, :1], arcs[:, 1:]
        self._arc_rows = np.flatnonzero(~self._full[:, 0])
        rows = self._arc_rows  # the rocking circuits: a slice where they come last (no gathers then)
        self._arc = slice(rows[0], None) if len(rows) and rows[0] == len(self.circuits) - len(rows) else rows
        self._a_arc, self._b_arc = self._a[self._arc], self._b[self._arc]

    @cached_property
    def _k(self) -> Closure:
        """The circuits' :meth:`FourBar.coefficients`, stacked as columns (circuits, 1)."""
        return Closure(*(c[:, None] for c in _coefficient_arrays([c.linkage for c in self.circuits])))

    @cached_property
    def _b_m(self) -> np.ndarray:
        """The output's moving pivot (moving frame) of each circuit's linkage, NaN for an RP output: (circuits, 1)."""
        return np.array([np.nan if c.linkage.output.moving_pivot is None else c.linkage.output.moving_pivot
                         for c in self.circuits], dtype=complex)[:, None]

    @cached_property
    def _full_of(self) -> np.ndarray:
        """For each full-turn circuit, its linkage's row in :attr:`_full_k`."""
        first: dict[int, int] = {}  # the full-turn circuits' linkages, each once, by their first circuit
        firsts, of = [], []
        for r in np.flatnonzero(self._full[:, 0]).tolist():
            key = id(self.circuits[r].linkage)
            if key not in first:
                first[key] = len(firsts)
                firsts.append(r)
            of.append(first[key])
        self._full_k = _take(self._k, firsts)  # a linkage's two circuits share its closure
        return np.array(of, dtype=int)

    def __len__(self) -> int:
        return len(self.circuits)

    def parameters(self, s):
        """Input angle φ and assembly sign at loop parameters s, as :meth:`Circuit.parameters` of each.

        Parameters
        ----------
        s : array (circuits, k) or (r, circuits, k)

        Returns
        -------
        phi, sign : arrays shaped like s

        Examples
        --------
        >>> from linkage_lab.mechanisms import example1_mechanism
        >>> batch = CircuitBatch(example1_mechanism().circuits())  # its two circuits, one each assembly
        >>> phi, sign = batch.parameters(np.array([[0.125], [0.125]]))
        >>> phi.round(6).tolist(), sign.tolist()
        ([[0.785398], [0.785398]], [[1.0], [-1.0]])
        """
        s = frac(s)
        if len(self._arc_rows) == len(self.circuits) and len(self.circuits):  # all rocking: no gathering
            u = np.where(s < 0.5, 2 * s, 2 - 2 * s)
            return self._a + (self._b - self._a) * (1 - np.cos(np.pi * u)) / 2, np.where(s < 0.5, 1.0, -1.0)
        phi = TWO_PI * s
        sign = np.broadcast_to(self._sign, s.shape).copy()
        if len(self._arc_rows):  # the rocking circuits' arcs, as in Circuit.parameters
            sa = s[..., self._arc, :]
            u = np.where(sa < 0.5, 2 * sa, 2 - 2 * sa)
            phi[..., self._arc, :] = self._a_arc + (self._b_arc - self._a_arc) * (1 - np.cos(np.pi * u)) / 2
            sign[..., self._arc, :] = np.where(sa < 0.5, 1.0, -1.0)
        return phi, sign

    def at(self, s):
        """Coupler points and angles at loop parameters s, as :meth:`Circuit.at` of each.

        Parameters
        ----------
        s : array (circuits, k) or (r, circuits, k)

        Returns
        -------
        point : complex array, zeta : array
            Shaped like s.

        Examples
        --------
        >>> from linkage_lab.mechanisms import example1_mechanism
        >>> batch = CircuitBatch(example1_mechanism().circuits())  # its two circuits, one each assembly
        >>> point, zeta = batch.at(np.array([[0.125], [0.125]]))  # φ = π/4 on either assembly
        >>> np.round(point, 9).tolist(), np.round(zeta, 9).tolist()
        ([[(-5.6+0.8j)], [(1-1j)]], [[3.785093762], [0.0]])
        """
        s = np.asarray(s, dtype=float)
        phi, sign = self.parameters(s)
        return _pose(self._k, phi, sign)

    def moving_pivots(self, s):
        """Moving pivots of the input and output dyads (fixed frame) at loop parameters s (circuits, k).

        In the arithmetic of :meth:`FourBar.pivots` (:func:`~linkage_lab.closure.closure`), so
        the same as it to the last bit; the output's is NaN for an RP output (it has none).

        Parameters
        ----------
        s : array (circuits, k)

        Returns
        -------
        input, output : complex arrays (circuits, k)

        Examples
        --------
        >>> from linkage_lab.mechanisms import example1_mechanism
        >>> batch = CircuitBatch(example1_mechanism().circuits())  # its two circuits, one each assembly
        >>> a, b = batch.moving_pivots(np.array([[0.125], [0.125]]))  # the second: Table 2's (-2, 1), (-1, 4)
        >>> np.round(a, 9).tolist(), np.round(b, 9).tolist()
        ([[(-2+1j)], [(-2+1j)]], [[(-1-2j)], [(-1+4j)]])
        """
        phi, sign = self.parameters(s)
        return self._pivots(np.exp(1j * phi), sign)

    def _pivots(self, u, sign):
        """:meth:`moving_pivots` at u = exp(jφ) and assembly signs, φ and signs from :meth:`parameters`."""
        k, b_m = self._k, self._b_m
        A = k.A0 + k.l * u
        rot = np.exp(1j * coupler_angle(*closure(k, A), sign))
        point = A - k.a_m * rot
        return point + rot * k.a_m, point + rot * b_m

    def _sample_points(self, count: int):
        """Coupler points (x, y), each (circuits, count), at s = i / count.

        The grid's trigonometry is shared: cos φ and sin φ of a full-turn circuit
        come from one table, and only the rocking arcs take their own; the closure
        is affine in them (:func:`~linkage_lab._kernels.grid.closure_matrix`), one matrix product a stack.
        """
        grid = _sample_grid(count)
        C = len(self.circuits)
        X, Y = np.empty((C, count)), np.empty((C, count))
        full = self._full[:, 0]
        if full.any():  # each full-turn linkage once, then its circuits by sign
            u, rows = self._full_of, np.flatnonzero(full)
            M = closure_matrix(_take(self._full_k, (slice(None), 0)))
            xb, xd, yb, yd = coupler_halves(self._full_k.a_m, *(M @ grid["basis"]).transpose(1, 0, 2))
            plus = self._sign[rows, 0] > 0  # x = xb + sign xd: each sign's sum once a linkage
            for sign, pick in ((1, plus), (-1, ~plus)):
                if pick.any():
                    X[rows[pick]] = (xb + xd if sign > 0 else xb - xd)[u[pick]]
                    Y[rows[pick]] = (yb + yd if sign > 0 else yb - yd)[u[pick]]
        arc = self._arc
        if len(self._arc_rows):  # out on sign +1 for i < m, back on sign -1 at the angle of sample count - i
            phi = self._a_arc + (self._b_arc - self._a_arc) * grid["w"]
            M = closure_matrix(_take(self._k, (arc, 0)))
            basis = np.stack([np.ones_like(phi), np.cos(phi), np.sin(phi)], axis=1)
            xb, xd, yb, yd = coupler_halves(self._k.a_m[arc], *(M @ basis).transpose(1, 0, 2))
            m = (count + 1) // 2
            back = slice(count - m, 0, -1)
            X[arc, :m], Y[arc, :m] = xb[:, :m] + xd[:, :m], yb[:, :m] + yd[:, :m]
            X[arc, m:], Y[arc, m:] = xb[:, back] - xd[:, back], yb[:, back] - yd[:, back]
        return X, Y

    def nearest(self, z, count: int = 720, newton_steps: int = 6) -> np.ndarray:
        """Loop parameters (circuits, points) of the coupler point nearest to each of ``z``.

        The same search as :meth:`Circuit.nearest`, on all circuits at once; ``z``
        is one set of points (N,) for every circuit, or one per circuit (circuits, N).
        Newton's method refines the nearest of ``count`` samples; where the curve
        passes a point twice and its samples are sparse on the nearer pass, the
        nearest sample can lie on the farther one, so the best sample of any other
        stretch of the curve that could come nearer (:func:`other_passes`) is refined
        too and the nearer of the two kept.
        
        Parameters
        ----------
        z : array of complex (N,) or (circuits, N)
        count : int
            Samples of each circuit.
        newton_steps : int

        Returns
        -------
        ndarray (circuits, N)
            Loop parameters in [0, 1).

        Examples
        --------
        >>> from linkage_lab.mechanisms import example1_mechanism
        >>> batch = CircuitBatch(example1_mechanism().circuits())  # its two circuits, one each assembly
        >>> batch.nearest([1 - 1j]).round(9).tolist()  # on the second circuit exactly, at φ = π/4
        [[0.962397214], [0.125]]
        """
        z = np.atleast_1d(np.asarray(z, dtype=complex))
        C = len(self.circuits)
        if C == 0:
            return np.zeros((0, z.shape[-1]))
        z = np.broadcast_to(z, (C, z.shape[-1]))  # one set of points for all, or one per circuit
        s = np.arange(count) / count
        X, Y = self._sample_points(count)
        index, blocks = nearest_samples(X, Y, z, bounds=True)
        si, reach = self._newton(s[index], z, count, newton_steps)
        other = other_passes(X, Y, z, index, reach, blocks)
        rows = np.flatnonzero((other >= 0).any(axis=1))
        if len(rows):
            sub = CircuitBatch([self.circuits[r] for r in rows])
            so, _ = sub._newton(s[np.maximum(other[rows], 0)], z[rows], count, newton_steps)
            d_own = np.abs(sub.at(si[rows])[0] - z[rows])
            d_other = np.abs(sub.at(so)[0] - z[rows])
            # the other pass only where it is nearer by more than rounding (the same minimum keeps its bits)
            better = (other[rows] >= 0) & (d_other < d_own - 1e-12 * (1 + np.abs(z[rows])))
            si[rows] = np.where(better, so, si[rows])
        return si

    def _newton(self, si: np.ndarray, z: np.ndarray, count: int, steps: int):
        """Newton's method on |P(s) - z|² from the samples si (circuits, points), within a sample each way.

        Returns the loop parameters and the distances at the last iterate but one
        (the found distance to within the last, converged step; it costs no evaluation
        and serves as the threshold of :func:`other_passes`).
        """
        h = 0.05 / count
        lo, hi = si - 1.0 / count, si + 1.0 / count
        zx, zy = z.real, z.imag
        if steps < 1:
            return frac(si), np.abs(self.at(si)[0] - z)
        for _ in range(steps):
            phi, sign = self.parameters(np.stack([si, si + h, si - h]))
            (x0, xp, xm), (y0, yp, ym) = _points(self._k, np.cos(phi), np.sin(phi), sign)
            d1x, d1y = (xp - xm) / (2 * h), (yp - ym) / (2 * h)
            d2x, d2y = (xp - 2 * x0 + xm) / h**2, (yp - 2 * y0 + ym) / h**2
            rx, ry = x0 - zx, y0 - zy
            g = rx * d1x + ry * d1y
            H = d1x * d1x + d1y * d1y + (rx * d2x + ry * d2y)
            step = np.where(H > 0, -g / np.where(H > 0, H, 1), 0.0)
            new = np.clip(si + step, lo, hi)
            moved = np.abs(new - si).max()
            si = new
            if moved <= 1e-7:  # quadratic convergence: the next step would move s by ~1e-12
                break
        return frac(si), np.hypot(rx, ry)
