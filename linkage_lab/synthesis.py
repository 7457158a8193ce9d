"""Unified path, motion and mixed synthesis: Algorithm 1 over every cell of Table 1.

For m poses and n path points:

1. :func:`classify` reads the problem's cell of Table 1 and refuses it, naming
   what to add, when it cannot be solved;
2. for each sense of the crank along the input order, a Fourier task curve is
   fitted through all m + n positions (Eqs. 18-23) and the MSP z1, z2, z3 are
   found from the poses and MIC (Eq. 17), or, with no poses, by making
   |P + z2 + z3 exp(jωt)| constant (pure path synthesis);
3. every path point gets the orientation of Eq. 16, so all m + n positions are
   poses; with no path points the poses are used as given. With a MIC, the
   input dyads that carry it (:mod:`linkage_lab.input_link`) are made here, and
   each also gives the orientations at which it reaches every path point;
4. the poses' planar quaternions (Eqs. 26-29) give the G-manifold fit (Eqs.
   30-41) with the MOC as hard constraints, whose pencil meets the quadrics of
   Eq. 42 in up to four dyads (RR, PR, RP): one fit with every MOC, or one for
   each dyad with the MOC that bind it (``applies_to``, :func:`fitted_roles`);
5. dyads of one orientation set are paired into four-bars (an input dyad that
   carries the MIC with the fitted ones; no pair sharing a pivot), each circuit
   is traced and scored with the paper's errors, and the linkages are ranked:
   defect-free first, then keeping every given MIC, then by the design score
   (:mod:`linkage_lab.quality`) or the errors alone (``rank_by``,
   :func:`linkage_lab.results.rank_key`).

The whole computation runs in coordinates centred on the positions and scaled
to unit RMS radius, so the answer does not depend on where the problem sits.
"""

from __future__ import annotations

import cmath
from dataclasses import replace

import numpy as np

from .defects import linkage_defects_many
from .dyads import Dyad, dyad_from_q, meets_constraint, motion_constraint_rows
from .errors import ProblemError, UnderconstrainedError
from .fourbar import FourBar
from .fourier import fit_task_curve
from .gmanifold import ManifoldFit, fit_manifold, manifold_rows, pencil_points
from .input_link import carried_mic, given_mic, mic_dyads
from .lost_mic import note_lost_mic
from .metrics import frozen_record, score_circuits
from .pairing import pair_dyads
from .orientation import path_msp, solve_msp
from .problem import DYAD_TYPES, MixedConstraints, MotionConstraint, Position, Problem, validate_problem  # noqa: F401
from .quality import SHORT_LINK, assess_fourbar, task_extent
from .quaternion import to_quaternion
from .reach import fitting_orientations, reach_modulus, reaching_orientations
from .refine import refine_problem
from .refine.ranking import better_on_both, ranked, rejoin
from .straight_line import straight_line_task
from .results import (RANK_BY, Case, Frame, Linkage, OrientationSet, SynthesisResult, plural, rank_linkages,
                      score)

__all__ = ["SENSES", "RANK_BY", "table1_entry", "classify", "fitted_roles", "synthesize", "Case", "Frame",
           "OrientationSet", "Linkage", "SynthesisResult"]

SENSES = {"ccw": 2 * np.pi, "cw": -2 * np.pi}
MIC_NAMES = {"coupler": "coupler (r, alpha, delta)", "fixed_pivot": "fixed pivot", "crank": "crank (length, theta1, phi0)"}
MOC_HINT = "fixed_pivot_on_line, fixed_pivot_at, moving_pivot_on_line or moving_pivot_at"


def _cell_name(m: int, n: int) -> str:
    return f"{plural(m, 'pose')} and {plural(n, 'path point')}"


def table1_entry(m: int, n: int) -> str:
    """The entry of the paper's Table 1 for m poses and n path points.

    Parameters
    ----------
    m, n : int
        Poses and path points.

    Returns
    -------
    str
        "X" (unsolvable), "FD" (fully determined), "k MIC" / "k MOC" (that many
        mixed or motion constraints needed); "*": at the four-position limit.

    Examples
    --------
    >>> [table1_entry(2, 4), table1_entry(1, 3), table1_entry(3, 0), table1_entry(0, 4), table1_entry(2, 1)]
    ['1 MIC', '2 MIC*', '2 MOC', 'FD*', 'X']
    """
    if m == 0:
        return "X" if n < 4 else ("FD*" if n == 4 else "FD")
    if m == 1:
        return "X" if n < 3 else ("2 MIC*" if n == 3 else "2 MIC")
    if m == 2:
        return "X" if n < 2 else "1 MIC"
    if m == 3 and n < 2:
        return "2 MOC" if n == 0 else "1 MOC"
    if m == 4 and n == 0:
        return "1 MOC"
    return "FD"


def classify(problem: Problem) -> Case:
    """Place the problem in Table 1, or refuse it with what would make it solvable.

    Parameters
    ----------
    problem : Problem

    Returns
    -------
    Case
        Its cell, how constrained the MSP and the G-manifold fit are, and the
        constraints given.

    Raises
    ------
    UnderconstrainedError
        For a cell marked X, or when MIC or MOC are missing. The message names
        every missing constraint; ``needs`` counts them.

    Examples
    --------
    >>> p = Problem.from_dict({"positions": [{"x": 0, "y": 0, "angle": 0}] + [{"x": i, "y": i * i} for i in (1, 2, 3)]
    ...                        + [{"x": 5, "y": 1, "angle": 1}, {"x": 6, "y": 0}]})
    >>> classify(p)
    Traceback (most recent call last):
    ...
    linkage_lab.errors.UnderconstrainedError: 2 poses and 4 path points: add 1 mixed constraint (coupler (r, alpha, delta), fixed pivot or crank (length, theta1, phi0)) (Table 1: 1 MIC)
    """
    m, n = problem.m, problem.n
    N = m + n
    entry = table1_entry(m, n)
    if m == 0 and n < 4:
        raise UnderconstrainedError(
            f"{_cell_name(m, n)}: pure path synthesis needs at least 4 path points (Table 1: X); "
            f"add {4 - n} path point(s)",
            m, n, {"positions": 4 - n})
    if n > 0 and N < 4:
        raise UnderconstrainedError(
            f"{_cell_name(m, n)}: a Fourier task curve needs at least 4 positions (Table 1: X); "
            f"add {4 - N} pose(s) or path point(s)",
            m, n, {"positions": 4 - N})
    if n == 0 and m < 3:
        raise UnderconstrainedError(
            f"{_cell_name(m, n)}: poses alone need at least 3 poses, and 5 conditions with motion constraints "
            "(Table 1: X); "
            "add poses, or path points to make at least 4 positions", m, n, {"positions": 3 - m})
    mic = problem.mixed_constraints
    c = problem.motion_rows
    needs: dict[str, int] = {}
    parts = []
    if m > 0 and n > 0:
        unknown = 3 - mic.count
        if m < unknown:
            needs["mixed"] = unknown - m
            missing = [MIC_NAMES[k] for k, v in (("coupler", mic.coupler), ("fixed_pivot", mic.fixed_pivot),
                                                  ("crank", mic.crank)) if v is None]
            parts.append(f"add {plural(unknown - m, 'mixed constraint')} ({', '.join(missing[:-1])} or {missing[-1]})"
                         if len(missing) > 1 else f"add the {missing[0]} mixed constraint")
        msp = "over-constrained" if m > unknown else "fully constrained"
    else:
        msp = "path" if m == 0 else "none"
    fitted = N if m > 0 or N >= 5 else 2 * N - 1  # pure path at n = 4 adds task-curve samples
    roles = fitted_roles(problem)
    rows = {role: sum(k.rows for k in problem.motion_constraints if role == "both" or k.binds(role)) for role in roles}
    short = {role: 5 - fitted - r for role, r in rows.items() if fitted + r < 5}
    if short:
        needs["motion"] = max(short.values())
        if roles == ("both",):
            parts.append(f"add {plural(short['both'], 'motion constraint')} ({MOC_HINT}): "
                         f"the G-manifold fit needs 5 conditions and has {fitted + rows['both']}")
        for role, k in short.items():
            if role != "both":
                parts.append(f"add {plural(k, 'motion constraint')} binding the {role} dyad ({MOC_HINT}, "
                             f"with \"applies_to\": \"{role}\" or \"both\"): its G-manifold fit needs 5 conditions "
                             f"and has {fitted + rows[role]}")
    if parts:
        raise UnderconstrainedError(f"{_cell_name(m, n)}: " + " and ".join(parts) + f" (Table 1: {entry})", m, n, needs)
    for role, r in rows.items():
        if r > 5:
            on = "" if role == "both" else f" on the {role} dyad"
            raise ProblemError("motion_constraints", f"impose {r} conditions{on}",
                               f"use at most 5{' on a dyad' if on else ''}: more leave no dyad to fit")
    motion = "over-constrained" if fitted + min(rows.values()) > 5 else "fully constrained"
    return Case(m, n, entry, msp, motion, mic.count, c)


def fitted_roles(problem: Problem) -> tuple[str, ...]:
    """The G-manifold fits a problem needs, by the dyads their constraints bind.

    ("both",) when every motion constraint binds both dyads and no MIC is given:
    one fit, any two of its dyads a four-bar (the paper). With a MIC the input
    dyad is the MIC's (:mod:`linkage_lab.input_link`): only the output is fitted,
    with the constraints that bind it. Otherwise ("input", "output"): each dyad
    from the problem solved with the constraints that bind it.

    Parameters
    ----------
    problem : Problem

    Returns
    -------
    tuple of str
        Out of "both", "input", "output".

    Examples
    --------
    >>> line = MotionConstraint("fixed_pivot_on_line", through=((0.0, 0.0), (1.0, 0.0)))
    >>> at = MotionConstraint("fixed_pivot_at", point=(0.0, 1.0), applies_to="input")
    >>> p = Problem((Position(0.0, 0.0, 0.0),), motion_constraints=(line,))
    >>> fitted_roles(p), fitted_roles(replace(p, motion_constraints=(line, at)))
    (('both',), ('input', 'output'))
    """
    if problem.mixed_constraints.count:
        return ("output",)
    if all(c.applies_to == "both" for c in problem.motion_constraints):
        return ("both",)
    return ("input", "output")


def _poses(problem: Problem, sense: str | None, mic: MixedConstraints, notes: list[str], t=None):
    """Orientation sets: (sense, curve, msp, orientations, modulus, fit poses) for one sense."""
    z = problem.z
    if problem.n == 0:
        return [(None, None, None, problem.angles, np.ones(len(z)), z, problem.angles)]
    curve = fit_task_curve(z, SENSES[sense], t=t)
    pose = np.flatnonzero(problem.pose_mask)
    msps = path_msp(curve, mic) if problem.m == 0 else [solve_msp(curve, pose, problem.angles[pose], mic)]
    out = []
    for msp in msps:
        zeta, modulus = msp.orientation(curve, curve.t)
        zeta[pose] = problem.angles[pose]  # the given angles at the poses
        fit_z, fit_zeta = z, zeta
        if problem.m == 0 and len(z) < 5:
            # pure path synthesis at n = 4: add task-curve samples between the points
            tm = (curve.t[:-1] + curve.t[1:]) / 2
            zm, _ = msp.orientation(curve, tm)
            fit_z = np.concatenate([z, curve(tm)])
            fit_zeta = np.concatenate([zeta, zm])
        out.append((sense, curve, msp, zeta, modulus, fit_z, fit_zeta))
    return out


def _dyads_of_set(fit: ManifoldFit, problem: Problem, notes: list[str], label: str,
                  constraints: tuple[MotionConstraint, ...] | None = None, types=DYAD_TYPES) -> list[Dyad]:
    """The real dyads of a fit's pencil that meet ``constraints`` (default: every MOC) and are of ``types``."""
    constraints = problem.motion_constraints if constraints is None else constraints
    if fit.free_directions > 3:
        angles = problem.angles[problem.pose_mask]
        if problem.n == 0 and np.ptp(angles) <= 1e-9:
            why = "all poses have the same angle: the coupler only translates, so every dyad of a family fits"
        else:
            why = "repeated or degenerate positions: fewer independent poses than the fit needs"
        notes.append(f"{label}: the poses leave a {fit.free_directions - 1}-parameter family of dyads "
                     f"({why}); no dyads were chosen from it")
        return []
    dyads, spurious, unreal, excluded = [], 0, 0, {}
    roots = pencil_points(fit.pencil)
    if not roots:
        notes.append(f"{label}: the fitted pencil meets the two quadrics of Eq. 42 in no real point "
                     "(every solution is complex): these poses admit no real dyad")
    for q in roots:
        d = dyad_from_q(q)
        if d is None:
            unreal += 1
            continue
        if d.type != "RR" and constraints and not all(meets_constraint(d, c, 1e-6) for c in constraints):
            spurious += 1
            continue
        if d.type == "RR" and d.length < SHORT_LINK:
            unreal += 1
            continue
        if d.type not in types:
            excluded[d.type] = excluded.get(d.type, 0) + 1
            continue
        dyads.append(d)
    if spurious:
        verb = "meets" if spurious == 1 else "meet"
        notes.append(f"{label}: dropped {plural(spurious, 'prismatic dyad')} that {verb} the motion constraint only "
                     "with a pivot at infinity")
    if unreal:
        verb = "is" if unreal == 1 else "are"
        notes.append(f"{label}: dropped {plural(unreal, 'solution')} of Eq. 42 that {verb} no real dyad "
                     "(negative squared length or zero-length link)")
    for kind, k in excluded.items():
        notes.append(f"{label}: dropped {plural(k, kind + ' dyad')} (not among the problem's dyad_types)")
    if len(dyads) < 2:
        return dyads
    view = _key_view(problem.z)
    return sorted(dyads, key=lambda d: _dyad_key(d, problem.z, view))


def _key_view(z: np.ndarray) -> tuple[complex, complex]:
    """Position 1 and the turn exp(-j arg(z2 - z1)) that puts the first chord on the x axis."""
    z0 = complex(z[0])
    return z0, (cmath.exp(-1j * cmath.phase(complex(z[1]) - z0)) if len(z) > 1 else 1.0)


def _dyad_key(d: Dyad, z: np.ndarray, view: tuple[complex, complex] | None = None) -> tuple:
    """A sort key of a dyad (in the computation's unit-size coordinates) that no rotation,
    translation or scaling of the problem changes: fixed-frame points are seen from
    position 1 with the first chord as x axis; moving-frame points are invariant already.
    The roots of Eq. 42 come in an order that depends on the coordinates; this fixes it.
    ``view``: :func:`_key_view` of z, if already at hand."""
    z0, turn = _key_view(z) if view is None else view
    if d.type == "RR":
        a, b = (d.fixed_pivot - z0) * turn, d.moving_pivot
    elif d.type == "PR":  # the line's normal up to sign (squared) and distance from position 1
        L1, L2, L3 = d.line
        a, b = (complex(L1, L2) * turn) ** 2, complex(abs(L1 * z0.real + L2 * z0.imag + L3), 0) + d.moving_pivot
    else:
        M1, M2, _ = d.line
        a, b = (d.fixed_pivot - z0) * turn, complex(M1, M2) ** 2
    return _TYPE_ORDER[d.type], round(a.real, 6), round(a.imag, 6), round(b.real, 6), round(b.imag, 6)


_TYPE_ORDER = {"RR": 0, "PR": 1, "RP": 2}


def _check_independent(C: np.ndarray, problem: Problem, role: str = "both") -> None:
    """Refuse motion constraints on one dyad (``role``) that repeat or imply each other (fewer conditions
    than counted); ``C``: the rows of those that bind it, in order."""
    if len(C) < 2:
        return
    Cn = C / np.linalg.norm(C, axis=1, keepdims=True)
    for k in range(2, len(Cn) + 1):
        s = np.linalg.svd(Cn[:k], compute_uv=False)
        if s[-1] <= 1e-9 * s[0]:
            index = [i for i, c in enumerate(problem.motion_constraints) if role == "both" or c.binds(role)]
            rows = np.cumsum([problem.motion_constraints[i].rows for i in index])
            j = index[int(np.searchsorted(rows, k))]
            raise ProblemError(f"motion_constraints[{j}]", "repeats or follows from the constraints before it "
                               "(its conditions are linearly dependent on theirs)",
                               "remove it, or give a constraint that adds a new condition")


def _configuration(fb: FourBar, point: complex, zeta: float) -> dict:
    """:meth:`FourBar.pivots` at a configuration already solved: coupler point and angle."""
    rot = cmath.exp(1j * float(zeta))  # np.exp's value to the last bit, without numpy's scalar overhead
    out = fb.output
    moving_out = point + rot * out.moving_pivot if out.moving_pivot is not None else None
    return {"fixed": (fb.input.fixed_pivot, out.fixed_pivot),
            "moving": (point + rot * fb.input.moving_pivot, moving_out), "point": point, "angle": zeta}


def synthesize(problem: Problem, refine: bool = False, senses=("ccw", "cw"), parameters=None,
               rank_by: str = "quality") -> SynthesisResult:
    """Solve an m-pose, n-path-point problem (Algorithm 1).

    Parameters
    ----------
    problem : Problem
        From :func:`linkage_lab.load_problem` or :meth:`Problem.from_dict`.
    refine : bool
        Re-parametrize from the best linkage's crank angles and refine the best
        candidates by nonlinear least squares (:mod:`linkage_lab.refine`).
    senses : tuple of str
        Crank senses to try along the input order: "ccw" (ω = 2π) and/or "cw".
    parameters : dict, optional
        Task-curve parameters t_i of the positions for a sense (``{"ccw": t}``);
        chord length by default.
    rank_by : str
        "quality" (default): defect-free linkages first, then those keeping
        every given MIC, then by the design score of :mod:`linkage_lab.quality`
        (errors, worst transmission angle, size); "error": the same tiers, then
        by the paper's errors alone.

    Returns
    -------
    SynthesisResult

    Raises
    ------
    UnderconstrainedError
        The problem's cell of Table 1 needs more constraints (the message says which).

    Notes
    -----
    With a MIC, every linkage's input dyad is built to carry it (the MSP's own
    dyad, or the dyad fitted to the positions with the MIC held,
    :mod:`linkage_lab.input_link`), paired with the G-manifold dyads fitted with
    the motion constraints that bind the output, at the orientations of the
    MSP and at those at which the input dyad reaches every path point
    (:mod:`linkage_lab.reach`). The fixed pivot, the crank's length and the
    coupler MIC hold exactly; the crank's direction at position 1 holds where
    the linkage's circuit reaches it (``Linkage.mic`` says which MIC each
    keeps, and the ranking puts those keeping every given MIC first among the
    defect-free). Without one, a motion
    constraint that binds one dyad only (``applies_to``) gives that dyad's fit,
    the other dyad coming from the fit with the constraints that bind it
    (:func:`fitted_roles`). Two dyads sharing a pivot or any link shorter than
    ``SHORT_LINK`` of the task's extent make no linkage, nor do dyads outside
    the problem's ``dyad_types`` or linkages larger than its ``max_size``.

    Examples
    --------
    >>> from linkage_lab import load_problem
    >>> result = synthesize(load_problem("data/examples/example3.json"))
    >>> result.best.mic, result.best.fourbar.input.fixed_pivot
    (('fixed_pivot',), (1+3j))
    """
    if rank_by not in RANK_BY:
        raise ProblemError("rank_by", f"is {rank_by!r}", "give 'quality' (design score) or 'error' (the paper's errors)")
    if refine:
        # the refinement seeks accuracy: it compares solves and linkages by their errors; the result is then
        # ranked as asked
        unrefined = synthesize(problem, senses=senses, parameters=parameters, rank_by="error")
        design_best = (ranked(list(unrefined.linkages), problem, unrefined.frame, [], rank_by)[0]
                       if unrefined.linkages else None)
        result = refine_problem(problem, lambda p, s, t: synthesize(p, senses=s, parameters=t, rank_by="error"),
                                unrefined)
        result.linkages = ranked(result.linkages, problem, result.frame, result.notes, rank_by)
        # the refinement compares by error alone; where that dropped an algebraic linkage better than the refined
        # best by both the design score and the errors, it rejoins (the refined best is never worse on both)
        if (design_best is not None and result.linkages
                and better_on_both(design_best, result.best, given_mic(problem.mixed_constraints))
                and rejoin(result, design_best, unrefined)):
            result.linkages = ranked(result.linkages, problem, result.frame, result.notes, rank_by)
            if result.best.fourbar is design_best.fourbar:
                result.notes.append("the algebraic best is kept unrefined: it is better than the refined best "
                                    "by the design score and by the errors")
        result.rank_by = rank_by
        if result.linkages:  # the refinement found what the algebra did not (collinear points)
            result.notes = [n for n in result.notes if not n.startswith("no linkage:")]
        return note_lost_mic(result)
    validate_problem(problem)  # a hand-built Problem gets the loader's checks (NaN, repeats, ...)
    if isinstance(senses, str) or not senses or any(s not in SENSES for s in senses):
        raise ProblemError("senses", f"is {senses!r}", "give a tuple of crank senses out of 'ccw' and 'cw'")
    case = classify(problem)
    frame = Frame.of(problem.z)
    local = frame.problem_in(problem)
    roles = fitted_roles(problem)
    bound = {role: tuple(c for c in local.motion_constraints if role == "both" or c.binds(role)) for role in roles}
    rows = {role: motion_constraint_rows(cs) for role, cs in bound.items()}
    for role in roles:
        _check_independent(rows[role], problem, role)
    mic = given_mic(problem.mixed_constraints)
    types = problem.dyad_types or DYAD_TYPES
    notes: list[str] = []
    sets: list[OrientationSet] = []
    dyads: list[Dyad] = []
    local_q: list[np.ndarray] = []  # unit q in the computation's coordinates: scale-free comparisons
    dyad_sets: list[int] = []
    dyad_roles: list[str] = []
    linkages: list[Linkage] = []
    z, angles = problem.z, problem.angles
    size = frame.scale
    extent = task_extent(z)

    def add(d: Dyad, k: int, role: str) -> None:
        dyads.append(frame.dyad_out(d))
        local_q.append(d.q / np.linalg.norm(d.q))
        dyad_sets.append(k)
        dyad_roles.append(role)

    sense_list = senses if problem.n > 0 else (None,)
    for sense in sense_list:
        try:
            prepared = _poses(local, sense, local.mixed_constraints, notes, (parameters or {}).get(sense))
        except UnderconstrainedError as exc:
            notes.append(f"{sense}: {exc}")
            continue
        for s_, curve, msp, zeta, modulus, fit_z, fit_zeta in prepared:
            label = f"orientation set {len(sets)}" + (f" ({s_})" if s_ else "")
            held = []
            if mic:
                on_input = [c for c in local.motion_constraints if c.binds("input")]
                held = [d for d in mic_dyads(msp, local.mixed_constraints, local.z, zeta, local.pose_mask, on_input)
                        if all(meets_constraint(d, c, 1e-6) for c in on_input)]
                if not held:
                    notes.append(f"{label}: no input dyad carries the mixed constraints"
                                 + (" and meets the motion constraints that bind the input (give them "
                                    "\"applies_to\": \"output\")" if any(c.binds("input") for c in
                                                                         local.motion_constraints) else ""))
            # With a MIC, each input dyad that carries it also gives a set of its own: the orientations at
            # which it reaches every path point (Eq. 16 met exactly by it), the other dyad fitted to those.
            variants = [(held, zeta, modulus, fit_z, fit_zeta, False)]
            # Of the two orientations at each path point the one nearer Eq. 16's is taken, and the choice at
            # which an output dyad fits every position best as well (with five positions, every choice).
            crank_pin = local.mixed_constraints.z3  # the crank MIC: the input's pin at position 1 is A0 - z3
            known = local.pose_mask.copy()
            known[0] |= crank_pin is not None
            for d in held if problem.n else ():
                zd, md = reaching_orientations(d, local.z, zeta, local.pose_mask,
                                               None if crank_pin is None else d.fixed_pivot - crank_pin)
                variants.append(([d], zd, md, local.z, zd, True))
                for zf in fitting_orientations(d, local.z, zd, known, rows[roles[-1]],
                                               None if s_ is None else int(np.sign(SENSES[s_]))):
                    variants.append(([d], zf, reach_modulus(d, local.z, zf), local.z, zf, True))
            for k_held, k_zeta, k_modulus, k_z, k_fit_zeta, reached in variants:
                k = len(sets)
                label = f"orientation set {k}" + (f" ({s_})" if s_ else "")
                A = manifold_rows(to_quaternion(k_z.real, k_z.imag, k_fit_zeta))
                fits = {role: fit_manifold(A, rows[role]) for role in roles}
                sets.append(OrientationSet(s_, curve, msp, k_zeta, k_modulus, fits[roles[-1]],
                                           len(dyads) if reached else None))
                for d in k_held:
                    add(d, k, "mic")
                for role in roles:
                    for d in _dyads_of_set(fits[role], local, notes,
                                           label + ("" if role == "both" else f", {role} dyads"), bound[role], types):
                        add(d, k, role)
    # Dyads of one set were fitted to the same poses; with m >= 1 the given poses fix the moving frame for
    # every set, so dyads of different senses may be paired as well (linkage_lab.pairing). The repeated-root
    # test compares the unit q where the problem has unit size.
    found = pair_dyads(dyads, dyad_sets, dyad_roles, np.array(local_q), problem.m, extent, problem.max_size)
    for a, b, free in found.prismatic:
        notes.append(f"dyads {a} and {b} are both prismatic: no crank-driven four-bar" if free else
                     f"dyad {a} binds the input but is prismatic: no crank-driven four-bar with it")
    if found.degenerate:
        notes.append(f"dropped {plural(found.degenerate, 'pair')} of dyads that share a pivot or have a link shorter "
                     f"than {SHORT_LINK:g} of the task's extent: no four-bar")
    if found.oversized:
        notes.append(f"dropped {plural(found.oversized, 'linkage')} larger than max_size = {problem.max_size:g} "
                     "times the task's extent")
    # every circuit of every pair is traced and scored in one stacked computation; with a crank MIC (every
    # input dyad carries it) position 1 is read where the crank points at its direction, in the same pass
    pairs = found.pairs
    crank = problem.mixed_constraints.crank
    scored = []  # (dyads, four-bar, circuit, errors on each of its circuits)
    for ((ia, ib), fb), errs in zip(pairs, score_circuits([fb for _, fb in pairs], z, angles,
                                                          None if crank is None else crank.theta1 + crank.phi0)):
        scored += [((ia, ib), fb, ci, errs) for ci in range(len(errs))]
    defects = linkage_defects_many([(fb, ci, errs) for _, fb, ci, errs in scored], size)
    for ((ia, ib), fb, ci, errs), d in zip(scored, defects):
        err = errs[ci]
        conf = _configuration(fb, err.points[0], err.angles[0])
        error = score(err, size)
        linkages.append(frozen_record(Linkage, dyads=(ia, ib), orientation_set=dyad_sets[ia], fourbar=fb, circuit=ci,
                                       errors=err, grashof=fb.grashof(), configuration=conf, score=error,
                                       defects=d, refined=False,
                                       quality=assess_fourbar(fb, error, d.transmission_angle, extent),
                                       mic=carried_mic(fb.input, problem.mixed_constraints, 1e-9 * size,
                                                       conf["moving"][0]) if dyad_roles[ia] == "mic" else ()))
    linkages = rank_linkages(linkages, problem, frame, notes, rank_by, extent)
    if not linkages and straight_line_task(problem):
        # the algebra has nothing to offer a straight line (six points: no input link at all); the
        # refinement's straight-line start has (refine.path.straight_line)
        notes.append(f"no linkage: {plural(len(dyads), 'real dyad')} found; the points are collinear, a "
                     "straight-line task: solve with refine=True (--refine), which starts from Hoekens' "
                     "straight-line linkage placed on their segment")
    elif not linkages:
        notes.append(f"no linkage: {plural(len(dyads), 'real dyad')} found, and no two of them assemble "
                     "into a four-bar; add positions or change the constraints")
    return note_lost_mic(SynthesisResult(problem, case, sets, dyads, dyad_sets, linkages, notes, frame,
                                         dyad_roles=dyad_roles, rank_by=rank_by))
