"""Many problems of one shape solved at once, through stacked arrays.

:func:`solve_batch` drives the stages of Algorithm 1 that
:func:`~linkage_lab.synthesis.synthesize` drives for one problem, each a
function taking leading batch axes, on B problems with the same m poses at the
same places and n path points, with no Python loop over problems:

======================  ==========================================================
checks                  :func:`linkage_lab.validation.check_arrays` (the loader's rules)
frame                   :class:`linkage_lab.frame.Frame` (``of``, ``point_in``, ``rr_out``)
parameters t_i          :func:`linkage_lab.parameters.chord_parameters`
task curve (Eq. 19)     :func:`linkage_lab.fourier.fit_descriptors`
MSP (Eq. 17)            :func:`linkage_lab.orientation.eq17_system`, :func:`~linkage_lab.fourier.lstsq`,
                        :func:`~linkage_lab.orientation.msp_from_unknowns`
orientations (Eq. 16)   :func:`linkage_lab.orientation.eq16_rhs`
G-manifold (Eqs. 30-41) :func:`linkage_lab.gmanifold.manifold_rows`, :func:`~linkage_lab.gmanifold.fit_manifold`
pencil (Eq. 42)         :func:`linkage_lab.gmanifold.intersect_pencils`
dyads                   :func:`linkage_lab.dyads.rr_from_q`
======================  ==========================================================

It gives the same dyads as ``synthesize`` problem by problem (which, for one
pencil, intersects it by the fast form :func:`~linkage_lab.gmanifold.pencil_points`).
:meth:`BatchResult.evaluate` then pairs the dyads into four-bars
(:func:`linkage_lab.pairing.pair_dyads`), scores every circuit with the paper's
errors in one stacked computation for the whole batch
(:func:`linkage_lab.metrics.score_circuits`) and ranks them
(:func:`linkage_lab.results.score`, :func:`~linkage_lab.results.rank_key`), as
``synthesize`` does (a batch gives no MIC: the MIC tier of the ranking orders nothing).

Shapes handled: no mixed or motion constraints, m + n >= 5 and either n = 0
(poses only) or m >= 3 (the MSP of Eq. 17 needs no MIC). RR dyads only: a
solution of Eq. 42 with q1 = 0 (a prismatic joint, which exact RR data do not
produce) is counted in ``prismatic`` and left out. Anything else: use
:func:`~linkage_lab.synthesis.synthesize`.

Examples
--------
Five exact poses of 100 random crank-rockers give back both of their dyads:

>>> import numpy as np
>>> from linkage_lab.mechanisms import random_grashof_fourbar, sample_problem
>>> rng = np.random.default_rng(3)
>>> mechanisms = [random_grashof_fourbar(rng) for _ in range(100)]
>>> problems = [sample_problem(fb, 5, 0, rng, pose_indices=range(5)) for fb in mechanisms]
>>> result = solve_batch(*stack_problems(problems))
>>> found = [min(np.abs(result.fixed_pivot[i][result.valid[i]] - fb.input.fixed_pivot)) < 1e-8
...          for i, fb in enumerate(mechanisms)]
>>> result.size, all(found)
(100, True)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .defects import linkage_defects_many
from .dyads import Dyad, rr_from_q
from .errors import ProblemError
from .fourier import fit_descriptors, harmonic_set, lstsq
from .frame import Frame
from .gmanifold import fit_manifold, intersect_pencils, manifold_rows
from .metrics import score_circuits
from .orientation import eq16_rhs, eq17_system, msp_from_unknowns
from .pairing import pair_dyads
from .parameters import chord_parameters
from .problem import validate_problem
from .quality import SHORT_LINK, assess_fourbar, task_extent
from .quaternion import to_quaternion
from .results import rank_key, score
from .validation import check_arrays

__all__ = ["SENSE_OMEGA", "CHUNK", "stack_problems", "BatchResult", "BatchEvaluation", "solve_batch"]

SENSE_OMEGA = {"ccw": 2 * np.pi, "cw": -2 * np.pi}
CHUNK = 2048  # problems per stacked pass: keeps every temporary within a few MiB


def stack_problems(problems) -> tuple[np.ndarray, np.ndarray]:
    """Positions (B, N) complex and angles (B, N) (NaN at path points) of same-shape problems.

    Parameters
    ----------
    problems : sequence of Problem
        The same positions are poses in each; no mixed or motion constraints.

    Returns
    -------
    z : ndarray of complex (B, N)
    angles : ndarray (B, N)

    Raises
    ------
    ProblemError
        If the problems differ in size or in which positions are poses, or carry constraints.

    Examples
    --------
    >>> from linkage_lab.problem import Problem
    >>> p = Problem.from_dict({"positions": [{"x": 0, "y": 0, "angle": 0.1}, {"x": 1, "y": 0}]})
    >>> z, a = stack_problems([p, p])
    >>> z.shape, np.isnan(a[0]).tolist()
    ((2, 2), [False, True])
    """
    problems = [validate_problem(p) for p in problems]  # NaN, repeats, ... named as the loader names them
    if not problems:
        return np.zeros((0, 0), complex), np.zeros((0, 0))
    mask = problems[0].pose_mask
    for p in problems:
        if len(p.positions) != len(mask) or not np.array_equal(p.pose_mask, mask):
            raise ProblemError("problems", "differ in shape", "give problems with the same poses and path points")
        if p.motion_constraints or p.mixed_constraints.count:
            raise ProblemError("problems", "carry mixed or motion constraints",
                               "solve constrained problems with synthesize()")
    return np.array([p.z for p in problems]), np.array([p.angles for p in problems], dtype=float)


@dataclass
class BatchResult:
    """Dyads of B problems, stacked. S orientation sets (one per crank sense, 1 with no path points), 4 slots each.

    Attributes
    ----------
    z, angles : ndarray (B, N)
        The problems (angles NaN at path points).
    senses : tuple of str or (None,)
    orientations, modulus : ndarray (B, S, N)
        Orientation of every position in each set (Eq. 16 at path points), and |rhs of Eq. 16|.
    singular_values : ndarray (B, S, 8)
        Of the G-manifold fit (padded with zeros below eight positions, as ``fit_manifold`` does).
    valid : ndarray of bool (B, S, 4)
        Which slots hold a real RR dyad.
    q : ndarray (B, S, 4, 8)
        Unit G-manifold coefficients, problem coordinates, q1 > 0.
    fixed_pivot, moving_pivot : ndarray of complex (B, S, 4)
        Fixed pivot (fixed frame) and moving pivot (moving frame at the coupler point).
    length : ndarray (B, S, 4)
    prismatic : ndarray of int (B, S)
        Solutions with q1 = 0 that were left out.
    family : ndarray of bool (B, S)
        Sets whose poses leave a family of dyads (no dyads chosen).

    Examples
    --------
    >>> from linkage_lab.mechanisms import random_grashof_fourbar, sample_problem
    >>> rng = np.random.default_rng(1)
    >>> problems = [sample_problem(random_grashof_fourbar(rng), 5, 0, rng, pose_indices=range(5)) for _ in range(3)]
    >>> result = solve_batch(*stack_problems(problems))
    >>> result.size, result.valid.shape, [len(result.dyads(i)) >= 2 for i in range(3)]
    (3, (3, 1, 4), [True, True, True])
    """

    z: np.ndarray
    angles: np.ndarray
    senses: tuple
    orientations: np.ndarray
    modulus: np.ndarray
    singular_values: np.ndarray
    valid: np.ndarray
    q: np.ndarray
    fixed_pivot: np.ndarray
    moving_pivot: np.ndarray
    length: np.ndarray
    prismatic: np.ndarray
    family: np.ndarray

    @property
    def size(self) -> int:
        """The number of problems B."""
        return len(self.z)

    def dyads(self, i: int) -> list[tuple[int, "Dyad"]]:
        """Problem ``i``'s dyads as (orientation set, :class:`~linkage_lab.dyads.Dyad`), in slot order.

        Parameters
        ----------
        i : int

        Returns
        -------
        list of (int, Dyad)

        Examples
        --------
        Five exact poses of a crank-rocker: its input dyad is among the four of the one orientation set.

        >>> from linkage_lab.mechanisms import random_grashof_fourbar, sample_problem
        >>> rng = np.random.default_rng(1)
        >>> fb = random_grashof_fourbar(rng)
        >>> found = solve_batch(*stack_problems([sample_problem(fb, 5, 0, rng, pose_indices=range(5))])).dyads(0)
        >>> [s for s, _ in found], min(abs(d.fixed_pivot - fb.input.fixed_pivot) for _, d in found) < 1e-9
        ([0, 0, 0, 0], True)
        """
        out = []
        for s in range(self.valid.shape[1]):
            for k in np.flatnonzero(self.valid[i, s]):
                out.append((s, Dyad("RR", self.q[i, s, k], complex(self.fixed_pivot[i, s, k]),
                                    complex(self.moving_pivot[i, s, k]), float(self.length[i, s, k]))))
        return out

    def evaluate(self, defects: bool = False) -> "BatchEvaluation":
        """Pair the dyads into four-bars and score every circuit, as ``synthesize`` does.

        The pairs are :func:`linkage_lab.pairing.pair_dyads`'s; all circuits of
        all problems are traced and scored in one stacked computation
        (:func:`linkage_lab.metrics.score_circuits`).

        Parameters
        ----------
        defects : bool
            Also find every linkage's circuit, branch and order defects
            (:func:`~linkage_lab.defects.linkage_defects_many`, one stacked
            computation) and rank defect-free linkages first, then by the design
            score of :mod:`linkage_lab.quality`, as ``synthesize``
            does; its best linkage is then the batch's. By default linkages are
            ranked by score alone, which is faster (no motion between positions
            is simulated).

        Returns
        -------
        BatchEvaluation

        Examples
        --------
        Two problems of five exact poses: each one's best linkage meets them, in order.

        >>> from linkage_lab.mechanisms import random_grashof_fourbar, sample_problem
        >>> rng = np.random.default_rng(1)
        >>> problems = [sample_problem(random_grashof_fourbar(rng), 5, 0, rng, pose_indices=range(5)) for _ in range(2)]
        >>> best = solve_batch(*stack_problems(problems)).evaluate(defects=True)
        >>> (best.mean_path_error < 1e-9).tolist(), [d[0].in_order for d in best.defects]
        ([True, True], [True, True])
        """
        return _evaluate(self, defects)


@dataclass
class BatchEvaluation:
    """Best linkage of each problem, by the score of ``synthesize``.

    Attributes
    ----------
    mean_path_error, max_angle_error, score : ndarray (B,)
        Of each problem's best linkage (NaN where no linkage assembles; max angle NaN with no poses).
    linkages : list of list
        Per problem, (dyad a, dyad b, circuit, CircuitErrors, score) of every linkage, best first;
        dyads are indices into :meth:`BatchResult.dyads`.
    defects : list of list, or None
        Per problem, the :class:`~linkage_lab.defects.Defects` of each linkage of ``linkages``
        (same order), with ``evaluate(defects=True)``; None otherwise.

    Examples
    --------
    Five exact poses of a crank-rocker: its own linkage is found, to round-off.

    >>> from linkage_lab.mechanisms import random_grashof_fourbar, sample_problem
    >>> rng = np.random.default_rng(1)
    >>> problems = [sample_problem(random_grashof_fourbar(rng), 5, 0, rng, pose_indices=range(5)) for _ in range(3)]
    >>> best = solve_batch(*stack_problems(problems)).evaluate()
    >>> bool(np.all(best.mean_path_error < 1e-9)), len(best.linkages)
    (True, 3)
    """

    mean_path_error: np.ndarray
    max_angle_error: np.ndarray
    score: np.ndarray
    linkages: list
    defects: list | None = None


# -- the solve -------------------------------------------------------------------------------
def _check_shape(angles: np.ndarray) -> tuple[int, int]:
    pose = ~np.isnan(angles[0])
    if not np.array_equal(~np.isnan(angles), np.broadcast_to(pose, angles.shape)):
        raise ProblemError("angles", "mark different positions as poses across the batch",
                           "stack problems of one shape (stack_problems checks this)")
    m, N = int(pose.sum()), angles.shape[1]
    n = N - m
    if N < 5 or (n > 0 and m < 3):
        raise ProblemError("batch", f"has {m} poses and {n} path points",
                           "solve_batch needs m + n >= 5 with n = 0 or m >= 3 (no mixed constraints); "
                           "use synthesize() for the other cells of Table 1")
    return m, n


def _orientation_set(zl: np.ndarray, angles: np.ndarray, pose: np.ndarray, omega: float):
    """Task curve, MSP and Eq. 16 for a stack of problems in local coordinates: (zeta, modulus, ok) (B, N)."""
    t, _ = chord_parameters(zl)
    T, design = fit_descriptors(zl, omega, t, harmonic_set(zl.shape[1]))
    P = np.einsum("bnk,bk->bn", design, T)  # the task curve at the positions
    e = np.exp(1j * omega * t)  # the crank's turn exp(jωt_i)
    M, rhs, names = eq17_system(e[:, pose], P[:, pose], np.exp(1j * angles[:, pose]))
    z1, z2, z3, ok = msp_from_unknowns(lstsq(M, rhs), names)
    rhs = eq16_rhs(z1[:, None], z2[:, None], z3[:, None], e, P)
    zeta = np.where(pose, np.nan_to_num(angles), np.angle(rhs))
    return zeta, np.abs(rhs), ok


def _solve_chunk(z: np.ndarray, angles: np.ndarray, senses) -> dict:
    B, N = z.shape
    pose = ~np.isnan(angles[0])
    frame = Frame.of(z)  # every problem's own computation coordinates, as synthesize() takes them
    zl = frame.point_in(z)
    zetas, moduli, oks = [], [], []
    for sense in senses:
        if sense is None:
            zetas.append(angles.copy()); moduli.append(np.ones((B, N))); oks.append(np.ones(B, bool))
        else:
            zeta, mod, ok = _orientation_set(zl, angles, pose, SENSE_OMEGA[sense])
            zetas.append(zeta); moduli.append(mod); oks.append(ok)
    zeta = np.stack(zetas, axis=1)  # (B, S, N)
    fit = fit_manifold(manifold_rows(to_quaternion(np.broadcast_to(zl.real[:, None], zeta.shape),
                                                   np.broadcast_to(zl.imag[:, None], zeta.shape), zeta)))
    family = fit.free_directions > 3
    q, ok = intersect_pencils(fit.pencil)
    ok &= ~family[..., None] & np.stack(oks, axis=1)[..., None]
    # RR dyads read off q (dyads.rr_from_q), then back in the problem's coordinates
    fixed, moving, length, rr, real = rr_from_q(q)
    prismatic = (ok & ~rr).sum(-1)
    valid = ok & real & (length >= SHORT_LINK)  # as synthesize drops them (unit-size coordinates)
    fixed, moving, length, qo = frame.rr_out(fixed, moving, length)
    return {"orientations": zeta, "modulus": np.stack(moduli, axis=1), "singular_values": fit.singular_values,
            "valid": valid, "q": qo, "fixed_pivot": fixed, "moving_pivot": moving, "length": length,
            "prismatic": prismatic, "family": family}


def solve_batch(z, angles, senses=("ccw", "cw"), chunk: int = CHUNK) -> BatchResult:
    """Dyads of B problems of one shape, by stacked linear algebra.

    Parameters
    ----------
    z : array of complex (B, N)
        Positions, in path order.
    angles : array (B, N)
        Pose angles, NaN at path points; the same positions must be poses in every problem.
    senses : tuple of str
        Crank senses tried at path points (ignored with no path points).
    chunk : int
        Problems per stacked pass.

    Returns
    -------
    BatchResult

    Examples
    --------
    >>> from linkage_lab.mechanisms import random_grashof_fourbar, sample_problem
    >>> rng = np.random.default_rng(5)
    >>> same = [sample_problem(random_grashof_fourbar(rng), 5, 7, rng, pose_indices=[0, 3, 5, 8, 11])
    ...         for _ in range(50)]
    >>> r = solve_batch(*stack_problems(same))
    >>> r.valid.shape, r.orientations.shape
    ((50, 2, 4), (50, 2, 12))
    """
    z = np.atleast_2d(np.asarray(z, dtype=complex))
    angles = np.atleast_2d(np.asarray(angles, dtype=float))
    if z.shape != angles.shape:
        raise ProblemError("angles", f"have shape {angles.shape}, positions {z.shape}", "give one angle per position")
    if len(z) == 0:
        raise ProblemError("batch", "is empty", "give at least one problem")
    check_arrays(z, angles)  # the loader's rules on every problem at once (linkage_lab.validation)
    m, n = _check_shape(angles)
    if isinstance(senses, str) or not senses or any(x not in SENSE_OMEGA for x in senses):
        raise ProblemError("senses", f"is {senses!r}", "give a tuple of crank senses out of 'ccw' and 'cw'")
    senses = tuple(senses) if n > 0 else (None,)
    parts = [_solve_chunk(z[i:i + chunk], angles[i:i + chunk], senses) for i in range(0, len(z), chunk)]
    stacked = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    return BatchResult(z=z, angles=angles, senses=senses, **stacked)


# -- pairing and scoring --------------------------------------------------------------------------
class _Ranked(NamedTuple):
    """A batch linkage as :func:`linkage_lab.results.rank_key` reads it (a batch gives no MIC: it carries none)."""

    defects: object
    score: float
    quality: object
    mic: tuple = ()


def _evaluate(result: BatchResult, defects: bool = False) -> BatchEvaluation:
    B = result.size
    m = int((~np.isnan(result.angles[0])).sum())
    extent = [task_extent(z) for z in result.z]
    size = Frame.of(result.z).scale  # the RMS radius that synthesize() scores with
    pairs, owner = [], []  # ((input, output), four-bar) of every problem, and its problem
    for i in range(B):
        found = result.dyads(i)
        dyads = [d for _, d in found]
        q = np.array([d.q for d in dyads]).reshape(len(dyads), 8)  # unit
        # as synthesize pairs them (linkage_lab.pairing): every dyad free ("both"), no constraints
        mine = pair_dyads(dyads, [s for s, _ in found], ["both"] * len(dyads), q, m, extent[i]).pairs
        pairs += mine
        owner += [i] * len(mine)
    # every circuit of every problem in one stacked computation, each against its own problem's positions
    errors = score_circuits([fb for _, fb in pairs], result.z[owner], result.angles[owner])
    rows = [(i, ia, ib, ci, fb, errs) for i, ((ia, ib), fb), errs in zip(owner, pairs, errors) for ci in range(len(errs))]
    found = [None] * len(rows)
    if defects and rows:  # each linkage with the errors on every circuit of its four-bar, as synthesize() passes them
        found = linkage_defects_many([(fb, ci, errs) for _, _, _, ci, fb, errs in rows],
                                     size[[r[0] for r in rows]])
    per_problem = [[] for _ in range(B)]
    for (i, ia, ib, ci, fb, errs), d in zip(rows, found):
        e = errs[ci]
        error = score(e, size[i])
        # with defects, ranked as synthesize() ranks by default: defect-free first, then the design score
        quality = None if d is None else assess_fourbar(fb, error, d.transmission_angle, extent[i])
        per_problem[i].append(((ia, ib, ci, e, error), _Ranked(d, error, quality)))
    mean = np.full(B, np.nan)
    angle = np.full(B, np.nan)
    best = np.full(B, np.nan)
    rank_by = "quality" if defects else "error"
    for i, items in enumerate(per_problem):
        items.sort(key=lambda t: rank_key(t[1], rank_by, given=()))  # the shapes handled give no MIC
        if items:
            mean[i] = items[0][0][3].mean_path_error
            mx = items[0][0][3].max_angle_error
            angle[i] = np.nan if mx is None else mx
            best[i] = items[0][0][4]
    return BatchEvaluation(mean, angle, best, [[t[0] for t in items] for items in per_problem],
                           [[t[1].defects for t in items] for items in per_problem] if defects else None)
