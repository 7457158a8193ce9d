"""The batch's checks on stacked arrays are the problem's checks, problem by problem.

linkage_lab.validation holds the rules once: check_problem (through validate_problem) applies them to one
Problem, check_arrays to the stacked arrays of solve_batch, where the rules on where positions lie
(spread_faults) run on every row at once. On good and bad stacks alike, the arrays are refused exactly when
one of their problems is, the first such problem is named, and the fault named is the same fault (the same
entry, the same pair of positions, the same fix).
"""

import re

import numpy as np
import pytest

from linkage_lab.errors import ProblemError
from linkage_lab.mechanisms import random_grashof_fourbar, sample_problem
from linkage_lab.problem import Position, Problem, validate_problem
from linkage_lab.validation import COORD_MAX, check_arrays, spread_faults


def _problem(z, angles) -> Problem:
    return Problem(tuple(Position(float(w.real), float(w.imag), None if np.isnan(a) else float(a))
                         for w, a in zip(z, angles)))


def _fault_of_problem(err: ProblemError):
    """(kind, positions) of validate_problem's message."""
    text = str(err)
    if m := re.match(r"positions\[(\d+)\]\.[xy] is", text):
        return "coordinate", {int(m[1])}
    if m := re.match(r"positions\[(\d+)\]\.angle is", text):
        return "angle", {int(m[1])}
    if m := re.match(r"positions\[(\d+)\] repeats positions\[(\d+)\]", text):
        return "repeat", {int(m[1]), int(m[2])}
    if "are all at one point" in text:
        return "one point", set()
    if "span only" in text:
        return "tiny", set()
    raise AssertionError(text)


def _fault_of_arrays(err: ProblemError):
    """(problem, kind, positions) of check_arrays's message."""
    text = str(err)
    if m := re.match(r"z\[(\d+), (\d+)\] is", text):
        return int(m[1]), "coordinate", {int(m[2])}
    if m := re.match(r"angles\[(\d+), (\d+)\] is", text):
        return int(m[1]), "angle", {int(m[2])}
    if m := re.match(r"z\[(\d+), (\d+)\] repeats z\[(\d+), (\d+)\]", text):
        assert m[1] == m[3]
        return int(m[1]), "repeat", {int(m[2]), int(m[4])}
    if m := re.match(r"z\[(\d+)\] has all its positions at one point", text):
        return int(m[1]), "one point", set()
    if m := re.match(r"z\[(\d+)\] spans only", text):
        return int(m[1]), "tiny", set()
    raise AssertionError(text)


def _spoil(z, a, rng):
    """One problem of the stack made bad in one of the ways the rules name (or left good)."""
    i, N = rng.integers(len(z)), z.shape[1]
    j = rng.integers(N)
    kind = rng.integers(8)
    if kind == 0:
        z[i, (j + 1) % N] = z[i, j]  # a repeat, or the last repeating the first
    elif kind == 1:
        z[i, (j + 1) % N] = z[i, j] + 1e-11 * abs(z[i]).max()  # a repeat to rounding
    elif kind == 2:
        z[i] = z[i, j]  # all at one point
    elif kind == 3:
        z[i] = z[i, j] + (z[i] - z[i, j]) * 1e-13  # all within rounding of one point
    elif kind == 4:
        z[i] = (z[i] - z[i].mean()) * 1e-160  # spanning too little
    elif kind == 5:
        z[i, j] = complex(np.nan, 0) if rng.random() < 0.5 else complex(0, 2 * COORD_MAX)
    elif kind == 6:
        a[i, j] = np.inf if rng.random() < 0.5 else -np.inf
    # kind 7: left good


@pytest.mark.parametrize("shape", [(5, 0), (3, 4), (2, 0), (3, 0)])
def test_the_batch_checks_are_the_problem_checks_on_good_and_bad_stacks(shape):
    m, n = shape
    rng = np.random.default_rng(m * 10 + n)
    pose = list(range(0, m + n, max(1, (m + n) // m)))[:m] if n else list(range(m))
    refused = passed = 0
    for trial in range(60):
        problems = [sample_problem(random_grashof_fourbar(rng), m, n, rng, pose_indices=pose) for _ in range(4)]
        z = np.array([p.z for p in problems])
        a = np.array([p.angles for p in problems])
        for _ in range(rng.integers(0, 3)):
            _spoil(z, a, rng)
        verdicts = []
        for i in range(len(z)):
            try:
                validate_problem(_problem(z[i], a[i]))
                verdicts.append(None)
            except ProblemError as err:
                verdicts.append(err)
        first = next((i for i, v in enumerate(verdicts) if v is not None), None)
        if first is None:
            check_arrays(z, a)  # good stacks pass
            passed += 1
            continue
        with pytest.raises(ProblemError) as exc:
            check_arrays(z, a)
        refused += 1
        i, kind, where = _fault_of_arrays(exc.value)
        assert i == first and (kind, where) == _fault_of_problem(verdicts[first]), (str(exc.value), str(verdicts[first]))
        if kind not in ("coordinate", "angle"):  # the same fix, word for word
            assert exc.value.fix == verdicts[first].fix
    assert refused > 20 and passed > 5  # both kinds of stack were tried


def test_spread_faults_of_a_stack_are_each_rows():
    rng = np.random.default_rng(3)
    z = rng.normal(size=(30, 6)) + 1j * rng.normal(size=(30, 6))
    z[::4, 2] = z[::4, 1]
    z[1::4, -1] = z[1::4, 0]
    z[2::7] = 1 + 1j
    whole = spread_faults(z)
    for i in range(len(z)):
        for stacked, alone in zip(whole, spread_faults(z[i])):
            np.testing.assert_array_equal(stacked[i], alone)
    assert whole[0].any() and whole[3].any() and not whole[3][3].any()
