"""Property-based tests (hypothesis): random four-bars are recovered, answers move with the
coordinates, and random junk only ever gets the package's own errors."""

import json
import math
import os
import sys

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from linkage_lab import LinkageLabError, load_problem
from linkage_lab.mechanisms import random_grashof_fourbar, sample_problem
from linkage_lab.problem import MixedConstraints, MotionConstraint, transform_problem
from linkage_lab.synthesis import synthesize

sys.path.insert(0, os.path.dirname(__file__))
from helpers import assert_same_linkages  # noqa: E402

# LINKAGE_LAB_FUZZ_SCALE=N runs N times the examples, from fresh random seeds (CI: 1, fixed seeds)
SCALE = int(os.environ.get("LINKAGE_LAB_FUZZ_SCALE", "1"))
SETTINGS = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=SCALE == 1, database=None)
seeds = st.integers(0, 2**32 - 1)


def rms_radius(z):
    return float(np.sqrt(np.mean(np.abs(z - z.mean()) ** 2)))


def nearest_is_global(result, samples=20000):
    """Every reported path error is the distance to the nearest of a dense trace of the circuit."""
    z = result.problem.z
    tol = 1e-6 * rms_radius(z)
    for l in result.linkages:
        _, dense, _ = l.fourbar.circuits()[l.circuit].sample(samples)
        spacing = np.abs(np.diff(dense)).max()
        truth = np.abs(dense[None, :] - z[:, None]).min(axis=1)
        if np.any(l.errors.path_errors > truth + spacing ** 2 / 4 + tol):
            return False
    return True


def well_spread(p, fraction=0.03):
    """Consecutive positions not crowded together (a near-repeat is ill-conditioned data, not a bug)."""
    z = p.z
    return float(np.min(np.abs(np.diff(z)))) > fraction * rms_radius(z)


@settings(max_examples=20 * SCALE, **SETTINGS)
@given(seed=seeds, sense=st.sampled_from([1, -1]))
def test_five_exact_poses_give_back_both_dyads(seed, sense):
    rng = np.random.default_rng(seed)
    fb = random_grashof_fourbar(rng)
    p = sample_problem(fb, 5, 0, rng, sense=sense)
    assume(well_spread(p))
    size = rms_radius(p.z)
    result = synthesize(p)
    for true in (fb.input, fb.output):
        found = [d for d in result.dyads if d.type == "RR" and abs(d.fixed_pivot - true.fixed_pivot) < 1e-6 * size
                 and abs(d.moving_pivot - true.moving_pivot) < 1e-6 * size]
        assert found, (true, result.dyads)
        assert abs(found[0].length - true.length) < 1e-6 * size
    assert result.best.mean_path_error < 1e-8 * size and result.best.max_angle_error < 1e-8


@settings(max_examples=12 * SCALE, **SETTINGS)
@given(seed=seeds, cell=st.sampled_from([(3, 5), (5, 7), (2, 4)]))
def test_reported_errors_are_the_true_distances(seed, cell):
    """Mixed problems from random four-bars: every linkage's errors are what a dense trace of
    its circuit gives (independent of the Newton search that found them)."""
    m, n = cell
    rng = np.random.default_rng(seed)
    fb = random_grashof_fourbar(rng)
    p = sample_problem(fb, m, n, rng)
    assume(well_spread(p))
    if m == 2:  # Table 1 asks one MIC here: the true input fixed pivot
        A0 = fb.input.fixed_pivot
        p = p.__class__(p.positions, mixed_constraints=MixedConstraints(fixed_pivot=(A0.real, A0.imag)))
    result = synthesize(p)
    assert result.linkages
    size = rms_radius(p.z)
    for l in result.linkages[:4]:
        circuit = l.fourbar.circuits()[l.circuit]
        point, angle = circuit.at(l.errors.parameters)
        assert np.allclose(np.abs(point - p.z), l.errors.path_errors, rtol=0, atol=1e-9 * size)
        _, dense, dense_angle = circuit.sample(20000)
        nearest = np.abs(dense[None, :] - p.z[:, None]).min(axis=1)
        # never nearer than the curve allows (the upper bound has a known slack, see
        # test_robustness.py::test_nearest_configuration_is_the_global_one)
        spacing = np.abs(np.diff(dense)).max()
        assert np.all(l.errors.path_errors >= nearest - spacing)
        assert np.all(np.isfinite(l.errors.path_errors))


similarities = st.tuples(st.floats(-3, 3).map(lambda e: 10.0 ** e), st.floats(-math.pi, math.pi),
                         st.complex_numbers(max_magnitude=1e3, allow_nan=False, allow_infinity=False))


@settings(max_examples=12 * SCALE, **SETTINGS)
@given(seed=seeds, cell=st.sampled_from([(5, 0), (3, 5), (6, 3), (4, 0)]), move=similarities)
def test_answers_move_with_the_coordinates(seed, cell, move):
    m, n = cell
    scale, rotation, shift = move
    rng = np.random.default_rng(seed)
    fb = random_grashof_fourbar(rng)
    p = sample_problem(fb, m, n, rng)
    assume(well_spread(p))
    if (m, n) == (4, 0):  # Table 1: one MOC, the true fixed pivots' line
        f1, f2 = fb.input.fixed_pivot, fb.output.fixed_pivot
        p = p.__class__(p.positions, motion_constraints=(
            MotionConstraint("fixed_pivot_on_line", through=((f1.real, f1.imag), (f2.real, f2.imag))),))
    r0 = synthesize(p)
    r1 = synthesize(transform_problem(p, scale, rotation, shift * scale * rms_radius(p.z)))
    # the known slack of the nearest-configuration search (test_nearest_configuration_is_the_global_one)
    # turns with the sampling grid; examples it touches say nothing about the coordinates
    assume(nearest_is_global(r0) and nearest_is_global(r1))
    assert_same_linkages(r0, r1, scale, rotation, shift * scale * rms_radius(p.z))
    assert r0.notes == r1.notes


@settings(max_examples=8 * SCALE, **SETTINGS)
@given(seed=seeds, move=similarities)
def test_pure_path_synthesis_is_as_good_in_any_coordinates(seed, move):
    """Pure path synthesis ends in flat least-squares minima (orientation.path_msp): rounding moves
    a far pivot by 1e-5 of its distance, and a linkage that assembles over less than one step of
    the circuit grid, or sits at a Grashof boundary, may come or go. What must not change is how
    good the answer is: the best linkage's error, scaled, to 1e-4."""
    scale, rotation, shift = move
    rng = np.random.default_rng(seed)
    p = sample_problem(random_grashof_fourbar(rng), 0, 9, rng)
    assume(well_spread(p))
    r0 = synthesize(p)
    r1 = synthesize(transform_problem(p, scale, rotation, shift * scale * rms_radius(p.z)))
    assume(nearest_is_global(r0) and nearest_is_global(r1))
    assert r0.linkages and r1.linkages
    assert abs(r1.best.mean_path_error - scale * r0.best.mean_path_error) <= 1e-4 * scale * r0.best.mean_path_error


# -- junk in, clean errors out -------------------------------------------------------------
numbers = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10, 10).map(float),
                    st.sampled_from([0.0, 1.0, -1.0, 1e-300, 1e300, 5e-324]))
junk = st.one_of(numbers, st.none(), st.booleans(), st.text(max_size=3), st.lists(st.integers(), max_size=3))
position = st.fixed_dictionaries({"x": numbers, "y": numbers}, optional={"angle": st.one_of(numbers, st.none())})
point = st.lists(numbers, min_size=2, max_size=2)
mic = st.fixed_dictionaries({}, optional={
    "fixed_pivot": st.one_of(point, junk),
    "crank": st.one_of(st.fixed_dictionaries({"length": numbers}, optional={"theta1": numbers, "phi0": numbers}), junk),
    "coupler": st.one_of(st.fixed_dictionaries({"r": numbers}, optional={"alpha": numbers, "delta": numbers}), junk)})
moc = st.one_of(
    st.fixed_dictionaries({"type": st.sampled_from(["fixed_pivot_on_line", "moving_pivot_on_line"]),
                           "through": st.lists(point, min_size=2, max_size=2)}),
    st.fixed_dictionaries({"type": st.sampled_from(["fixed_pivot_at", "moving_pivot_at"]), "point": point}),
    st.fixed_dictionaries({"type": junk}, optional={"point": junk, "through": junk, "frame": junk}))
problems = st.fixed_dictionaries(
    {"positions": st.one_of(st.lists(position, max_size=9), junk)},
    optional={"mixed_constraints": st.one_of(mic, junk), "motion_constraints": st.one_of(st.lists(moc, max_size=3), junk),
              "name": junk})


def finite_numbers(data):
    """Every number in a JSON structure is finite (json refuses NaN and infinities when asked)."""
    json.dumps(data, allow_nan=False)
    return True


@settings(max_examples=150 * SCALE, **SETTINGS)
@given(doc=problems)
def test_random_junk_gets_only_the_packages_errors(doc):
    try:
        problem = load_problem(doc)
        result = synthesize(problem)
    except LinkageLabError as exc:
        text = str(exc)
        assert text and "\n" not in text and len(text) < 400
        return
    assert finite_numbers(result.to_dict())
    for l in result.linkages:
        assert np.all(np.isfinite(l.errors.path_errors))


@settings(max_examples=40 * SCALE, **SETTINGS)
@given(seed=seeds, count=st.integers(4, 9), poses=st.sets(st.integers(0, 8), max_size=9),
       spread=st.floats(1e-6, 1e6))
def test_random_valid_positions_never_crash(seed, count, poses, spread):
    """Well-formed but arbitrary positions: solved, or refused with what to add; never NaN."""
    rng = np.random.default_rng(seed)
    xy = rng.normal(size=(count, 2)) * spread
    doc = {"positions": [dict({"x": float(x), "y": float(y)}, **({"angle": float(rng.uniform(-4, 4))} if i in poses else {}))
                         for i, (x, y) in enumerate(xy)]}
    try:
        result = synthesize(load_problem(doc))
    except LinkageLabError as exc:
        assert "\n" not in str(exc)
        return
    assert finite_numbers(result.to_dict())
