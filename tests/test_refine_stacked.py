"""The pure-path fallback's stacked form (issue 16 pt 5): the normal equations formed without J, and the
stacked fallback against the readable one start by start (``refine.path.refine_result``, ``stacked``)."""

import copy
import re

import numpy as np
import pytest

from linkage_lab.least_squares import levenberg_marquardt, lm_stack
from linkage_lab.mechanisms import random_problems
from linkage_lab.refine import Stack
from linkage_lab.refine.budget import TWO_PI
from linkage_lab.refine.fit import fits_of, refine_starts
from linkage_lab.refine.path import refine
from linkage_lab.refine.ranking import ranking
from linkage_lab.synthesis import synthesize


def fallback_fits(n=40, seed=11):
    """The fallback's starts of one pure-path problem of n exact points (every candidate, every set's MSP)."""
    _, p = next(iter(random_problems(0, n, 1, np.random.default_rng(seed))))
    result = synthesize(p, rank_by="error")
    starts = refine_starts(p, result, len(result.linkages), True, True, scored=True)
    fits = [f for _, _, f in fits_of(p, starts, result.frame.scale)]
    assert len(fits) >= 10
    return p, fits


def test_structured_normal_equations_are_those_of_the_jacobian():
    """J^T J and J^T r formed row by row are those of each fit's readable Jacobian (Residuals.jacobian M), at
    the starts and at disturbed points where the assembly, order and travel penalties act."""
    _, fits = fallback_fits()
    rng = np.random.default_rng(0)
    rows = np.arange(len(fits))
    acted = set()
    for disturb in (0.0, 0.05, 0.5):
        X = np.array([f.x + rng.normal(0, disturb, len(f.x)) for f in fits])
        if disturb == 0.5:  # one fit past a whole turn (every step doubled): the travel row acts
            X[0, -(len(fits[0].x) - 11):] = np.abs(X[0, -(len(fits[0].x) - 11):]) * 2 + 0.3
        stack = Stack(fits, structured=True)
        r = stack.residuals(rows, X)
        H, g = stack.normal_equations(rows, X, r)
        compared = 0
        for k, f in enumerate(fits):
            phi = f.model.full(X[k])[10:]
            if np.abs(np.diff(phi)).min() < 1e-12:
                continue  # a step on the order penalty's kink (a start's step clipped to 0): its side is round-off
            compared += 1
            J = f._jacobian(X[k])
            assert np.abs(r[k] - f._residuals(X[k])).max() < 1e-12 * max(1.0, np.abs(r[k]).max())
            ref_H, ref_g = J.T @ J, J.T @ r[k]
            assert np.abs(H[k] - ref_H).max() <= 1e-11 * np.abs(ref_H).max()
            assert np.abs(g[k] - ref_g).max() <= 1e-11 * max(np.abs(ref_g).max(), 1e-300)
            res = f.res
            top, T = 2 * res.N, len(res.theta)
            block = r[k, top:]
            acted |= {name for name, part in (("assembly", block[:T]), ("order", block[T:T + res.N - 1]),
                                              ("travel", block[-1:])) if np.any(part != 0)}
        assert compared >= len(fits) // 3
        phi = np.array([f.model.full(x)[10:] for f, x in zip(fits, X)])
        assert disturb < 0.5 or np.abs(phi[:, -1] - phi[:, 0]).max() > TWO_PI
    assert acted == {"assembly", "order", "travel"}  # every penalty's rows were compared


def test_stacked_structured_iteration_takes_the_readable_steps():
    """lm_stack on the structured stack is levenberg_marquardt fit by fit: the same iterates over the first
    evaluations (to round-off, before the fits' different round-off grows in their flat valleys)."""
    _, fits = fallback_fits()
    # a start with a step clipped to 0 sits on the order penalty's kink: which side round-off puts it on
    # decides its steps (in the readable iteration alone, too); the others are compared
    off_kink = [np.abs(np.diff(f.model.full(f.x)[10:])).min() > 1e-12 for f in fits]
    assert sum(off_kink) >= 10
    moved = 0.0
    for nfev in (2, 4, 8):
        x, *_ = lm_stack(Stack(fits, structured=True), np.array([f.x for f in fits]), nfev)
        for k, f in enumerate(fits):
            if not off_kink[k]:
                continue
            xs, _, _ = levenberg_marquardt(f._residuals, f._jacobian, f.x, nfev)
            assert np.abs(xs - x[k]).max() <= 1e-8 * max(1.0, np.abs(xs).max())
            moved = max(moved, float(np.abs(xs - f.x).max()))
    assert moved > 1e-3


def params(linkage):
    i, o = linkage.fourbar.input, linkage.fourbar.output
    return np.array([i.fixed_pivot, i.moving_pivot, i.length, o.fixed_pivot, o.moving_pivot, o.length])


# (0, 40) problems of the timing set (benchmarks/pure_path.py) whose refinement runs the fallback
FALLBACK = [(11, 0), (11, 1), (19, 0)]


@pytest.mark.parametrize("seed, index", FALLBACK)
def test_stacked_fallback_ends_at_the_linkage_of_the_sequential_one(seed, index):
    """The whole path refinement with the fallback's starts stacked and one by one: the same best linkage
    (to 1e-7 of the points' size), the same score and the same ranking key."""
    p = [q for _, q in random_problems(0, 40, index + 1, np.random.default_rng(seed))][index]
    solve = lambda q, senses, t: synthesize(q, senses=senses, parameters=t, rank_by="error")
    result = synthesize(p, rank_by="error")
    a = refine(p, solve, copy.deepcopy(result), stacked=False)
    b = refine(p, solve, copy.deepcopy(result), stacked=True)
    starts = [int(m.group(1)) for m in (re.match(r"refined (\d+) start", n) for n in a.notes) if m]
    assert max(starts) > 10  # the fallback ran (over many starts)
    size = result.frame.scale
    assert np.abs(params(a.best) - params(b.best)).max() < 1e-7 * size
    assert b.best.score == pytest.approx(a.best.score, rel=1e-6, abs=1e-15)
    key = ranking(p)
    assert key(a.best)[0] == key(b.best)[0]


@pytest.mark.parametrize("P", [3, 20, 50])
def test_damped_steps_solve_each_positive_definite_system_and_flag_the_others(P):
    """lm_stack's solve of the damped normal equations, stacked (below EACH_SOLVE unknowns) or fit by fit
    (dposv, from it on): the solutions of the positive definite systems (against numpy's LU solve), and
    False in ``ok`` exactly for the one that is not positive definite (its neighbours still solved)."""
    from linkage_lab.least_squares import EACH_SOLVE, _damped_steps

    rng = np.random.default_rng(P)
    A = rng.normal(size=(6, 2 * P, P))
    H = A.transpose(0, 2, 1) @ A + 1e-3 * np.eye(P)
    rhs = rng.normal(size=(6, P))
    for indefinite in (None, 2):
        damped = H.copy()
        if indefinite is not None:
            damped[indefinite] -= 2 * np.linalg.eigvalsh(damped[indefinite]).max() * np.eye(P)
        ok = np.ones(6, bool)
        step = _damped_steps(damped, rhs, ok)
        assert ok.tolist() == [k != indefinite for k in range(6)]
        for k in np.flatnonzero(ok):
            ref = np.linalg.solve(damped[k], rhs[k])
            assert np.abs(step[k] - ref).max() <= 1e-9 * np.abs(ref).max()
    assert 3 < EACH_SOLVE <= 20  # the parameters exercise both forms
