"""Refinement finishes the job: exact positions over part of a turn end exact.

Positions sampled exactly from random Grashof crank-rockers whose crank travels
0.5-0.95 of a turn, either sense (:func:`linkage_lab.mechanisms.random_problems`),
cells (3, 5) and (5, 7): a linkage that meets them exists (the source mechanism),
so ``synthesize(..., refine=True, rank_by="error")`` should return first a
defect-free linkage whose path errors and angle errors are all at most 1e-6
(path relative to the positions' RMS radius). Ranked by error: the default
design score (:mod:`linkage_lab.quality`) may put a near-exact linkage with a
better transmission angle before the exact one.

Wide sets (40 problems a cell, about 25 s CPU in all); the measured fractions
on these seeds are 36/40 (3, 5) and 38/40 (5, 7) (``benchmarks/refine_exact.py``
prints them on other seeds too; before the refinement's partial turns and
angle continuation: 11/40 and 25/40).
"""

import numpy as np
import pytest

from linkage_lab.mechanisms import random_problems
from linkage_lab.parameters import turning_angles
from linkage_lab.synthesis import synthesize

EXACT = 1e-6


def ends_exact(result) -> bool:
    """The best linkage meets every position to EXACT (path relative to the RMS radius, angles in radians)."""
    best = result.best
    if best is None:
        return False
    e = best.errors
    angle = e.max_angle_error or 0.0
    return bool(np.max(e.path_errors) / result.frame.scale <= EXACT and angle <= EXACT and best.defects.defect_free)


@pytest.mark.parametrize("m, n, seed", [(3, 5, 1), (5, 7, 2)])
def test_exact_positions_over_part_of_a_turn_end_exact(m, n, seed):
    count = 40
    pairs = list(random_problems(m, n, count, np.random.default_rng(seed), span=(0.5, 0.95)))
    exact = sum(ends_exact(synthesize(p, refine=True, rank_by="error")) for _, p in pairs)
    print(f"({m}, {n}) over 0.5-0.95 of a turn: {exact}/{count} refined to exact")
    assert exact >= 0.9 * count


def test_the_source_mechanism_meets_the_positions():
    """The harness's truth: each problem's source mechanism meets its positions to round-off."""
    from linkage_lab.metrics import circuit_errors

    for fb, p in random_problems(3, 5, 10, np.random.default_rng(1), span=(0.5, 0.95)):
        errs = [circuit_errors(c, p.z, p.angles) for c in fb.circuits()]
        best = min(errs, key=lambda e: e.mean_path_error)
        assert np.max(best.path_errors) < 1e-9 and best.max_angle_error < 1e-9


def test_turning_angles_of_sparse_positions_over_most_of_a_turn():
    """Steps of more than half a turn (8 positions over 0.95 of a turn) keep their sense."""
    rng = np.random.default_rng(3)
    for _ in range(50):
        sense = rng.choice([-1, 1])
        steps = rng.dirichlet(np.ones(7)) * rng.uniform(0.5, 0.95) * 2 * np.pi
        phi = rng.uniform(-5, 5) + sense * np.concatenate([[0.0], np.cumsum(steps)])
        got = turning_angles(np.mod(phi, 2 * np.pi))
        assert got is not None and got[0] == sense
        assert np.allclose(got[1] - got[1][0], phi - phi[0], atol=1e-12)
    assert turning_angles(np.array([0.0, 1.0, 0.5, 2.0])) is None  # neither sense in order within a turn


def rounded(problem, decimals: int):
    """The problem with every coordinate and angle rounded to ``decimals`` (a table of a simulated mechanism)."""
    from dataclasses import replace

    return replace(problem, positions=tuple(
        replace(q, x=round(q.x, decimals), y=round(q.y, decimals),
                angle=None if q.angle is None else round(q.angle, decimals)) for q in problem.positions))


def test_the_precision_of_positions_is_read_from_their_decimals(examples_dir):
    from linkage_lab.io import load_problem
    from linkage_lab.refine.pose import precision

    assert precision(load_problem(examples_dir / "example1.json")) == (0.005, 0.0005)  # 2-3 decimals, angles 3
    _, p = next(random_problems(3, 5, 1, np.random.default_rng(1)))
    assert max(precision(p)) < 1e-14  # computed in floating point: round-off
    assert precision(rounded(p, 3)) == (0.0005, 0.0005)


@pytest.mark.parametrize("m, n, seed", [(3, 5, 1), (5, 7, 2)])
def test_rounded_positions_over_part_of_a_turn_end_within_their_rounding(m, n, seed):
    """Exact positions rounded to three decimals: no linkage meets them to 1e-6; the refined best linkage should
    score no worse than the source mechanism does on them, or than a linkage missing every position by the
    largest rounding (the goal of the search over part of a turn there, refine.pose.met)."""
    from linkage_lab.metrics import circuit_errors
    from linkage_lab.results import score

    count, within = 12, 0
    for fb, p in random_problems(m, n, count, np.random.default_rng(seed), span=(0.5, 0.95)):
        q = rounded(p, 3)
        result = synthesize(q, refine=True, rank_by="error")
        size = result.frame.scale
        truth = min(score(circuit_errors(c, q.z, q.angles), size) for c in fb.circuits())
        assert 1e-6 < truth < 1e-2  # rounded: the source mechanism no longer meets them exactly, but nearly
        goal = max(truth, np.sqrt(2) * 5e-4 / size + 5e-4)
        within += bool(result.best.score <= goal and result.best.defects.defect_free)
    print(f"({m}, {n}) rounded to 3 decimals: {within}/{count} refined to within the rounding or the source")
    assert within >= 0.9 * count


def test_the_tries_over_part_of_a_turn_together_end_as_one_by_one():
    """refine.pose.partial_turns runs most of its tries together (one stacked least squares): it must return what
    the tries one by one return, on noisy positions (every try runs) and exact ones over part of a turn (the
    search stops at the first try that meets them)."""
    from linkage_lab.refine.pose import partial_turns, refine_result

    def solve(q, senses, parameters):
        return synthesize(q, senses=senses, parameters=parameters, rank_by="error")

    noisy = [p for _, p in random_problems(5, 7, 3, np.random.default_rng(19), noise=0.02)]
    exact = [p for _, p in random_problems(3, 5, 3, np.random.default_rng(1), span=(0.5, 0.95))]
    for p in noisy + exact:
        ends = []
        for together in (True, False):
            first = refine_result(p, synthesize(p, rank_by="error"), candidates=2)
            ends.append(partial_turns(p, solve, first, together=together).best)
        a, b = ends
        assert a.defects.defect_free == b.defects.defect_free
        assert abs(a.score - b.score) <= 1e-9 * max(b.score, 1e-6), (a.score, b.score)
        assert np.allclose(a.fourbar.input.fixed_pivot, b.fourbar.input.fixed_pivot, atol=1e-6)
