"""The paper's error measures (Sec. 6).

* mean path error: mean over all m + n positions of the distance from the
  position to the coupler curve traced on one circuit;
* max angle error: max over the poses of the wrapped difference between the
  pose's angle and the coupler angle at the configuration on that circuit
  nearest to the pose.

A crank MIC (Eq. 15) prescribes the configuration at position 1: the input
link at its direction θ1 + φ0 there. A linkage that carries it is read at
position 1 where its circuit has the crank at that direction, not where the
circuit passes nearest; the other positions are read nearest, as above.
:func:`read_at_crank` does it to errors already measured (the readable form),
:func:`circuit_errors_many` with ``crank_direction`` in its stacked pass.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .fourbar import TWO_PI, Circuit, CircuitBatch, frac, trace_circuits

__all__ = ["wrap_angle", "frozen_record", "CircuitErrors", "circuit_errors", "circuit_errors_many", "read_at_crank",
           "score_circuits"]


def frozen_record(cls, **fields):
    """An instance of the frozen dataclass ``cls`` with every one of its ``fields`` given.

    What ``cls(**fields)`` makes, without its field-by-field ``object.__setattr__``:
    one synthesis makes a few hundred error, defect and linkage records. Fields
    that are not ``__init__`` parameters (``CircuitErrors``' means and maxima,
    computed once for a whole stack) are given the same way.

    Parameters
    ----------
    cls : type
        A frozen dataclass.
    **fields
        Every one of its fields.

    Returns
    -------
    cls instance

    Examples
    --------
    >>> from dataclasses import dataclass
    >>> @dataclass(frozen=True)
    ... class Pair:
    ...     a: int
    ...     b: int
    >>> frozen_record(Pair, a=1, b=2) == Pair(1, 2)
    True
    """
    obj = object.__new__(cls)
    obj.__dict__.update(fields)
    return obj


def wrap_angle(a):
    """Angle(s) wrapped to (-π, π].

    Parameters
    ----------
    a : float or array
        Radians.

    Returns
    -------
    float or ndarray

    Examples
    --------
    >>> round(float(wrap_angle(3 * np.pi / 2)), 6)
    -1.570796
    """
    return np.pi - np.mod(np.pi - np.asarray(a, dtype=float), 2 * np.pi)


@dataclass(frozen=True)
class CircuitErrors:
    """How well one circuit of a linkage meets the positions.

    Attributes
    ----------
    path_errors : ndarray
        Distance of each position to the coupler curve.
    angle_errors : ndarray
        Wrapped orientation difference at each pose (NaN at path points).
    parameters : ndarray
        Loop parameter of the configuration nearest to each position.
    points, angles : ndarray or None
        Coupler point and angle of those configurations.

    Examples
    --------
    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> c = example1_mechanism().circuits()[0]
    >>> point, zeta = c.at(np.array([0.1, 0.4]))
    >>> e = circuit_errors(c, point, zeta)
    >>> round(e.mean_path_error, 9), round(e.max_angle_error, 9), e.parameters.round(6).tolist()
    (0.0, 0.0, [0.1, 0.4])
    """

    path_errors: np.ndarray
    angle_errors: np.ndarray
    parameters: np.ndarray
    points: np.ndarray | None = field(default=None, repr=False, compare=False)
    angles: np.ndarray | None = field(default=None, repr=False, compare=False)

    @cached_property
    def mean_path_error(self) -> float:
        return float(np.mean(self.path_errors))

    @cached_property
    def max_angle_error(self) -> float | None:
        """Largest |angle error| over the poses; None when there are no poses."""
        a = self.angle_errors[~np.isnan(self.angle_errors)]
        return float(np.max(np.abs(a))) if a.size else None


def circuit_errors(circuit: Circuit, z, angles) -> CircuitErrors:
    """Errors of one circuit against positions ``z`` and pose ``angles`` (NaN for points).

    Parameters
    ----------
    circuit : Circuit
    z : array of complex (N,)
        The positions.
    angles : array (N,)
        Pose angles, NaN at path points.

    Returns
    -------
    CircuitErrors
        Distances from each position to the nearest coupler point, the angle
        errors there, their mean and maximum (Sec. 6).

    Examples
    --------
    A position the linkage passes through exactly has zero error:

    >>> from linkage_lab.dyads import Dyad
    >>> from linkage_lab.fourbar import FourBar
    >>> crank = Dyad("RR", None, -3 + 0j, (-2 + 1j) - (1 - 1j), 2 ** 0.5)
    >>> rocker = Dyad("RR", None, 2 + 1j, (-1 + 4j) - (1 - 1j), 18 ** 0.5)
    >>> fb = FourBar(crank, rocker)
    >>> errs = [circuit_errors(c, [1 - 1j], [0.0]) for c in fb.circuits()]
    >>> round(min(e.mean_path_error for e in errs), 9), round(min(e.max_angle_error for e in errs), 9)
    (0.0, 0.0)
    """
    return circuit_errors_many([circuit], z, angles)[0]


def circuit_errors_many(circuits, z, angles, chunk: int = 128,
                        crank_direction: float | None = None) -> list[CircuitErrors]:
    """:func:`circuit_errors` of many circuits at once (one stacked computation).

    ``z`` and ``angles`` are one problem's (N,), or one row per circuit (circuits, N).

    Parameters
    ----------
    circuits : sequence of Circuit
    z, angles : array (N,) or (circuits, N)
    chunk : int
        Circuits per stacked pass (bounds the temporaries' size).
    crank_direction : float, optional
        A crank MIC's direction θ1 + φ0 at position 1, which every circuit's input carries: position 1 is
        read where the crank points there, in the same stacked pass (what :func:`read_at_crank` does to
        errors already measured).

    Returns
    -------
    list of CircuitErrors
        One per circuit, in order.

    Examples
    --------
    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> errs = circuit_errors_many(example1_mechanism().circuits(), [1 - 1j], [0.0])
    >>> round(min(e.mean_path_error for e in errs), 9)
    0.0
    """
    z = np.asarray(z, dtype=complex)
    angles = np.asarray(angles, dtype=float)
    circuits = list(circuits)
    if len(circuits) > chunk:  # stacks of ``chunk`` circuits keep every temporary within a few MiB
        out = []
        for i in range(0, len(circuits), chunk):
            rows = slice(i, i + chunk)
            out += circuit_errors_many(circuits[rows], z if z.ndim == 1 else z[rows],
                                       angles if angles.ndim == 1 else angles[rows], chunk, crank_direction)
        return out
    order = sorted(range(len(circuits)), key=lambda i: circuits[i].arc is not None)
    if order != list(range(len(circuits))):  # full-turn circuits first: the batch takes the rocking ones as a slice
        sub = circuit_errors_many([circuits[i] for i in order], z if z.ndim == 1 else z[order],
                                  angles if angles.ndim == 1 else angles[order], chunk, crank_direction)
        out = [None] * len(circuits)
        for i, e in zip(order, sub):
            out[i] = e
        return out
    batch = CircuitBatch(circuits)
    s = batch.nearest(z)
    first = reach = None
    if crank_direction is not None and s.size:
        first, reach = _crank_parameters(batch, crank_direction, z[..., 0])
        s[:, 0] = np.where(reach, first, s[:, 0])
    point, zeta = batch.at(s)
    path = np.abs(point - z)
    diff = np.where(np.isnan(angles), np.nan, wrap_angle(np.nan_to_num(angles) - zeta))
    # the summaries of every circuit in two reductions, stored where the properties cache them
    means = path.mean(axis=1).tolist() if path.size else [float("nan")] * len(batch)
    valid = ~np.isnan(diff)
    maxima = [float(v) if ok else None for v, ok in
              zip(np.where(valid, np.abs(diff), -np.inf).max(axis=1, initial=-np.inf).tolist(), valid.any(axis=1))]
    out = [frozen_record(CircuitErrors, path_errors=p, angle_errors=d, parameters=u, points=q, angles=a,
                   mean_path_error=mean, max_angle_error=mx)
           for p, d, u, q, a, mean, mx in zip(path, diff, s, point, zeta, means, maxima)]
    # A pose met exactly in position but not in angle may sit where the coupler curve runs
    # over itself (a slider's pin runs out and back): take the branch that matches its angle.
    pose = ~np.isnan(angles)
    if pose.any():
        zz = np.broadcast_to(z, path.shape)
        pp = np.broadcast_to(pose, path.shape)
        zr = np.atleast_2d(z)  # "exact" relative to the positions' spread: the same at every scale
        size = np.sqrt(np.mean(np.abs(zr - zr.mean(axis=-1, keepdims=True)) ** 2, axis=-1, keepdims=True))
        tie = path <= 1e-9 * size + 1e-12 * np.abs(zz)
        tie = tie & pp & (np.abs(np.nan_to_num(diff)) > 1e-9) if tie.any() else tie
        for i in np.flatnonzero(tie.any(axis=1)):
            out[i] = _single_circuit_errors(circuits[i], zz[i], angles if angles.ndim == 1 else angles[i],
                                            first[i] if first is not None and reach[i] else None)
    return out


def _single_circuit_errors(circuit: Circuit, z: np.ndarray, angles: np.ndarray, first=None) -> CircuitErrors:
    """Errors of one circuit with each pose taken on the branch matching its angle (position 1 at loop
    parameter ``first`` if given: where a crank MIC puts it)."""
    s = circuit.nearest(z)
    pose = ~np.isnan(angles)
    s = s.copy()
    s[pose] = _matching_branch(circuit, z[pose], angles[pose])
    if first is not None:
        s[0] = first
    point, zeta = circuit.at(s)
    diff = np.where(np.isnan(angles), np.nan, wrap_angle(np.nan_to_num(angles) - zeta))
    return CircuitErrors(np.abs(point - z), diff, s, point, zeta)


def _matching_branch(circuit: Circuit, z: np.ndarray, angles: np.ndarray, count: int = 720) -> np.ndarray:
    """Loop parameter of the configuration nearest to each pose; on an exact tie, the one matching its angle.

    A coupler curve may run over itself: a slider's pin, or any point of a
    Cardan motion, runs out and back along one segment, so a pose is passed
    twice, at the same point with two different angles. "The nearest
    configuration" is then a tie. Every local minimum of the sampled distance
    within one sample spacing of the nearest sample is refined by Newton's
    method; the nearest refined one is taken, and among those as near as it
    (to 1e-9 of the positions' spread) the one whose coupler angle is closest
    to the pose's.
    """
    S, P, Z = circuit.sample(count)
    spacing = float(np.max(np.abs(np.diff(P, append=P[:1]))))
    d = np.abs(P[None, :] - z[:, None])
    local_min = (d <= np.roll(d, 1, axis=1)) & (d <= np.roll(d, -1, axis=1))
    near = local_min & (d <= d.min(axis=1, keepdims=True) + spacing)
    near[np.arange(len(z)), np.argmin(d, axis=1)] = True
    rows, cols = np.nonzero(near)  # candidates: (pose, sample)
    zc = z[rows]
    si = S[cols]
    h = 0.05 / count
    lo, hi = si - 1.0 / count, si + 1.0 / count
    for _ in range(6):  # Newton on |P(s) - z|^2, as in Circuit.nearest
        p0, _ = circuit.at(si)
        pp, _ = circuit.at(si + h)
        pm, _ = circuit.at(si - h)
        d1 = (pp - pm) / (2 * h)
        d2 = (pp - 2 * p0 + pm) / h**2
        g = np.real(np.conj(p0 - zc) * d1)
        H = np.abs(d1) ** 2 + np.real(np.conj(p0 - zc) * d2)
        step = np.where(H > 0, -g / np.where(H > 0, H, 1), 0.0)
        si = np.clip(si + step, lo, hi)
    point, zeta = circuit.at(si)
    dist = np.abs(point - zc)
    miss = np.abs(wrap_angle(angles[rows] - zeta))
    spread = float(np.sqrt(np.mean(np.abs(z - z.mean()) ** 2))) if len(z) > 1 else 0.0
    out = np.empty(len(z))
    for i in range(len(z)):
        c = np.flatnonzero(rows == i)
        best = dist[c].min()
        tied = c[dist[c] <= best + 1e-9 * max(spread, abs(z[i]) * 1e-3, 1e-300)]
        out[i] = si[tied[np.argmin(miss[tied])]]
    return frac(out)


def _crank_parameters(batch: CircuitBatch, direction: float, z1) -> tuple[np.ndarray, np.ndarray]:
    """Loop parameter of each circuit's configuration with its input at ``direction``, and whether it has one.

    A full-turn circuit passes the direction once, at s = φ / 2π; a rocking one over its arc [φa, φb]
    twice, φ = φa + (φb - φa)(1 - cos πu) / 2 out on sign +1 at s = u / 2 and back on sign -1 at
    s = 1 - u / 2: the one nearer to position 1 (``z1``, one per circuit or one for all) is taken.
    """
    circuits = batch.circuits
    C = len(circuits)
    full = np.array([c.arc is None for c in circuits])
    a, b = np.array([c.arc or (0.0, 0.0) for c in circuits], dtype=float).reshape(C, 2).T
    phi = a + np.mod(direction - a, TWO_PI)
    ok = full | (phi <= b)
    u = np.arccos(np.clip(1 - 2 * (phi - a) / np.where(full, 1.0, b - a), -1.0, 1.0)) / np.pi
    s = np.where(full[:, None], frac(direction / TWO_PI), np.stack([u / 2, frac(1 - u / 2)], axis=1))
    point, _ = batch.at(s)
    pick = np.argmin(np.abs(point - np.reshape(np.broadcast_to(z1, (C,)), (C, 1))), axis=1)
    return s[np.arange(C), pick], ok


def read_at_crank(circuits, errors, z, angles, direction: float) -> list[CircuitErrors]:
    """Each circuit's errors with position 1 read where its input link points at ``direction``.

    A crank MIC fixes the input link's direction θ1 + φ0 at position 1 (Eq. 15):
    the linkage is there at input angle φ = θ1 + φ0 on its circuit. A full-turn
    circuit passes that angle once, on its assembly sign; a rocking one over
    its arc [φa, φb] twice, once on each sign, and the configuration nearer to
    position 1 is taken. Position 1's path and angle errors are measured at that
    configuration; the other positions keep the configurations nearest to them.
    A circuit whose input cannot reach the direction (outside its arc) keeps its
    errors as they are: it does not carry the crank MIC
    (:func:`~linkage_lab.input_link.carried_mic`).

    Parameters
    ----------
    circuits : sequence of Circuit
    errors : sequence of CircuitErrors
        Each circuit's errors (:func:`circuit_errors_many`).
    z, angles : array (N,) or (circuits, N)
        The positions and pose angles they were measured against.
    direction : float
        The crank's direction at position 1, radians.

    Returns
    -------
    list of CircuitErrors

    Examples
    --------
    Example 1's mechanism, its input at 0.3 rad at position 1: read there, position 1 is
    met; the nearest reading of a point 0.01 off it is elsewhere on the circuit.

    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> c = example1_mechanism().circuits()[0]
    >>> point, zeta = c.at(np.array([0.3 / (2 * np.pi), 0.4]))
    >>> z = point + np.array([0.01j, 0])
    >>> e = read_at_crank([c], [circuit_errors(c, z, zeta)], z, zeta, 0.3)[0]
    >>> round(float(c.parameters(e.parameters[:1])[0][0]), 12), round(float(e.path_errors[0]), 12)
    (0.3, 0.01)
    """
    circuits, errors = list(circuits), list(errors)
    if not circuits:
        return errors
    C = len(circuits)
    batch = CircuitBatch(circuits)
    z1 = np.broadcast_to(np.asarray(z, dtype=complex)[..., 0], (C,))  # position 1 of each circuit's problem
    a1 = np.broadcast_to(np.asarray(angles, dtype=float)[..., 0], (C,))
    s, ok = _crank_parameters(batch, direction, z1)
    point, zeta = batch.at(s[:, None])
    point, zeta = point[:, 0], zeta[:, 0]
    path = np.array([e.path_errors for e in errors])
    diff = np.array([e.angle_errors for e in errors])
    params = np.array([e.parameters for e in errors])
    path[:, 0] = np.where(ok, np.abs(point - z1), path[:, 0])
    diff[:, 0] = np.where(ok & ~np.isnan(a1), wrap_angle(np.nan_to_num(a1) - zeta), diff[:, 0])
    params[:, 0] = np.where(ok, s, params[:, 0])
    traced = all(e.points is not None and e.angles is not None for e in errors)
    points = np.array([e.points for e in errors]) if traced else [None] * C
    turned = np.array([e.angles for e in errors]) if traced else [None] * C
    if traced:
        points[:, 0] = np.where(ok, point, points[:, 0])
        turned[:, 0] = np.where(ok, zeta, turned[:, 0])
    valid = ~np.isnan(diff)  # the summaries in two reductions, as circuit_errors_many stores them
    means = path.mean(axis=1).tolist()
    maxima = [float(v) if k else None for v, k in
              zip(np.where(valid, np.abs(diff), -np.inf).max(axis=1, initial=-np.inf).tolist(), valid.any(axis=1))]
    return [frozen_record(CircuitErrors, path_errors=path[i], angle_errors=diff[i], parameters=params[i],
                          points=points[i], angles=turned[i], mean_path_error=means[i], max_angle_error=maxima[i])
            if ok[i] else errors[i] for i in range(C)]


def score_circuits(fourbars, z, angles, crank_direction: float | None = None) -> list[list[CircuitErrors]]:
    """The errors of every circuit of every four-bar (Sec. 6), traced and scored in one stacked computation.

    Parameters
    ----------
    fourbars : sequence of FourBar
    z, angles : array (N,), or (fourbars, N): one problem for all, or each four-bar's own
    crank_direction : float, optional
        The crank MIC's direction θ1 + φ0 at position 1, which every four-bar's
        input carries: position 1 is read where the crank points there
        (:func:`circuit_errors_many`, :func:`read_at_crank`).

    Returns
    -------
    list of list of CircuitErrors
        Per four-bar, the errors on each of its circuits (:func:`~linkage_lab.fourbar.trace_circuits`),
        in circuit order.

    Examples
    --------
    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> errs = score_circuits([example1_mechanism()], [1 - 1j], [0.0])   # Table 2's configuration is on circuit 1
    >>> [[round(e.mean_path_error, 6) for e in per_fourbar] for per_fourbar in errs]
    [[6.017743, 0.0]]
    """
    traced = trace_circuits(list(fourbars))
    z, angles = np.asarray(z, dtype=complex), np.asarray(angles, dtype=float)
    if z.ndim > 1:  # each four-bar's positions, one row per circuit
        owner = np.repeat(np.arange(len(traced)), [len(cs) for cs in traced])
        z, angles = z[owner].reshape(len(owner), z.shape[-1]), angles[owner].reshape(len(owner), z.shape[-1])
    errors = iter(circuit_errors_many([c for cs in traced for c in cs], z, angles, crank_direction=crank_direction))
    return [[next(errors) for _ in circuits] for circuits in traced]
