import os
import sys
from dataclasses import replace

import numpy as np
import pytest

from linkage_lab import load_problem
from linkage_lab.errors import UnderconstrainedError
from linkage_lab.mechanisms import random_grashof_fourbar, random_problems, sample_problem
from linkage_lab.problem import MixedConstraints, MotionConstraint
from linkage_lab.synthesis import classify, synthesize, table1_entry

sys.path.insert(0, os.path.dirname(__file__))
from mic_checks import position_1_direction  # noqa: E402

# the paper's errors (Sec. 6): best linkage must be within 1.25 times each
PAPER = {"example1": (0.0694, 0.0736), "example2": (0.0226, 0.0106),
         "example3": (0.0948, 0.0389), "example4": (0.0026, 0.0005)}


@pytest.mark.parametrize("example", sorted(PAPER))
def test_paper_examples_within_a_quarter_of_the_papers_errors(examples_dir, example):
    result = synthesize(load_problem(examples_dir / f"{example}.json"))
    best = result.best
    path, angle = PAPER[example]
    assert best.mean_path_error <= 1.25 * path
    assert best.max_angle_error <= 1.25 * angle
    # the reported configuration is an assembly of exactly this linkage
    conf = best.configuration
    (f1, f2), (m1, m2) = conf["fixed"], conf["moving"]
    assert abs(abs(m1 - f1) - best.fourbar.input.length) < 1e-9
    assert abs(abs(m2 - f2) - best.fourbar.output.length) < 1e-9


def test_example4_fixed_pivots_lie_on_the_line(examples_dir):
    result = synthesize(load_problem(examples_dir / "example4.json"))
    L = MotionConstraint("fixed_pivot_on_line", through=((-4, 1), (1, 4))).line()
    for d in result.dyads:
        assert d.type == "RR"
        assert abs(L[0] * d.fixed_pivot.real + L[1] * d.fixed_pivot.imag + L[2]) < 1e-9
    assert any("pivot at infinity" in n for n in result.notes)


def test_example3_reproduces_only_with_a_clockwise_crank(examples_dir):
    p = load_problem(examples_dir / "example3.json")
    ccw = synthesize(p, senses=("ccw",)).best
    both = synthesize(p).best
    assert both.mean_path_error <= 1.25 * PAPER["example3"][0]
    assert ccw.mean_path_error > both.mean_path_error


# -- every cell of Table 1 -------------------------------------------------------------
def cell_problem(m, n, seed=7):
    rng = np.random.default_rng(seed)
    fb = random_grashof_fourbar(rng)
    return fb, sample_problem(fb, m, n, rng)


def with_constraints(fb, p, needs):
    mic = MixedConstraints()
    if needs.get("mixed", 0) >= 1:
        A0 = fb.input.fixed_pivot
        mic = replace(mic, fixed_pivot=(A0.real, A0.imag))
    if needs.get("mixed", 0) >= 2:
        from linkage_lab.problem import Crank

        # the source's crank direction at position 1 (its own configuration there, not a guessed orientation)
        mic = replace(mic, crank=Crank(fb.input.length, 0.0, position_1_direction(fb, 0, p.positions[0].z)))
    moc = []
    if needs.get("motion", 0) >= 1:
        f1, f2 = fb.input.fixed_pivot, fb.output.fixed_pivot
        moc.append(MotionConstraint("fixed_pivot_on_line", through=((f1.real, f1.imag), (f2.real, f2.imag))))
    if needs.get("motion", 0) >= 2:
        # the moving pivots lie on the moving-frame line through both of them
        w1, w2 = fb.input.moving_pivot, fb.output.moving_pivot
        moc.append(MotionConstraint("moving_pivot_on_line", through=((w1.real, w1.imag), (w2.real, w2.imag)),
                                    frame="moving"))
    return replace(p, mixed_constraints=mic, motion_constraints=tuple(moc))


CELLS = [(m, n) for m in range(0, 7) for n in range(0, 7)]


@pytest.mark.parametrize("m, n", CELLS)
def test_every_cell_of_table1_is_solved_or_refused_with_what_to_add(m, n):
    fb, p = cell_problem(m, n)
    entry = table1_entry(m, n)
    if entry == "X":
        with pytest.raises(UnderconstrainedError, match="Table 1: X") as exc:
            synthesize(p)
        assert exc.value.needs and "add" in str(exc.value)
        return
    needs = {}
    try:
        classify(p)
    except UnderconstrainedError as exc:
        needs = exc.needs
        assert entry != "FD" or needs == {"motion": 1}
        for kind, word in (("mixed", "mixed constraint"), ("motion", "motion constraint")):
            if kind in needs:
                assert f"add {needs[kind]} {word}" in str(exc)
        p = with_constraints(fb, p, needs)
    # the cells that need constraints are exactly those Table 1 (and the notes) name
    expected_mixed = {"1 MIC": 1, "2 MIC": 2, "2 MIC*": 2}.get(entry, 0)
    expected_motion = {"1 MOC": 1, "2 MOC": 2}.get(entry, 0) + (1 if (m, n) in {(2, 2), (1, 3)} else 0)
    assert needs.get("mixed", 0) == expected_mixed
    assert needs.get("motion", 0) == expected_motion
    result = synthesize(p)
    assert result.linkages, result.notes
    for c in p.motion_constraints:  # every dyad meets the motion constraints
        L = c.line()
        for d in result.dyads:
            point = d.fixed_pivot if c.type.startswith("fixed") else d.moving_pivot
            assert abs(L[0] * point.real + L[1] * point.imag + L[2]) < 1e-8
    size = np.sqrt(np.mean(np.abs(p.z - p.z.mean()) ** 2))
    if p.mixed_constraints.crank is not None:  # a crank MIC fixes the configuration at position 1 as well
        crank = p.mixed_constraints.crank
        pin = result.best.configuration["moving"][0] - result.best.fourbar.input.fixed_pivot
        assert "crank" in result.best.mic
        assert abs(pin - crank.length * np.exp(1j * (crank.theta1 + crank.phi0))) < 1e-9 * size
    elif m + n >= 5:  # four positions (with constraints) leave the orientation of points rough
        assert result.best.mean_path_error < 0.1 * size


@pytest.mark.parametrize("m, n", [(1, 4), (1, 5), (1, 6)])
def test_cells_with_a_crank_mic_meet_the_source_exactly(m, n):
    """The cells of Table 1 with two MIC, the fixed pivot and the crank of the source mechanism (its length and
    direction at position 1, read off its own configuration there): the input dyad is fixed but for position 1's
    orientation, which the pose fixes (input_link.first_orientations), and at every path point it reaches the
    coupler at one of two orientations, the choice that lets an output dyad fit every position taken
    (input_link.fitting_orientations). Ranked by the errors, the best linkage meets the source's positions,
    position 1 with its crank at the MIC. Measured over these 12 sources a cell: 12 of 12 exact (before
    first_orientations and fitting_orientations, the best was 0.007-0.24 of the size off, none exact for
    (1, 5) and (1, 6) but one)."""
    exact = 0
    for seed in range(7, 19):
        fb, p = cell_problem(m, n, seed)
        with pytest.raises(UnderconstrainedError) as exc:
            classify(p)
        p = with_constraints(fb, p, exc.value.needs)
        assert p.mixed_constraints.crank is not None and p.mixed_constraints.fixed_pivot is not None
        size = np.sqrt(np.mean(np.abs(p.z - p.z.mean()) ** 2))
        best = synthesize(p, rank_by="error").best
        assert set(best.mic) == {"fixed_pivot", "crank"}
        exact += best.mean_path_error < 1e-9 * size and best.max_angle_error < 1e-9
    assert exact >= 11, exact


def test_two_poses_and_four_points_message_names_the_mic():
    _, p = cell_problem(2, 4)
    with pytest.raises(UnderconstrainedError) as exc:
        synthesize(p)
    msg = str(exc.value)
    assert msg.startswith("2 poses and 4 path points: add 1 mixed constraint")
    assert "fixed pivot" in msg and "crank" in msg and "coupler" in msg


# -- seeded random mechanisms (acceptance figures) ------------------------------------
RANDOM_CASES = [(5, 0, False), (3, 5, False), (5, 7, False), (2, 4, True)]


def run_random(m, n, fixed_pivot, count, seed=1234):
    failures, path, angle, rel = 0, [], [], []
    for _, p in random_problems(m, n, count, np.random.default_rng(seed), fixed_pivot_mic=fixed_pivot):
        result = synthesize(p)
        if not result.linkages:
            failures += 1
            continue
        best = result.best
        path.append(best.mean_path_error)
        angle.append(best.max_angle_error or 0.0)
        z = p.z
        rel.append(best.mean_path_error / abs(complex(np.ptp(z.real), np.ptp(z.imag))))
    return failures, np.median(path), np.median(angle), np.median(rel)


@pytest.mark.parametrize("m, n, fixed_pivot", RANDOM_CASES)
def test_random_grashof_fourbars_are_synthesized(m, n, fixed_pivot):
    count = 40
    failures, path, angle, _ = run_random(m, n, fixed_pivot, count)
    print(f"(m, n) = ({m}, {n}){' + fixed pivot' if fixed_pivot else ''}: {failures}/{count} without linkage, "
          f"median mean path error {path:.2e}, median max angle error {angle:.2e}")
    assert failures <= 0.05 * count
    if m + n == 5:
        assert path < 1e-8 and angle < 1e-8  # five exact poses: Burmester's exact solution
    else:
        assert path < 0.02 and angle < 0.03


@pytest.mark.parametrize("n", [9, 12])
def test_random_pure_path_synthesis(n):
    count = 20
    failures, path, _, rel = run_random(0, n, False, count)
    print(f"(0, {n}): {failures}/{count} without linkage, median mean path error {path:.2e} "
          f"({rel:.2e} of the bounding-box diagonal)")
    assert failures <= 0.05 * count
    assert rel < 0.01
