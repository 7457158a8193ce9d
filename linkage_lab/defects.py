"""Circuit, branch and order defects of a synthesized four-bar, and its transmission angle.

A linkage that meets every position can still be useless (Balli and Chand's classification of defects):

* **circuit defect** -- some positions are met on one circuit and others on another: no continuous motion
  reaches all of them without taking the linkage apart;
* **branch defect** -- the motion from one position to the next passes a dead centre of the driving link (for a
  rocking input, an end of its arc, where the coupler and output links are collinear): driven there, the linkage
  stalls or flips to the other assembly branch. A linkage whose input passes a dead centre may still be driven
  by its output link (an RR output whose angle runs one way over the whole motion); only when neither link can
  drive it is it a branch defect;
* **order defect** -- along the circuit the positions are not met in their input order. Two consecutive
  positions closer than ``ORDER_SPACING`` of the data's median step (a near-coincident pair, as a digitizer
  makes them) may be met the other way round: their order is within the data's own resolution, so a step back
  between them is no order defect (the motion runs the short way back there).

The motion between positions is the circuit's loop parameter s (see :class:`linkage_lab.fourbar.Circuit`) run
from the first position to the last in the direction that meets the positions in order (or, for a linkage with
an order defect, from each position to the next by the shorter way). The transmission angle μ is the angle
between the coupler link (input moving pivot to output moving pivot) and the output link (output fixed pivot to
its moving pivot); with a slider (PR) output it is measured from the normal of the slider's line. Its range is
taken over the motion from the first position to the last.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .fourbar import TWO_PI, Circuit, CircuitBatch, FourBar, frac
from .metrics import CircuitErrors, frozen_record

__all__ = ["ORDER_TOL", "ORDER_SPACING", "Defects", "loop_order", "near_pairs", "transmission_angles", "linkage_defects",
           "linkage_defects_many"]

ORDER_TOL = 1e-9  # loop-parameter slack when deciding order and dead-centre crossings
#: Two consecutive positions closer than this fraction of the median step between consecutive positions
#: are a near-coincident pair whose order does not count. A curve is read from its points at their typical
#: spacing; a point nearer its neighbour than half a typical step is that part of the curve entered twice
#: (a digitizer's double click), not a new sample, and which of the two comes first is within the noise.
ORDER_SPACING = 0.5


@dataclass(frozen=True)
class Defects:
    """Defects of one linkage on one circuit.

    Attributes
    ----------
    circuit : int
        The circuit the linkage is scored on.
    position_circuits : tuple of int
        For each position, the circuit nearest to it (path error relative to the positions' size plus angle
        error at poses).
    one_circuit : bool
        Every position is nearest to ``circuit`` (no circuit defect).
    branch_defect : bool
        The motion between consecutive positions passes a dead centre of every link that could drive it.
    driver : str or None
        "input", or "output" where only the output link drives the motion without a dead centre; None with a
        branch defect.
    in_order : bool
        The positions are met in input order along the circuit (no order defect).
    direction : int
        +1 or -1: the sense of the loop parameter that meets them in order (0 if none).
    travel : float
        Fraction of the circuit run from the first position to the last.
    transmission_angle : tuple of float or None
        (min, max) of μ in radians over that motion; None where it is not defined (RP output).
    reversed_pairs : tuple of int
        The steps k (positions k and k + 1, from 0) of near-coincident pairs met the other way round
        (``ORDER_SPACING``): no order defect, but a fit that does not resolve the data at its finest spacing.

    Examples
    --------
    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> from linkage_lab.metrics import circuit_errors
    >>> fb = example1_mechanism()
    >>> c = fb.circuits()
    >>> point, zeta = c[0].at(np.array([0.1, 0.3, 0.5]))
    >>> d = linkage_defects(fb, 0, [circuit_errors(k, point, zeta) for k in c], 1.0)
    >>> d.defect_free, d.one_circuit, d.branch_defect, d.in_order
    (True, True, False, True)
    """

    circuit: int
    position_circuits: tuple[int, ...]
    one_circuit: bool
    branch_defect: bool
    in_order: bool
    direction: int
    travel: float
    transmission_angle: tuple[float, float] | None
    driver: str | None = "input"
    reversed_pairs: tuple[int, ...] = ()

    @property
    def defect_free(self) -> bool:
        """No circuit, branch or order defect."""
        return self.one_circuit and not self.branch_defect and self.in_order

    @property
    def worst_transmission_deviation(self) -> float | None:
        """Largest |μ - π/2| over the motion (0 is ideal)."""
        if self.transmission_angle is None:
            return None
        return float(max(abs(a - np.pi / 2) for a in self.transmission_angle))

    def to_dict(self) -> dict:
        """Every attribute and ``defect_free`` as JSON values (a linkage's ``"defects"`` in the result JSON).

        Returns
        -------
        dict
            Tuples as lists; ``transmission_angle`` as [min, max] (radians) or None.

        Examples
        --------
        >>> Defects(0, (0, 0), True, False, True, 1, 0.5, (0.9, 2.1), reversed_pairs=(1,)).to_dict()["reversed_pairs"]
        [1]
        """
        mu = self.transmission_angle
        return {"circuit": self.circuit, "position_circuits": list(self.position_circuits),
                "one_circuit": self.one_circuit, "branch_defect": self.branch_defect,
                "in_order": self.in_order, "defect_free": self.defect_free, "driver": self.driver,
                "direction": self.direction, "travel": self.travel, "reversed_pairs": list(self.reversed_pairs),
                "transmission_angle": None if mu is None else [float(mu[0]), float(mu[1])]}


def loop_order(s, near=None) -> tuple[bool, int, float]:
    """Whether loop parameters ``s`` (in [0, 1)) run monotonically once around, and which way.

    Parameters
    ----------
    s : array (N,)
        Loop parameters of the positions, in path order.
    near : array of bool (N - 1,), optional
        Steps between a near-coincident pair (:func:`near_pairs`): one run back the short way is no step back.

    Returns
    -------
    in_order : bool
    direction : int
        1 forward, -1 backward, 0 out of order.
    travel : float
        The fraction of the loop run from the first parameter to the last in that direction.

    Examples
    --------
    >>> loop_order([0.9, 0.95, 0.1, 0.3])      # forward, through s = 0
    (True, 1, 0.4)
    >>> loop_order([0.5, 0.4, 0.2])[:2]         # backward
    (True, -1)
    >>> loop_order([0.1, 0.3, 0.2, 0.6])[:2]    # out of order
    (False, 0)
    >>> loop_order([0.1, 0.3, 0.29, 0.6], near=[False, True, False])   # a near pair met the other way round
    (True, 1, 0.5)
    """
    s = np.atleast_1d(np.asarray(s, dtype=float))[None, :]
    in_order, direction, travel = _loop_orders(s, None if near is None else np.asarray(near, dtype=bool)[None, :])
    return bool(in_order[0]), int(direction[0]), travel[0]


def near_pairs(points, path_errors) -> np.ndarray:
    """Which consecutive positions are a near-coincident pair: closer than ``ORDER_SPACING`` of the median step.

    The positions are not at hand where defects are judged, only the coupler points that meet them and their
    distances from them (:class:`linkage_lab.metrics.CircuitErrors`): two positions are at most as far apart
    as their coupler points plus both path errors, so a pair is near when that bound is below the tolerance
    (the median step is the coupler points'; for a linkage that meets the positions, theirs).

    Parameters
    ----------
    points : array (..., N) complex
        The coupler points nearest to the positions.
    path_errors : array (..., N)
        Their distances from the positions.

    Returns
    -------
    ndarray of bool (..., N - 1)

    Examples
    --------
    >>> near_pairs(np.array([0, 1, 2, 2.1, 3, 4]), np.zeros(6)).tolist()
    [False, False, True, False, False]
    >>> near_pairs(np.array([0, 1, 2, 2.1, 3, 4]), np.array([0, 0, 0, 0.45, 0, 0])).tolist()  # may be far apart
    [False, False, False, False, False]
    """
    points, path_errors = np.asarray(points), np.asarray(path_errors, dtype=float)
    gap = np.abs(np.diff(points, axis=-1))
    if gap.shape[-1] == 0:
        return np.zeros(gap.shape, dtype=bool)
    bound = gap + path_errors[..., 1:] + path_errors[..., :-1]
    return bound < ORDER_SPACING * np.median(gap, axis=-1, keepdims=True)


def _loop_orders(s: np.ndarray, near: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, list[float]]:
    """:func:`loop_order` of each row of ``s`` (linkages, positions): two arrays and a list; ``near``
    (linkages, positions - 1) or None."""
    s = frac(s)
    if s.shape[1] < 2:
        return np.ones(len(s), dtype=bool), np.ones(len(s), dtype=int), [0.0] * len(s)
    ds = np.diff(s, axis=1)
    ahead, back = frac(ds), frac(-ds)
    skip = _skipped(ahead, back, near)
    sums = [np.where(k, 0.0, w).sum(axis=1) for k, w in zip(skip, (ahead, back))]
    ok = [t < 1 - ORDER_TOL for t in sums]
    direction = np.where(ok[0], 1, np.where(ok[1], -1, 0))
    shorter = np.minimum(ahead, back).sum(axis=1)
    travel = [round(t, 12) if d else u for t, d, u in
              zip(np.where(ok[0], *sums).tolist(), direction.tolist(), shorter.tolist())]
    return ok[0] | ok[1], direction, travel


def _skipped(ahead: np.ndarray, back: np.ndarray, near: np.ndarray | None) -> list[np.ndarray]:
    """The steps that are no step back, run forward (``ahead``) and backward (``back``): a repeated position,
    and a near pair met the other way round by a step back along the loop no longer than the longest step
    between other consecutive positions (the near pair may sit where the coupler point moves slowly, as at the
    tip of a loop, and be far apart along the loop; a longer step back is a jump across the curve)."""
    skip = [w > 1 - ORDER_TOL for w in (ahead, back)]
    if near is not None:
        short = np.max(np.where(near, 0.0, np.minimum(ahead, back)), axis=1, keepdims=True)
        skip = [k | (near & (w > 0.5) & (1 - w <= short)) for k, w in zip(skip, (ahead, back))]
    return skip


def _motion(s: np.ndarray, in_order: np.ndarray, direction: np.ndarray, per_step: int | None = None,
            near: np.ndarray | None = None) -> np.ndarray:
    """Loop parameters of the motion from each position to the next: (linkages, steps, samples).

    24 samples a step, fewer (at least 2) when there are so many positions that the
    motion would need more than about 4000 samples: the steps are short then.
    Out of order, and between a near pair met the other way round (``near``), a step runs the shorter way.
    """
    a, delta, t = _motion_steps(s, in_order, direction, per_step, near)
    return a[..., None] + delta[..., None] * t


def _motion_steps(s: np.ndarray, in_order: np.ndarray, direction: np.ndarray, per_step: int | None = None,
                  near: np.ndarray | None = None):
    """The motion of :func:`_motion` as a + delta t: a and delta (linkages, steps), t (samples,)."""
    s = frac(s)
    if per_step is None:
        per_step = int(np.clip(4000 // max(s.shape[1] - 1, 1), 2, 24))
    a, b = s[:, :-1], s[:, 1:]
    along = in_order[:, None]
    if near is not None:  # a near pair met the other way round: the short way back
        skip = _skipped(frac(b - a), frac(a - b), near)
        along = along & ~np.where(direction[:, None] > 0, skip[0], skip[1])
    d = np.where(along, direction[:, None].astype(float), np.where(frac(b - a) <= frac(a - b), 1.0, -1.0))
    length = frac(d * (b - a))
    return a, d * length, np.linspace(0.0, 1.0, per_step)


def _turn_phasors(a: np.ndarray, delta: np.ndarray, n: int) -> np.ndarray:
    """exp(jφ) at φ = 2π (a + delta k / (n - 1)), k = 0 .. n - 1: (linkages, steps, n).

    A full-turn input's angles along one step are evenly spaced, so exp(jφ) is the
    step's first phasor times powers of one rotation r: r^k = (r^q)^i r^m with
    k = q i + m, a few products instead of n sines and cosines (within ~1e-15 of them).

    Examples
    --------
    >>> a, delta = np.array([[0.1, 0.7]]), np.array([[0.3, -0.2]])
    >>> s = a[..., None] + delta[..., None] * np.linspace(0, 1, 24)
    >>> bool(np.abs(_turn_phasors(a, delta, 24) - np.exp(2j * np.pi * s)).max() < 1e-14)
    True
    """
    base = np.exp(1j * TWO_PI * a)
    if n == 1:
        return base[..., None]
    r = np.exp((1j * TWO_PI / (n - 1)) * delta)
    q = int(np.ceil(np.sqrt(n)))
    low = np.empty(a.shape + (q,), dtype=complex)  # r^m
    low[..., 0] = 1.0
    for m in range(1, q):
        low[..., m] = low[..., m - 1] * r
    high = np.empty(a.shape + (-(-n // q),), dtype=complex)  # base (r^q)^i
    high[..., 0] = base
    rq = low[..., q - 1] * r
    for i in range(1, high.shape[-1]):
        high[..., i] = high[..., i - 1] * rq
    return (high[..., :, None] * low[..., None, :]).reshape(a.shape + (-1,))[..., :n]


def _crosses_dead_centre(rocking: np.ndarray, steps: np.ndarray) -> np.ndarray:
    """Whether a rocking input's motion passes an end of its arc (s = 0 or 1/2) strictly inside a step."""
    lo = np.minimum(steps[..., 0], steps[..., -1])[..., None]
    hi = np.maximum(steps[..., 0], steps[..., -1])[..., None]
    ends = np.array([0.0, 0.5, 1.0, 1.5, -0.5, -1.0])
    return rocking & np.any((lo + ORDER_TOL < ends) & (ends < hi - ORDER_TOL), axis=(1, 2))


def _unwrap(p: np.ndarray) -> np.ndarray:
    """``np.unwrap(p, axis=1)`` to the last bit, with the modulo taken only at jumps of π or more."""
    dd = np.diff(p, axis=1)
    jump = ~(np.abs(dd) < np.pi)  # (NaN counts as a jump, as in np.unwrap)
    if not jump.any():
        return p
    d = dd[jump]
    mod = np.mod(d + np.pi, 2 * np.pi) - np.pi
    mod[(mod == -np.pi) & (d > 0)] = np.pi
    correct = np.zeros_like(dd)
    correct[jump] = mod - d
    up = p.copy()
    up[:, 1:] = p[:, 1:] + correct.cumsum(axis=1)
    return up


def _output_drives(B: np.ndarray, B0: np.ndarray) -> np.ndarray:
    """Whether each RR output's angle (moving pivots B, one row a linkage) runs one way over the motion."""
    turn = np.diff(_unwrap(np.angle(B - B0[:, None])), axis=1)
    tol = 1e-12
    return ((np.all(turn >= -tol, axis=1) | np.all(turn <= tol, axis=1))
            & (np.abs(np.sum(turn, axis=1)) < 2 * np.pi))


def transmission_angles(fourbar: FourBar, circuit: Circuit, s, driver: str = "input") -> np.ndarray | None:
    """Transmission angle μ in [0, π] at loop parameters ``s`` (None for an RP output).

    Driven by the output link (``driver="output"``, RR only), μ is the angle between the coupler and the input link.

    Parameters
    ----------
    fourbar : FourBar
    circuit : Circuit
        One of ``fourbar.circuits()``.
    s : array
        Loop parameters in [0, 1).
    driver : str
        "input" or "output": the link that drives.

    Returns
    -------
    ndarray or None

    Examples
    --------
    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> fb = example1_mechanism()
    >>> mu = transmission_angles(fb, fb.circuits()[0], np.linspace(0, 1, 360, endpoint=False))
    >>> bool(0 < mu.min() < mu.max() < np.pi)
    True
    """
    if fourbar.output.type == "RP":
        return None
    s = np.asarray(s, dtype=float)
    A, B = CircuitBatch([circuit]).moving_pivots(s.reshape(1, -1))
    return np.arccos(_transmission_cos([fourbar], A, B, np.array([driver == "output"]))[0].reshape(s.shape))


def _transmission_cos(fourbars, A: np.ndarray, B: np.ndarray, by_output: np.ndarray) -> np.ndarray:
    """cos μ (clipped to [-1, 1]) of each linkage (rows) from its moving pivots A, B; roles swapped
    where ``by_output`` (RR only). Rows of RP outputs are meaningless: μ is not defined there.
    """
    out = [fb.output for fb in fourbars]
    kind = np.array([o.type for o in out])
    A0 = np.array([fb.input.fixed_pivot for fb in fourbars], dtype=complex)[:, None]
    B0 = np.array([0j if o.fixed_pivot is None else o.fixed_pivot for o in out], dtype=complex)[:, None]
    normal = np.array([complex(*o.line[:2]) if o.type == "PR" else 0j for o in out], dtype=complex)[:, None]
    coupler, link = B - A, B - B0
    swap = np.flatnonzero(by_output & (kind == "RR"))
    if len(swap):
        coupler[swap], link[swap] = A[swap] - B[swap], A[swap] - A0[swap]
    slider = np.flatnonzero(kind == "PR")
    if len(slider):  # PR: measured from the normal of the slider's line
        link[slider] = normal[slider]
    cos = np.real(coupler * np.conj(link)) / np.maximum(np.abs(coupler) * np.abs(link), 1e-300)
    return np.clip(cos, -1.0, 1.0)


def _transmission_constants(fb: FourBar) -> tuple:
    """(x0, y0, l, type, K, scale, floor) of :func:`_transmission_extremes` for one linkage (cached).

    RR: with A - B0 = (x0 + l cos φ) + j (y0 + l sin φ), the triangle A B B0 has sides
    c = |b_m - a_m| (coupler), l_B (output) and |A - B0|, so (law of cosines)
    cos μ = (c² + l_B² - |A - B0|²) / (2 c l_B) = scale (t - K) with t = |A - B0|²,
    K = c² + l_B², scale = -1 / (2 c l_B). PR: B - A = exp(jζ)(b_m - a_m) and B lies
    on L1 x + L2 y + L3 = 0, so (B - A)·(L1, L2) = -(L1 Re A + L2 Im A + L3) and
    cos μ = scale (t - K) with t = L1 Re A + L2 Im A, K = -L3, scale = -1 / (c |(L1, L2)|).
    ``floor`` bounds the rounding of cos μ computed from the pivots (:func:`_transmission_cos`).
    """
    if "transmission" not in fb._cache:
        out, A0, l = fb.output, fb.input.fixed_pivot, fb.input.length
        c = abs(out.moving_pivot - fb.input.moving_pivot) if out.moving_pivot is not None else 0.0
        # the rounding of cos μ computed from the pivots: their coordinates' size over the shorter link
        size = abs(A0) + l + abs(fb.input.moving_pivot) + abs(out.moving_pivot or 0) + abs(out.fixed_pivot or 0)
        if out.type == "RR":
            d = A0 - out.fixed_pivot
            K, den, short = c * c + out.length**2, 2 * c * out.length, min(c, out.length)
        elif out.type == "PR":
            d, K, den, short = A0, -out.line[2], c * abs(complex(*out.line[:2])), c
        else:
            d, K, den, short = A0, 0.0, 0.0, 0.0
        floor = 1e-14 * size / short if short > 0 else np.inf
        fb._cache["transmission"] = (d.real, d.imag, l, out.type, K, -1.0 / den if den > 0 else 0.0, floor)
    return fb._cache["transmission"]


def _transmission_extremes(fourbars, cos_phi: np.ndarray, sin_phi: np.ndarray):
    """Largest and smallest cos μ (clipped to [-1, 1]) of each linkage (rows) over its motion,
    and a bound on their rounding error (here and in :func:`_transmission_cos`).

    cos μ depends on the input angle φ alone (:func:`_transmission_constants`), so
    the motion needs cos φ and sin φ only: no coupler angle, no pivots. cos μ is
    scale (t - K), t = |A - B0|² (RR) or L1 Re A + L2 Im A (PR), so its extremes
    are those of t. Rows of RP outputs are meaningless: μ is not defined there.
    """
    constants = [_transmission_constants(fb) for fb in fourbars]
    x0, y0, l, K, scale, floor = np.array([c[:3] + c[4:] for c in constants]).T
    kind = np.array([c[3] for c in constants])
    x = cos_phi * l[:, None]
    x += x0[:, None]
    y = sin_phi * l[:, None]
    y += y0[:, None]
    rr = kind == "RR"
    if rr.all():
        x *= x
        y *= y
        t = np.add(x, y, out=x)
    else:
        L = np.array([fb.output.line[:2] if fb.output.type == "PR" else (0.0, 0.0) for fb in fourbars])
        t = np.where(rr[:, None], x * x + y * y, L[:, :1] * x + L[:, 1:] * y)
    # scale < 0 (or 0 for a degenerate linkage: μ = π/2): the largest cos μ is at the smallest t
    t_min, t_max = t.min(axis=1), t.max(axis=1)
    hi, lo = np.clip(scale * (t_min - K), -1.0, 1.0), np.clip(scale * (t_max - K), -1.0, 1.0)
    # cos φ, sin φ within a few 1e-16 (:func:`_turn_phasors`), t and K in units of their size
    size = np.abs(K) + np.maximum(np.abs(t_min), np.abs(t_max)) + l * (np.abs(x0) + np.abs(y0) + l)
    return hi, lo, 3e-14 * size * np.abs(scale) + floor


def linkage_defects(fourbar: FourBar, circuit_index: int, circuit_errors: list[CircuitErrors],
                    size: float) -> Defects:
    """Defects of ``fourbar`` scored on circuit ``circuit_index``.

    Parameters
    ----------
    fourbar : FourBar
    circuit_index : int
        Index into ``fourbar.circuits()``.
    circuit_errors : list of CircuitErrors
        The errors of the positions on every circuit of the linkage, in circuit order.
    size : float
        The positions' size (RMS radius), to weigh path against angle errors.

    Returns
    -------
    Defects

    Examples
    --------
    Positions taken in order from Example 1's mechanism have no defect:

    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> from linkage_lab.metrics import circuit_errors
    >>> fb = example1_mechanism()
    >>> c = fb.circuits()
    >>> point, zeta = c[0].at(np.array([0.1, 0.3, 0.5, 0.7]))
    >>> errs = [circuit_errors(k, point, zeta) for k in c]
    >>> d = linkage_defects(fb, 0, errs, 1.0)
    >>> d.defect_free, d.position_circuits, round(d.travel, 6)
    (True, (0, 0, 0, 0), 0.6)
    >>> linkage_defects(fb, 0, [circuit_errors(c[0], point[[0, 2, 1, 3]], zeta[[0, 2, 1, 3]]), errs[1]], 1.0).in_order
    False
    """
    return linkage_defects_many([(fourbar, circuit_index, circuit_errors)], size)[0]


def linkage_defects_many(linkages, size) -> list[Defects]:
    """:func:`linkage_defects` of many linkages at once, in stacked arrays.

    Parameters
    ----------
    linkages : sequence of (FourBar, int, list of CircuitErrors)
        Each linkage's four-bar, the index of the circuit it is scored on, and the
        errors on every one of its circuits (the arguments of :func:`linkage_defects`).
    size : float or sequence of float
        The positions' size (RMS radius); one per linkage where they belong to
        different problems (as in :meth:`linkage_lab.batch.BatchResult.evaluate`).

    Returns
    -------
    list of Defects
        One per linkage, in order.

    Examples
    --------
    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> from linkage_lab.metrics import circuit_errors_many
    >>> fb = example1_mechanism()
    >>> point, zeta = fb.circuits()[0].at(np.array([0.1, 0.3, 0.5, 0.7]))
    >>> errs = circuit_errors_many(fb.circuits(), point, zeta)
    >>> [d.position_circuits for d in linkage_defects_many([(fb, 0, errs), (fb, 1, errs)], 1.0)]
    [(0, 0, 0, 0), (0, 0, 0, 0)]
    """
    linkages = list(linkages)
    sizes = np.broadcast_to(np.asarray(size, dtype=float), (len(linkages),))
    rows: dict[int, list[int]] = {}  # linkages by number of positions: each group is one stack
    for i, (_, ci, errs) in enumerate(linkages):
        rows.setdefault(len(errs[ci].parameters), []).append(i)
    out: list[Defects] = [None] * len(linkages)  # type: ignore[list-item]
    for group in rows.values():
        for i, d in zip(group, _stacked_defects([linkages[i] for i in group], sizes[group])):
            out[i] = d
    return out


def _stacked_defects(linkages: list, sizes: np.ndarray) -> list[Defects]:
    """:func:`linkage_defects_many` of linkages with the same number of positions (``sizes``: one each)."""
    fourbars = [fb for fb, _, _ in linkages]
    index = np.array([ci for _, ci, _ in linkages])
    # the cost of each position on each circuit, one row per distinct CircuitErrors (+ a row of inf)
    rows: dict[int, int] = {}
    errors: list[CircuitErrors] = []
    error_sizes: list[float] = []
    table = []
    for (_, _, errs), size in zip(linkages, sizes):
        table.append([rows.setdefault(id(e), len(rows)) for e in errs])
        if len(rows) > len(errors):
            new = [e for e in errs if rows[id(e)] >= len(errors)]
            errors += new
            error_sizes += [size] * len(new)
    N = len(errors[0].parameters)
    cost = np.vstack([np.array([e.path_errors for e in errors]).reshape(-1, N) / np.array(error_sizes)[:, None]
                      + np.nan_to_num(np.abs(np.array([e.angle_errors for e in errors]).reshape(-1, N))),
                      np.full((1, N), np.inf)])
    width = max(len(t) for t in table)
    table = np.array([t + [-1] * (width - len(t)) for t in table])
    costs = cost[table]  # (linkages, circuits, positions)
    own = costs[np.arange(len(linkages)), index]
    # a position as near to this circuit as to any other (to rounding) counts as on it
    on = own <= costs.min(axis=1) * (1 + 1e-9) + 1e-12
    position_circuits = np.where(on, index[:, None], np.argmin(costs, axis=1))
    s = np.array([errs[ci].parameters for _, ci, errs in linkages]).reshape(-1, N)
    near = near_pairs(np.array([errs[ci].points for _, ci, errs in linkages]).reshape(-1, N),
                      np.array([errs[ci].path_errors for _, ci, errs in linkages]).reshape(-1, N))
    in_order, direction, travel = _loop_orders(s, near)
    a, delta, along = _motion_steps(s, in_order, direction, near=near)
    ds = np.diff(frac(s), axis=1)
    forward = direction[:, None] > 0
    skipped, repeated = (np.where(forward, *_skipped(frac(ds), frac(-ds), k)) for k in (near, None))
    reversed_pairs = in_order[:, None] & skipped & ~repeated  # near pairs met the other way round
    steps = a[..., None] + delta[..., None] * along
    circuits = [fb.circuits()[ci] for fb, ci, _ in linkages]
    rocking = np.array([c.arc is not None for c in circuits])
    dead = _crosses_dead_centre(rocking, steps) if steps.size else np.zeros(len(linkages), dtype=bool)
    flat = steps.reshape(len(linkages), -1)
    kind = np.array([fb.output.type for fb in fourbars])
    mu, by_output = None, np.zeros(len(linkages), dtype=bool)
    if flat.shape[1]:
        # cos φ, sin φ of the motion: a full-turn input's from products of phasors, a rocking one's
        # (its angles run over its arc, not evenly) from its loop parameters
        X, Y = np.empty(flat.shape), np.empty(flat.shape)
        arc, full = np.flatnonzero(rocking), np.flatnonzero(~rocking)
        if len(full):
            u = _turn_phasors(a[full], delta[full], len(along)).reshape(len(full), -1)
            X[full], Y[full] = u.real, u.imag
        if len(arc):
            phi, arc_sign = CircuitBatch([circuits[i] for i in arc]).parameters(flat[arc])
            X[arc], Y[arc] = np.cos(phi), np.sin(phi)
        hi, lo, error = _transmission_extremes(fourbars, X, Y)
        # From the pivots, as before: where the output's angle matters (the input passes a dead
        # centre), and where arccos would magnify the rounding of cos μ past 1e-11 (μ near 0 or π).
        edge = np.maximum(hi, -lo)
        near = (edge > 1 - 1e-6) | (error > 1e-11 * np.sqrt(np.maximum(1 - edge * edge, 0.0)))
        exact = np.flatnonzero((kind != "RP") & ((dead & (kind == "RR")) | near))
        if len(exact):
            # exp(jφ) and signs of these rows as parameters() gives them: cos φ + j sin φ is
            # exp(jφ) to the last bit, so a rocking row's cos and sin above serve
            u, sign = np.empty(flat[exact].shape, dtype=complex), np.empty(flat[exact].shape)
            on_arc = rocking[exact]
            if on_arc.any():
                rows = exact[on_arc]
                u[on_arc] = X[rows] + 1j * Y[rows]
                sign[on_arc] = arc_sign[np.searchsorted(arc, rows)]
            if not on_arc.all():
                rows = exact[~on_arc]
                phi_f, sign[~on_arc] = CircuitBatch([circuits[i] for i in rows]).parameters(flat[rows])
                u[~on_arc] = np.exp(1j * phi_f)
            A, B = CircuitBatch([circuits[i] for i in exact])._pivots(u, sign)
            rr = np.flatnonzero(dead[exact] & (kind[exact] == "RR"))
            B0 = np.array([fourbars[exact[j]].output.fixed_pivot for j in rr], dtype=complex)
            by_output[exact[rr]] = _output_drives(B[rr], B0)
            cos = _transmission_cos([fourbars[i] for i in exact], A, B, by_output[exact])
            hi[exact], lo[exact] = cos.max(axis=1), cos.min(axis=1)
        # μ = arccos(cos) decreases: its range over the motion from the extremes of cos
        mu = np.arccos(np.stack([hi, lo], axis=1)).tolist()
    driver = np.where(dead, np.where(by_output, "output", ""), "input").tolist()
    travel = [float(t) for t in travel]
    out = []
    for i, (ci, pc, one, ordered, sense) in enumerate(zip(
            index.tolist(), position_circuits.tolist(), on.all(axis=1).tolist(), in_order.tolist(), direction.tolist())):
        drv = driver[i] or None
        mu_range = None if mu is None or kind[i] == "RP" else tuple(mu[i])
        out.append(frozen_record(Defects, circuit=ci, position_circuits=tuple(pc), one_circuit=one, branch_defect=drv is None,
                           in_order=ordered, direction=sense, travel=travel[i], transmission_angle=mu_range,
                           driver=drv, reversed_pairs=tuple(np.flatnonzero(reversed_pairs[i]).tolist())))
    return out
