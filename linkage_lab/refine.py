"""Accuracy beyond the paper: re-parametrization and nonlinear least-squares refinement.

The paper's method gives each position a parameter t_i by a rule (chord length
here) and fits the task curve at those t_i (Eq. 19). For a four-bar that meets
the positions exactly, t_i is the input crank's angle at position i as a
fraction of a turn, φ_i = φ_1 + ω t_i; chord length can be far from it (up to
0.08 of a turn on Example 1), and that is most of the method's error. Two
steps close the gap:

1. **Re-parametrization** (:func:`crank_parameters`, :func:`reparametrize`):
   read t_i off the best linkage's crank angles at the configurations nearest
   to the positions (unwrapped along the input order), fit the task curve at
   those t_i and solve again; repeat while the best linkage improves; keep the
   best solve.
2. **Refinement** (:func:`refine_linkage`): least squares (Levenberg-Marquardt)
   over the four-bar's parameters against every constraint, from the best
   algebraic candidates and from each orientation set's own MSP input link
   paired with its dyads (:func:`msp_starts`). The unknowns are the pivots,
   both link lengths and one input angle φ_i per position, φ_i = φ_1 ±
   (δ_2 + ... + δ_i), on one assembly sign (one circuit of a crank). The
   residuals are the coupler point minus each position and the wrapped angle
   difference at each pose (path residuals relative to the positions' RMS
   radius, angles in radians: the weighting of the ranking score), and
   penalties on a step δ_k < 0 (out of input order), on more than one turn,
   and wherever the linkage cannot be assembled at or between the φ_i (which
   keeps the motion off the input's dead centres). MIC stay exact: a given
   fixed pivot, crank (length and direction at position 1) or coupler (the
   input moving pivot in the moving frame, -1/z1) is not an unknown. MOC stay
   exact: a pivot on a line moves only along it, a pivot at a point stays.
3. **Alternation and polish** (:func:`refine_problem`, :func:`polish`): the
   refined best linkage's crank angles give new t_i, the problem is solved and
   refined again while it improves; last, the best linkages are refitted by
   iteratively reweighted least squares towards the paper's *mean* distance.

The refined linkage is scored and checked for defects by the same code as the
algebraic ones (:func:`linkage_lab.metrics.circuit_errors`,
:func:`linkage_lab.defects.linkage_defects`) and replaces its start only where
it ranks better.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import least_squares

from .defects import linkage_defects
from .dyads import Dyad, q_from_dyad
from .fourbar import FourBar
from .metrics import circuit_errors, wrap_angle
from .problem import MotionConstraint, Problem

TWO_PI = 2 * np.pi
ASSEMBLY_WEIGHT = 10.0  # penalty on |G| / sqrt(E² + F²) > 1 (no assembly)
ANGLE_WEIGHT = 1.0  # residual weight of a pose's angle error (rad) against path error / RMS radius
ORDER_WEIGHT = 10.0  # penalty on a step δ_k < 0 (positions out of input order)
IRLS_ROUNDS = 12  # reweighted rounds that turn the best linkage's least squares towards the mean distance
EXACT = 1e-12  # a score below this (relative path error + angle error) meets the positions exactly
SIZE_LIMIT = 3.0  # a refined linkage may grow to this many times max(its start, the positions' extent)


# -- re-parametrization -------------------------------------------------------------
def crank_parameters(linkage) -> tuple[str, np.ndarray] | None:
    """The sense and parameters t_i of the positions from a linkage's input crank angles.

    The input angle at the configuration nearest to each position, unwrapped along
    the input order, as a fraction of a turn from position 1. None when the angles
    are not monotone within one turn (a rocking input, or an order defect).

    Examples
    --------
    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> from linkage_lab.metrics import circuit_errors
    >>> from types import SimpleNamespace
    >>> fb = example1_mechanism()
    >>> point, zeta = fb.coupler_pose(np.array([3.0, 2.5, 1.0]), 1)
    >>> link = SimpleNamespace(fourbar=fb, circuit=0, errors=circuit_errors(fb.circuits()[0], point, zeta))
    >>> sense, t = crank_parameters(link)
    >>> sense, (t * TWO_PI).round(6).tolist()
    ('cw', [0.0, 0.5, 2.0])
    """
    circuit = linkage.fourbar.circuits()[linkage.circuit]
    phi, _ = circuit.parameters(linkage.errors.parameters)
    phi = np.unwrap(phi)
    step = np.diff(phi)
    if np.all(step > 0):
        sense, t = "ccw", (phi - phi[0]) / TWO_PI
    elif np.all(step < 0):
        sense, t = "cw", (phi[0] - phi) / TWO_PI
    else:
        return None
    if t[-1] >= 1.0:
        return None
    return sense, t


def reparametrize(problem: Problem, result, solve, rounds: int = 4):
    """Solve again with t_i from the best linkage's crank angles while the best linkage improves.

    Parameters
    ----------
    problem : Problem
    result : SynthesisResult
        The algebraic solve to start from.
    solve : callable
        ``solve(problem, senses, parameters)`` returning a SynthesisResult
        (:func:`linkage_lab.synthesis.synthesize` without refinement).
    rounds : int
        At most this many re-solves.

    Returns
    -------
    SynthesisResult
        The best of the solves (by the ranking of :func:`linkage_lab.synthesis.rank_key`).
    """
    from .synthesis import rank_key

    if problem.n == 0:
        return result  # poses only: no task curve, nothing to re-parametrize
    best = result
    current = result
    for _ in range(rounds):
        start = next((p for p in (crank_parameters(l) for l in current.linkages) if p is not None), None)
        if start is None:
            break
        sense, t = start
        try:
            new = solve(problem, (sense,), {sense: t})
        except Exception:  # a solve that cannot be done at these parameters: keep what we have
            break
        if not new.linkages or rank_key(new.best) >= rank_key(best.best):
            break
        best = current = new
        if best.best.score < EXACT:
            break
    if best is not result:
        best.notes.append("re-parametrized: the positions' parameters t_i were taken from the crank angles "
                          "of the best linkage and the problem solved again")
    return best


# -- refinement ----------------------------------------------------------------------
@dataclass(frozen=True)
class _Affine:
    """A point that may move in an affine subspace: base + sum_k y_k basis_k."""

    base: complex
    basis: tuple[complex, ...]

    @classmethod
    def free(cls, p: complex) -> "_Affine":
        return cls(complex(p), (1.0 + 0j, 1j))

    def fixed_at(self, p: complex) -> "_Affine":
        return _Affine(complex(p), ())

    def on_line(self, line) -> "_Affine":
        L1, L2, L3 = line
        n = complex(L1, L2)
        if not self.basis:
            return self
        if len(self.basis) == 2:
            foot = self.base - (L1 * self.base.real + L2 * self.base.imag + L3) * n
            return _Affine(foot, (1j * n,))
        d = self.basis[0]  # already on a line: the intersection of the two
        denom = L1 * d.real + L2 * d.imag
        if abs(denom) < 1e-12:
            return self
        y = -(L1 * self.base.real + L2 * self.base.imag + L3) / denom
        return _Affine(self.base + y * d, ())

    def value(self, y) -> complex:
        return self.base + sum(c * b for c, b in zip(y, self.basis))


def _constrained(point: complex, constraints, kind: str) -> _Affine:
    """The affine set a pivot may move in under the MOC of one kind ("fixed" or "moving")."""
    a = _Affine.free(point)
    for c in constraints:
        if not c.type.startswith(kind):
            continue
        a = a.fixed_at(complex(*c.point)) if c.type.endswith("_at") else a.on_line(c.line())
    return a


class _Model:
    """The unknowns x of a RR-RR four-bar meeting N positions.

    Everything the residuals need is the vector f = c0 + M x of the input fixed
    pivot A0 (2), crank length l_a, input moving pivot a_m (2, moving frame),
    output fixed pivot B0 (2), output moving pivot b_m (2), output length l_b
    and the input angles φ_1..φ_N: affine in x, since MIC fix entries, MOC hold
    pivots to lines or points, and φ_i = φ_1 ± (δ_2 + ... + δ_i).
    """

    def __init__(self, problem: Problem, fourbar: FourBar, phi: np.ndarray, sign: int, sense: int):
        mic = problem.mixed_constraints
        mocs: tuple[MotionConstraint, ...] = problem.motion_constraints
        i, o = fourbar.input, fourbar.output
        N = len(phi)
        self.sign, self.sense, self.N = sign, sense, N
        pivots = [(0, _Affine(-mic.z2, ()) if mic.z2 is not None else _constrained(i.fixed_pivot, mocs, "fixed")),
                  (3, _Affine(-1 / mic.z1, ()) if mic.z1 is not None else _constrained(i.moving_pivot, mocs, "moving")),
                  (5, _constrained(o.fixed_pivot, mocs, "fixed")),
                  (7, _constrained(o.moving_pivot, mocs, "moving"))]
        columns: list[np.ndarray] = []
        c0 = np.zeros(10 + N)
        lower: list[float] = []

        def column(entries: dict, low=-np.inf):
            col = np.zeros(10 + N)
            for k, v in entries.items():
                col[k] = v
            columns.append(col)
            lower.append(low)

        for row, a in pivots:
            c0[row], c0[row + 1] = a.base.real, a.base.imag
            for b in a.basis:
                column({row: b.real, row + 1: b.imag})
        if mic.z3 is None:
            column({2: 1.0}, 0.0)
            column({10 + k: 1.0 for k in range(N)})  # φ_1 moves every angle
        else:
            c0[2] = abs(mic.z3)
            c0[10:] = float(np.angle(-mic.z3))
        column({9: 1.0}, 0.0)
        for k in range(1, N):  # the step δ_k from φ_(k-1) to φ_k, along the sense
            column({10 + j: float(sense) for j in range(k, N)}, 0.0)
        self.c0, self.M = c0, np.array(columns).T.reshape(10 + N, -1)
        self.lower = np.array(lower)
        start = np.concatenate([[i.fixed_pivot.real, i.fixed_pivot.imag, i.length, i.moving_pivot.real,
                                 i.moving_pivot.imag, o.fixed_pivot.real, o.fixed_pivot.imag, o.moving_pivot.real,
                                 o.moving_pivot.imag, o.length],
                                phi[0] + sense * np.concatenate([[0.0], np.cumsum(np.maximum(sense * np.diff(phi), 0))])])
        x0, *_ = np.linalg.lstsq(self.M, start - c0, rcond=None)
        self.x0 = np.maximum(x0, self.lower)

    def full(self, x) -> np.ndarray:
        return self.c0 + self.M @ x

    def fourbar(self, x) -> FourBar:
        f = self.full(x)
        # a negative length is the same link turned by π
        d1 = Dyad("RR", None, complex(f[0], f[1]), complex(f[3], f[4]), abs(float(f[2])))
        d2 = Dyad("RR", None, complex(f[5], f[6]), complex(f[7], f[8]), abs(float(f[9])))
        return FourBar(replace(d1, q=_unit(q_from_dyad(d1))), replace(d2, q=_unit(q_from_dyad(d2))))


def _unit(q):
    return q / np.linalg.norm(q)


def _pose(f, phi, sign):
    """Coupler point, angle ζ and assembly measure |G| / sqrt(E² + F²) at input angles φ.

    ``f`` holds rows of the first ten entries of the model's vector (A0, l_a,
    a_m, B0, b_m, l_b), one row per evaluation; ``phi`` one row of angles per row.
    """
    A0 = (f[:, 0] + 1j * f[:, 1])[:, None]
    am = (f[:, 3] + 1j * f[:, 4])[:, None]
    B0 = (f[:, 5] + 1j * f[:, 6])[:, None]
    bm = (f[:, 7] + 1j * f[:, 8])[:, None]
    la, lb = f[:, 2:3], f[:, 9:10]
    A = A0 + la * np.exp(1j * phi)
    c = bm - am
    w = A - B0
    K = np.conj(w) * c
    E, F = 2 * K.real, -2 * K.imag
    G = lb * lb - np.abs(w) ** 2 - np.abs(c) ** 2
    R = np.hypot(E, F)
    ratio = G / np.where(R > 0, R, 1e-300)
    zeta = np.arctan2(F, E) + sign * np.arccos(np.clip(ratio, -1.0, 1.0))
    return A - am * np.exp(1j * zeta), zeta, np.abs(ratio)


def _mic_input(problem: Problem, fourbar: FourBar) -> bool:
    """Whether the MIC belong to the output dyad rather than the input (nearer to what they fix)."""
    mic = problem.mixed_constraints
    i, o = fourbar.input, fourbar.output
    if mic.z2 is not None:
        return abs(o.fixed_pivot + mic.z2) < abs(i.fixed_pivot + mic.z2)
    if mic.z1 is not None:
        return abs(o.moving_pivot + 1 / mic.z1) < abs(i.moving_pivot + 1 / mic.z1)
    if mic.z3 is not None:
        return abs(o.length - abs(mic.z3)) < abs(i.length - abs(mic.z3))
    return False


def _monotone(phi) -> bool:
    step = np.diff(phi)
    return bool(np.all(step > 0) or np.all(step < 0))


def _start(problem: Problem, linkage):
    """The four-bar to refine, input angles and assembly sign at the positions.

    The input is the dyad the MIC belong to; with no MIC, the dyad whose angle
    is monotone along the positions (the crank), the given input if both are.
    """
    fb = linkage.fourbar
    if fb.output.type != "RR":
        return None
    if getattr(linkage, "phi", None) is not None:
        return fb, np.asarray(linkage.phi, dtype=float), linkage.sign
    circuit = fb.circuits()[linkage.circuit]
    phi, signs = circuit.parameters(linkage.errors.parameters)
    phi = np.unwrap(phi)
    conf = fb.pivots(phi, signs)
    psi = np.unwrap(np.angle(conf["moving"][1] - fb.output.fixed_pivot))
    if problem.mixed_constraints.count:
        swap = _mic_input(problem, fb)
    else:
        swap = not _monotone(phi) and _monotone(psi)
    if not swap:
        return fb, phi, int(np.sign(np.sum(signs)) or 1)
    # drive by the other dyad: its angles, and the assembly sign that gives the same configurations
    swapped = FourBar(fb.output, fb.input)
    miss = [np.abs(swapped.coupler_pose(psi, s)[0] - conf["point"]) for s in (1, -1)]
    sign = 1 if np.sum(miss[0] < miss[1]) >= len(psi) / 2 else -1
    return swapped, psi, sign


def refine_linkage(problem: Problem, linkage, size: float, max_nfev: int = 60, irls_rounds: int = 0):
    """Least-squares refinement of one RR-RR linkage (see the module text).

    Parameters
    ----------
    problem : Problem
    linkage : Linkage
        The start: its four-bar, circuit and the configurations nearest to the positions.
    size : float
        The positions' RMS radius (path residuals are relative to it).
    max_nfev : int
        Evaluations allowed to the least squares.
    irls_rounds : int
        Rounds of iteratively reweighted least squares after the first solve,
        which turn the fit from the squared distances towards the paper's mean
        distance (weights 1/sqrt(distance)).

    Returns
    -------
    tuple (FourBar, int, list of CircuitErrors) or None
        The refined four-bar, the circuit it meets the positions on and its errors
        on every circuit; None for a prismatic output or a refinement that failed.

    Examples
    --------
    Eight exact positions (three poses) of Example 1's mechanism, from a disturbed start:

    >>> from types import SimpleNamespace
    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> from linkage_lab.problem import Position
    >>> fb = example1_mechanism()
    >>> point, zeta = fb.coupler_pose(np.linspace(0.2, 2.6, 8), 1)
    >>> p = Problem(tuple(Position(z.real, z.imag, a if k % 3 == 0 else None)
    ...                   for k, (z, a) in enumerate(zip(point, zeta))))
    >>> d = fb.output
    >>> start = FourBar(fb.input, replace(d, fixed_pivot=d.fixed_pivot + 0.05, length=d.length * 1.02))
    >>> c = start.circuits()[0]
    >>> link = SimpleNamespace(fourbar=start, circuit=0, errors=circuit_errors(c, p.z, p.angles))
    >>> new, circuit, errs = refine_linkage(p, link, 1.0)
    >>> bool(errs[circuit].mean_path_error < 1e-8 and errs[circuit].max_angle_error < 1e-8)
    True
    """
    start = _start(problem, linkage)
    if start is None:
        return None
    fb, phi, sign = start
    model = _Model(problem, fb, phi, sign, 1 if phi[-1] >= phi[0] else -1)
    z = problem.z
    pose = problem.pose_mask
    angles = problem.angles[pose]
    N, m = len(z), int(pose.sum())
    u = np.array([0.25, 0.5, 0.75])

    def batch(F):
        """Residuals (without the travel term) for each row of full vectors F."""
        ph = F[:, 10:]
        between = (ph[:, :-1, None] + np.diff(ph, axis=1)[:, :, None] * u).reshape(len(F), -1)
        point, zeta, ratio = _pose(F, np.concatenate([ph, between], axis=1), sign)  # one call: less overhead
        point, zeta, ratio_between, ratio = point[:, :N], zeta[:, :N], ratio[:, N:], ratio[:, :N]
        d = weights * (point - z) / size
        return np.concatenate([d.real, d.imag, ANGLE_WEIGHT * wrap_angle(zeta[:, pose] - angles),
                               ASSEMBLY_WEIGHT * np.maximum(ratio - 1, 0),
                               ASSEMBLY_WEIGHT * np.maximum(ratio_between - 1, 0),
                               ORDER_WEIGHT * np.minimum(model.sense * np.diff(ph, axis=1), 0)], axis=1)

    # which rows depend on which angle φ_i
    depends = np.zeros((2 * N + m + N + 4 * (N - 1), N), dtype=bool)
    idx = np.arange(N)
    depends[idx, idx] = depends[N + idx, idx] = True
    depends[2 * N + np.arange(m), np.flatnonzero(pose)] = True
    depends[2 * N + m + idx, idx] = True
    for k in range(N - 1):
        rows = 3 * N + m + 3 * k + np.arange(3)
        depends[rows, k] = depends[rows, k + 1] = True
        depends[6 * N + m - 3 + k, [k, k + 1]] = True  # the order of positions k and k + 1
    parity = [idx % 2 == 0, idx % 2 == 1]
    h = np.concatenate([np.full(10, 1e-6 * size), np.full(N, 1e-6)])

    def travel(f):
        return ASSEMBLY_WEIGHT * max(abs(f[-1] - f[10]) - TWO_PI, 0.0)

    def residuals(x):
        f = model.full(x)
        return np.concatenate([batch(f[None])[0], [travel(f)]])

    def jacobian(x):
        f = model.full(x)
        steps = [np.eye(10 + N)[k] * h for k in range(10)]
        steps += [np.concatenate([np.zeros(10), p * 1e-6]) for p in parity]
        D = np.array(steps)
        r = batch(np.concatenate([f + D, f - D]))
        diff = (r[:len(D)] - r[len(D):]) / 2
        J = np.zeros((r.shape[1], 10 + N))
        J[:, :10] = (diff[:10] / h[:10, None]).T
        for k, p in enumerate(parity):
            J[:, 10:] += np.where(depends & p, diff[10 + k][:, None] / 1e-6, 0.0)
        jt = np.zeros(10 + N)
        if abs(f[-1] - f[10]) > TWO_PI:
            jt[-1], jt[10] = np.sign(f[-1] - f[10]) * ASSEMBLY_WEIGHT, -np.sign(f[-1] - f[10]) * ASSEMBLY_WEIGHT
        return np.vstack([J, jt]) @ model.M

    weights = np.ones(N)

    def solve(x, nfev):
        return least_squares(residuals, x, jac=jacobian, method="lm", x_scale="jac",
                             xtol=1e-13, ftol=1e-13, gtol=1e-13, max_nfev=nfev)

    def mean_distance(x):
        f = model.full(x)
        return float(np.mean(np.abs(_pose(f[None], f[None, 10:], sign)[0][0] - z))) / size

    try:
        out = solve(model.x0, max_nfev)
        x = out.x
        # The paper's measure is the mean distance, not its square: reweight (IRLS) towards it
        best = mean_distance(x)
        for _ in range(irls_rounds if best > 1e-9 else 0):
            f = model.full(x)
            dist = np.abs(_pose(f[None], f[None, 10:], sign)[0][0] - z) / size
            weights = 1 / np.sqrt(np.maximum(dist, 1e-3 * np.mean(dist)))
            weights /= np.sqrt(np.mean(weights ** 2))
            trial = solve(x, max_nfev // 2).x
            if mean_distance(trial) >= best:
                break
            x, gain, best = trial, best - mean_distance(trial), mean_distance(trial)
            if gain < 0.005 * best:
                break
    except (ValueError, np.linalg.LinAlgError):
        return None
    if not np.all(np.isfinite(x)):
        return None
    new = model.fourbar(x)
    if new.input.length <= 0 or new.output.length <= 0:
        return None
    circuits = new.circuits()
    if not circuits:
        return None
    errs = [circuit_errors(c, z, problem.angles) for c in circuits]
    scores = [e.mean_path_error / size + (e.max_angle_error or 0.0) for e in errs]
    return new, int(np.argmin(scores)), errs


def _extent(fourbar: FourBar) -> float:
    """Largest link of a four-bar, or distance of its coupler point from a pivot."""
    L = fourbar.link_lengths()
    return max(list(L.values()) + [abs(fourbar.input.moving_pivot), abs(fourbar.output.moving_pivot)])


def _as_linkage(result, start, fb: FourBar, ci: int, errs, span: float | None = None):
    """A refined four-bar as a ranked Linkage (None if it grew out of all proportion)."""
    from .synthesis import Linkage

    size = result.frame.scale
    if span is None:
        z = result.problem.z
        span = abs(complex(np.ptp(z.real), np.ptp(z.imag)))
    if _extent(fb) > SIZE_LIMIT * max(_extent(start.fourbar), span):
        return None
    err = errs[ci]
    circuit = fb.circuits()[ci]
    conf = fb.pivots(*[v[0] for v in circuit.parameters(np.array([err.parameters[0]]))])
    score = err.mean_path_error / size + (err.max_angle_error or 0.0)
    i = len(result.dyads)
    return Linkage((i, i + 1), start.orientation_set, fb, ci, err, fb.grashof(), conf, float(score),
                   linkage_defects(fb, ci, errs, size), refined=True)


def _free(linkage) -> bool:
    return linkage.defects is not None and linkage.defects.defect_free


def _add_dyads(result, linkage) -> None:
    """Append a refined linkage's dyads to the result (its ``dyads`` indices point there)."""
    result.dyads += [linkage.fourbar.input, linkage.fourbar.output]
    result.dyad_sets += [linkage.orientation_set, linkage.orientation_set]


@dataclass(frozen=True)
class _Start:
    """A four-bar to start a refinement from, on one circuit, with its errors there."""

    fourbar: FourBar
    circuit: int
    errors: object
    orientation_set: int
    phi: np.ndarray | None = None  # input angles at the positions, if known
    sign: int = 1


def msp_starts(problem: Problem, result, sets) -> list[_Start]:
    """Starts that meet the MIC exactly: the MSP's own input link paired with each RR dyad of its set.

    The MSP z1, z2, z3 of an orientation set are a whole input dyad: fixed pivot
    A0 = -z2, crank length |z3| and moving pivot -1/z1 in the moving frame
    (Eqs. 13-16). It is the input link the orientations were computed from.
    """
    frame = result.frame
    z, angles = problem.z, problem.angles
    size = frame.scale
    starts = []
    for k in sets:
        msp = result.orientation_sets[k].msp
        if msp is None or msp.z1 == 0:
            continue
        crank = Dyad("RR", None, complex(frame.point_out(msp.fixed_pivot)), complex(-size / msp.z1),
                     float(abs(msp.z3) * size))
        crank = replace(crank, q=_unit(q_from_dyad(crank)))
        curve = result.orientation_sets[k].curve
        phi = np.angle(-msp.z3) + curve.omega * curve.t  # the crank turns uniformly in t (Eq. 16)
        for d, s in zip(result.dyads, result.dyad_sets):
            if s != k or d.type != "RR":
                continue
            fb = FourBar(crank, d)
            circuits = fb.circuits()
            if not circuits:
                continue
            errs = [circuit_errors(c, z, angles) for c in circuits]
            ci = int(np.argmin([e.mean_path_error / size + (e.max_angle_error or 0.0) for e in errs]))
            miss = [np.sum(np.abs(fb.coupler_pose(phi, sign)[0] - z)) for sign in (1, -1)]
            starts.append(_Start(fb, ci, errs[ci], k, phi, 1 if miss[0] <= miss[1] else -1))
    return starts


def refine_result(problem: Problem, result, candidates: int = 4, all_sets: bool = False):
    """Refine the best ``candidates`` linkages of a result, and the MSP starts; keep what ranks better.

    A refined linkage replaces its start where it ranks better; one refined from
    an MSP start (:func:`msp_starts`, all orientation sets when MIC are given,
    the best linkage's otherwise) joins the list where it ranks better than the
    best. Refined linkages get new dyads, appended to ``result.dyads`` with the
    orientation set of their start; the linkages are ranked again.
    """
    from .synthesis import _rank, rank_key

    size = result.frame.scale if result.frame is not None else 1.0
    z = problem.z
    span = abs(complex(np.ptp(z.real), np.ptp(z.imag)))
    out = list(result.linkages)
    starts = [(k, l) for k, l in enumerate(result.linkages) if l.fourbar.output.type == "RR"][:candidates]
    if result.linkages and problem.n:
        every = all_sets or problem.mixed_constraints.count
        sets = range(len(result.orientation_sets)) if every else [result.best_set]
        starts += [(None, s) for s in msp_starts(problem, result, sets)]
    for k, link in starts:
        top = min(out, key=rank_key) if out else None
        if top is not None and top.score < EXACT and _free(top):
            break  # met exactly, without defects: nothing left to gain
        refined = refine_linkage(problem, link, size)
        if refined is None:
            continue
        new = _as_linkage(result, link, *refined, span=span)
        start_score = link.errors.mean_path_error / size + (link.errors.max_angle_error or 0.0)
        if new is None or new.score > start_score:
            continue  # a refinement that fits worse than its start failed
        if k is not None and rank_key(new) < rank_key(link):
            out[k] = new
        elif k is None and (not out or rank_key(new) < min(rank_key(l) for l in out)):
            out.append(new)
        else:
            continue
        _add_dyads(result, new)
    result.linkages = _rank(out, problem, result.frame, result.notes)
    result.notes.append(f"refined {len(starts)} start(s) by nonlinear least squares "
                        "(input order, one circuit, MIC and MOC kept)")
    return result


def refine_problem(problem: Problem, solve, result, candidates: int = 4, rounds: int = 3, exact: float = EXACT,
                   reparametrize_rounds: int = 4):
    """The whole refinement: :func:`reparametrize`, :func:`refine_result`, then alternate.

    After a refinement the best linkage's crank angles give new parameters t_i;
    the problem is solved again at them and the new candidates are refined, for
    at most ``rounds`` rounds while the best linkage improves (and has not met
    the positions to ``exact``, relative).

    Examples
    --------
    Three exact poses and five path points of a random crank-rocker:

    >>> from linkage_lab.mechanisms import random_grashof_fourbar, sample_problem
    >>> from linkage_lab.synthesis import synthesize
    >>> rng = np.random.default_rng(2)
    >>> p = sample_problem(random_grashof_fourbar(rng), 3, 5, rng)
    >>> before, after = synthesize(p).best, synthesize(p, refine=True).best   # calls this function
    >>> round(before.mean_path_error, 3), after.mean_path_error < 1e-12, after.defects.defect_free
    (0.047, True, True)
    """
    from .synthesis import rank_key

    if result.linkages and result.best.score < exact and _free(result.best):
        return result  # the algebraic solve is exact already (five exact poses, say)
    best = refine_result(problem, reparametrize(problem, result, solve, reparametrize_rounds), candidates)
    for _ in range(rounds if problem.n else 0):
        if not best.linkages or best.best.score < exact:
            break
        start = crank_parameters(best.best)
        if start is None:
            break
        sense, t = start
        try:
            new = solve(problem, (sense,), {sense: t})
        except Exception:  # no solve at these parameters: keep what we have
            break
        if not new.linkages:
            break
        new = refine_result(problem, new, candidates)
        if rank_key(new.best) >= rank_key(best.best):
            break
        new.notes.append("solved again at the crank angles of the refined linkage, and refined")
        best = new
    if best.linkages and not _free(best.best):
        # no defect-free linkage yet: start from every candidate and every orientation set's input link
        best = refine_result(problem, best, candidates=len(best.linkages), all_sets=True)
    return polish(problem, best)


def polish(problem: Problem, result, count: int = 2):
    """Refit the best ``count`` RR-RR linkages to the paper's mean distance (IRLS), where not exact."""
    from .synthesis import _rank, rank_key

    size = result.frame.scale
    for k, link in enumerate(result.linkages[:count]):
        if link.score < 1e-9 or link.fourbar.output.type != "RR":
            continue
        refined = refine_linkage(problem, link, size, irls_rounds=IRLS_ROUNDS)
        if refined is None:
            continue
        new = _as_linkage(result, link, *refined)
        if new is not None and rank_key(new) < rank_key(link):
            result.linkages[k] = new
            _add_dyads(result, new)
    result.linkages = _rank(result.linkages, problem, result.frame, result.notes)
    return result
