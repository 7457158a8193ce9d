"""Re-parametrization and refinement (issue 5), against simulated mechanisms and the paper's figures."""

import json
import subprocess
import sys
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from linkage_lab import load_problem
from linkage_lab.fourbar import FourBar
from linkage_lab.mechanisms import example1_mechanism, random_grashof_fourbar, random_problems, sample_problem
from linkage_lab.metrics import circuit_errors
from linkage_lab.problem import MixedConstraints, MotionConstraint, Position, Problem
from linkage_lab.refine import crank_parameters, refine_linkage
from linkage_lab.synthesis import synthesize

# issue 5 targets through the CLI with --refine: (mean path error, max angle error)
TARGETS = {"example1": (0.0069, 0.0074), "example2": (0.0023, 0.0011),
           "example3": (0.0948, 0.0389), "example4": (0.0026, 0.0005)}


def diagonal(z):
    return abs(complex(np.ptp(z.real), np.ptp(z.imag)))


def timed_problem(fb, fractions, m, rng, start=1.0):
    """Positions at known crank fractions of a turn: the truth t_i of the re-parametrization."""
    phi = start + 2 * np.pi * np.asarray(fractions)
    point, zeta = fb.coupler_pose(phi, fb.circuits()[0].sign)
    poses = set(rng.choice(len(point), m, replace=False).tolist())
    return Problem(tuple(Position(z.real, z.imag, float(zeta[i]) if i in poses else None)
                         for i, z in enumerate(point)))


def test_crank_parameters_are_the_true_crank_fractions():
    rng = np.random.default_rng(3)
    fb = random_grashof_fourbar(rng)
    fractions = np.sort(rng.uniform(0, 0.8, 9))
    fractions -= fractions[0]
    p = timed_problem(fb, fractions, 4, rng)
    link = SimpleNamespace(fourbar=fb, circuit=0, errors=circuit_errors(fb.circuits()[0], p.z, p.angles))
    sense, t = crank_parameters(link)
    assert sense == "ccw"
    assert np.allclose(t, fractions, atol=1e-7)
    # a rocking input has no crank angle to read
    rocker = FourBar(fb.output, fb.input)
    circuit = max(range(len(rocker.circuits())), key=lambda k: -circuit_errors(rocker.circuits()[k], p.z,
                                                                               p.angles).mean_path_error)
    assert crank_parameters(SimpleNamespace(fourbar=rocker, circuit=circuit,
                                            errors=circuit_errors(rocker.circuits()[circuit], p.z, p.angles))) is None


@pytest.mark.parametrize("m, n", [(3, 5), (5, 7)])
def test_with_the_true_crank_angles_the_method_is_essentially_exact(m, n):
    rng = np.random.default_rng(5)
    chord, true = [], []
    for _ in range(4):
        fb = random_grashof_fourbar(rng)
        fractions = np.sort(rng.uniform(0, 0.8, m + n))
        fractions -= fractions[0]
        p = timed_problem(fb, fractions, m, rng)
        chord.append(synthesize(p).best.mean_path_error / diagonal(p.z))
        true.append(synthesize(p, senses=("ccw",), parameters={"ccw": fractions}).best.mean_path_error
                    / diagonal(p.z))
    print(f"({m}, {n}): median relative error, chord length {np.median(chord):.1e}, true t {np.median(true):.1e}")
    assert np.median(true) < 1e-5 < np.median(chord)


def test_refinement_recovers_an_exact_mechanism_from_a_disturbed_start():
    fb = example1_mechanism()
    point, zeta = fb.coupler_pose(np.linspace(0.3, 5.0, 10), 1)
    p = Problem(tuple(Position(z.real, z.imag, float(a) if k in (0, 4, 8) else None)
                      for k, (z, a) in enumerate(zip(point, zeta))))
    d1, d2 = fb.input, fb.output
    start = FourBar(replace(d1, fixed_pivot=d1.fixed_pivot + 0.1j, length=d1.length * 0.97),
                    replace(d2, moving_pivot=d2.moving_pivot - 0.1))
    errs = circuit_errors(start.circuits()[0], p.z, p.angles)
    assert errs.mean_path_error > 0.05
    new, circuit, errors = refine_linkage(p, SimpleNamespace(fourbar=start, circuit=0, errors=errors_of(start, p)), 1.0)
    e = errors[circuit]
    assert e.mean_path_error < 1e-9 and e.max_angle_error < 1e-9
    # it is Table 2's mechanism again, up to where the moving frame sits
    assert abs(new.input.fixed_pivot - d1.fixed_pivot) < 1e-7 and abs(new.output.fixed_pivot - d2.fixed_pivot) < 1e-7
    assert new.input.length == pytest.approx(d1.length, abs=1e-7)


def errors_of(fb, p):
    return circuit_errors(fb.circuits()[0], p.z, p.angles)


def test_refinement_keeps_the_mixed_constraint():
    """Cell (2, 4) with the input fixed pivot given: refined linkages keep it exactly, and fit far better."""
    before, after, exact = [], [], 0
    for seed in range(11, 19):
        rng = np.random.default_rng(seed)
        fb = random_grashof_fourbar(rng)
        p = sample_problem(fb, 2, 4, rng)
        A0 = fb.input.fixed_pivot
        p = replace(p, mixed_constraints=MixedConstraints(fixed_pivot=(A0.real, A0.imag)))
        before.append(synthesize(p).best.mean_path_error / diagonal(p.z))
        result = synthesize(p, refine=True)
        for l in result.linkages:
            if l.refined:
                assert abs(l.fourbar.input.fixed_pivot - A0) < 1e-12
        best = result.best
        after.append(best.mean_path_error / diagonal(p.z))
        exact += best.refined and best.defects.defect_free and after[-1] < 1e-5
    print(f"(2, 4) + fixed pivot: median relative error {np.median(before):.1e} -> {np.median(after):.1e}; "
          f"{exact}/8 refined to an exact defect-free linkage")
    assert np.median(after) < 0.1 * np.median(before)
    assert exact >= 3


def test_refinement_keeps_the_motion_constraint(examples_dir):
    """Example 4: every refined linkage keeps both fixed pivots on the given line."""
    p = load_problem(examples_dir / "example4.json")
    result = synthesize(p, refine=True)
    L = MotionConstraint("fixed_pivot_on_line", through=((-4, 1), (1, 4))).line()
    for l in result.linkages:
        for f in (l.fourbar.input.fixed_pivot, l.fourbar.output.fixed_pivot):
            assert abs(L[0] * f.real + L[1] * f.imag + L[2]) < 1e-9


def run(*args):
    return subprocess.run([sys.executable, "-m", "linkage_lab", *args], capture_output=True, text=True)


@pytest.mark.parametrize("example", sorted(TARGETS))
def test_cli_refine_meets_the_targets(examples_dir, example):
    out = run("solve", str(examples_dir / f"{example}.json"), "--json", "--refine")
    assert out.returncode == 0, out.stderr
    best = json.loads(out.stdout)["linkages"][0]
    path, angle = TARGETS[example]
    print(f"{example} --refine: mean path error {best['mean_path_error']:.4f} (target {path}), "
          f"max angle error {best['max_angle_error']:.4f} (target {angle})")
    assert best["mean_path_error"] <= path and best["max_angle_error"] <= angle
    assert best["defects"]["defect_free"]


def run_random_refined(m, n, count, seed=1234):
    """The seeded harness of tests/test_synthesis.py, with refine=True."""
    rng = np.random.default_rng(seed)
    failures, path, rel, size, order = 0, [], [], [], []
    for i in range(count):
        fb = random_grashof_fourbar(rng)
        p = sample_problem(fb, m, n, rng, sense=1 if i % 2 == 0 else -1)
        result = synthesize(p, refine=True)
        if not result.linkages:
            failures += 1
            continue
        best = result.best
        path.append(best.mean_path_error)
        rel.append(best.mean_path_error / diagonal(p.z))
        L = best.fourbar.link_lengths()
        size.append(max(list(L.values()) + [abs(best.fourbar.input.moving_pivot)]) / diagonal(p.z))
        order.append(best.defects.in_order and best.defects.one_circuit)
    return failures, np.median(path), np.median(rel), np.array(size), np.array(order)


@pytest.mark.parametrize("m, n", [(3, 5), (5, 7)])
def test_random_refined_mixed_problems(m, n):
    count = 12
    failures, path, rel, size, order = run_random_refined(m, n, count)
    print(f"({m}, {n}) --refine: {failures}/{count} without linkage, median mean path error {path:.2e}")
    assert failures == 0 and path <= 0.003


def test_random_refined_pure_path_synthesis():
    count = 12
    failures, path, rel, size, order = run_random_refined(0, 12, count)
    print(f"(0, 12) --refine: {failures}/{count} without linkage, median {rel:.2e} of the bounding-box diagonal, "
          f"largest link {size.max():.1f} diagonals, {order.sum()}/{count} in order on one circuit")
    assert failures == 0 and rel <= 1e-4
    assert np.median(size) < 3 and size.max() < 10  # sane: a few times the curve, not many
    assert order.all()


def residual_model(seed, m=3, N=9, disturb=0.05):
    """A Residuals of random exact positions and a disturbed full vector f near its mechanism."""
    from linkage_lab.refine import Residuals

    rng = np.random.default_rng(seed)
    fb = random_grashof_fourbar(rng)
    phi = 0.4 + np.linspace(0, 5.0, N)
    point, zeta = fb.coupler_pose(phi, 1)
    poses = set(rng.choice(N, m, replace=False).tolist())
    p = Problem(tuple(Position(z.real, z.imag, float(zeta[k]) if k in poses else None) for k, z in enumerate(point)))
    i, o = fb.input, fb.output
    f = np.concatenate([[i.fixed_pivot.real, i.fixed_pivot.imag, i.length, i.moving_pivot.real, i.moving_pivot.imag,
                         o.fixed_pivot.real, o.fixed_pivot.imag, o.moving_pivot.real, o.moving_pivot.imag, o.length],
                        phi])
    return Residuals(p, 1.7, 1, 1), f + rng.normal(0, disturb, len(f)), rng


def central_differences(res, f, h=1e-6):
    eye = np.eye(len(f))
    return np.array([(res(f + h * eye[k]) - res(f - h * eye[k])) / (2 * h) for k in range(len(f))]).T


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_analytic_jacobian_matches_central_differences(seed):
    res, f, rng = residual_model(seed)
    res.weights = rng.uniform(0.5, 2.0, res.N)  # IRLS weights enter the path rows
    J, Jn = res.jacobian(f), central_differences(res, f)
    assert J.shape == Jn.shape == (len(res(f)), len(f))
    assert np.abs(J - Jn).max() < 1e-6 * max(1.0, np.abs(Jn).max())
    assert np.all(res(f)[:2 * res.N] != 0)  # the path rows are live, not trivially zero


def test_analytic_jacobian_where_the_penalties_act():
    """Stretched links (no assembly at some φ), steps out of order and more than one turn."""
    res, f, _ = residual_model(4, disturb=0.0)
    f = f.copy()
    f[9] *= 1.6  # output link too long at part of the motion
    f[10 + 3], f[10 + 4] = f[10 + 4], f[10 + 3]  # two positions out of input order
    f[-1] += 2.0  # the last angle past one turn from the first
    r = res(f)
    N = res.N
    m = len(res.pose)
    assembly, order, travel = r[2 * N + m:-N], r[-N:-1], r[-1]
    assert np.any(assembly > 0) and np.any(assembly == 0) and np.any(order < 0) and travel > 0
    # away from the kinks of the penalties, the analytic and numerical derivatives agree
    J, Jn = res.jacobian(f), central_differences(res, f)
    assert np.abs(J - Jn).max() < 1e-5 * max(1.0, np.abs(Jn).max())


def test_msp_starts_are_scored_as_each_circuit_alone(examples_dir):
    """The stacked scoring of the MSP starts picks, for each, the circuit that circuit_errors ranks best.

    (The nearest-point search stops on the whole stack, so errors agree to round-off of its last step.)
    """
    from linkage_lab.refine import msp_starts

    p = load_problem(examples_dir / "example1.json")
    result = synthesize(p)
    starts = msp_starts(p, result, range(len(result.orientation_sets)))
    assert starts
    size = result.frame.scale
    for s in starts:
        errs = [circuit_errors(c, p.z, p.angles) for c in s.fourbar.circuits()]
        scores = [e.mean_path_error / size + e.max_angle_error for e in errs]
        assert s.circuit == int(np.argmin(scores))
        assert s.errors.mean_path_error == pytest.approx(errs[s.circuit].mean_path_error, rel=1e-9, abs=1e-12)
        assert s.errors.max_angle_error == pytest.approx(errs[s.circuit].max_angle_error, rel=1e-9, abs=1e-12)
        # the crank is the set's MSP input link: A0 = -z2 and |z3| (Eqs. 13-16), in the problem's coordinates
        msp = result.orientation_sets[s.orientation_set].msp
        assert abs(s.fourbar.input.fixed_pivot - result.frame.point_out(msp.fixed_pivot)) < 1e-12
        assert s.fourbar.input.length == pytest.approx(abs(msp.z3) * size, rel=1e-12)


def extent(fb):
    """Largest link, or offset of the coupler point from a moving pivot."""
    return max(list(fb.link_lengths().values()) + [abs(fb.input.moving_pivot), abs(fb.output.moving_pivot)])


def cyclically_monotone(s):
    """Whether loop parameters s in [0, 1) run once around the loop in one direction."""
    s = np.asarray(s) % 1.0
    for sign in (1, -1):
        steps = (sign * np.diff(s)) % 1.0
        if np.all(steps > 0) and steps.sum() < 1.0:
            return True
    return False


def test_pure_path_ranking_puts_outsized_linkages_after_sane_ones():
    from linkage_lab.refine import SANE_SIZE, ranked, ranking

    fb, p = list(random_problems(0, 12, 4, np.random.default_rng(99)))[3]
    result = synthesize(p)
    d = diagonal(p.z)
    sane = [l for l in result.linkages if l.defects.in_order and extent(l.fourbar) <= SANE_SIZE * d]
    assert sane
    # the best linkage moved 100 diagonals away along the ground link: exact by its score, but outsized
    best = result.linkages[0]
    i = best.fourbar.input
    big_fb = FourBar(replace(i, fixed_pivot=i.fixed_pivot + 100 * d), best.fourbar.output)
    assert extent(big_fb) > SANE_SIZE * d
    big = replace(best, fourbar=big_fb, score=0.0)
    order = ranked([big, *result.linkages], p, result.frame, [])
    assert order[0] is not big and order.index(big) >= len(sane)
    assert all(extent(l.fourbar) <= SANE_SIZE * d and l.defects.in_order for l in order[:len(sane)])
    # with poses the ranking is synthesize's own (defect-free first, then keeping every given MIC: none here,
    # then by score)
    _, q = list(random_problems(3, 5, 1, np.random.default_rng(5)))[0]
    plain = synthesize(q)
    assert ranking(q)(plain.linkages[0]) == (not plain.linkages[0].defects.defect_free, False,
                                             plain.linkages[0].score)


@pytest.mark.parametrize("seed, k", [(99, 3), (99, 7), (99, 13)])
def test_refined_pure_path_linkages_are_sane_and_in_input_order(seed, k):
    """Seeded (0, 12) problems whose best refined linkage was 233 diagonals large, out of order, 130 diagonals."""
    fb, p = list(random_problems(0, 12, k + 1, np.random.default_rng(seed)))[k]
    best = synthesize(p, refine=True, rank_by="error").best  # the refinement's accuracy
    d = diagonal(p.z)
    assert extent(best.fourbar) <= 10 * d
    assert cyclically_monotone(best.errors.parameters)  # the coupler point meets the points in input order
    # every point lies on the linkage's coupler curve, densely sampled, to 1e-3 of the diagonal
    _, curve, _ = best.fourbar.circuits()[best.circuit].sample(20000)
    assert np.max(np.min(np.abs(p.z[:, None] - curve[None, :]), axis=1)) < 1e-3 * d
    if k == 7:  # found again by the other parameters of refine.other_parameters: the sampled mechanism itself
        assert best.mean_path_error < 1e-9 * d
        assert abs(extent(best.fourbar) - extent(fb)) < 1e-6 * d


@pytest.mark.parametrize("seed, k, exact", [(2024, 13, 1e-9), (7, 2, 1e-6)])
def test_poor_pure_path_linkages_get_the_fallback(seed, k, exact, monkeypatch):
    """Seeded (0, 12) problems whose best refined linkage ends at 1.8e-3 and 6.0e-3 diagonals (the first meets
    a near pair the other way round, the second scores 0.017) without the fallback over every candidate and
    set: with it, the sampled mechanism is found."""
    import linkage_lab.refine as refine

    assert refine.budget.PATH.poor <= 0.012
    fb, p = list(random_problems(0, 12, k + 1, np.random.default_rng(seed)))[k]
    d = diagonal(p.z)
    best = synthesize(p, refine=True).best
    assert best.mean_path_error < exact * d
    assert best.defects.in_order and extent(best.fourbar) <= 10 * d
    monkeypatch.setattr(refine.path, "poor_path", lambda linkage, problem: False)  # no fallback for a good linkage
    assert synthesize(p, refine=True).best.mean_path_error > 1e-3 * d


def test_refinement_is_reproducible():
    """The same problem twice in one process gives the same refined linkage, bit for bit (scipy's MINPACK did not)."""
    problems = [p for _, p in random_problems(0, 12, 2, np.random.default_rng(1234))]
    runs = [[synthesize(p, refine=True).best for p in problems] for _ in range(2)]
    for a, b in zip(*runs):
        assert a.mean_path_error == b.mean_path_error
        for da, db in [(a.fourbar.input, b.fourbar.input), (a.fourbar.output, b.fourbar.output)]:
            assert (da.fixed_pivot, da.moving_pivot, da.length) == (db.fixed_pivot, db.moving_pivot, db.length)


def stacked_fits(examples_dir, count=8):
    """Fits of Example 1's best candidates (several senses and assembly signs), for the stacked refinement."""
    from linkage_lab.refine import Fit

    p = load_problem(examples_dir / "example1.json")
    result = synthesize(p)
    fits = [f for f in (Fit.of(p, l, result.frame.scale) for l in result.linkages[:count]) if f is not None]
    assert len(fits) >= 4
    return p, fits


def test_stacked_residuals_and_jacobians_are_each_fits_own(examples_dir):
    """Stack evaluates K fits at once: the same rows as each fit's Residuals, penalties included."""
    from linkage_lab.refine import Stack

    _, fits = stacked_fits(examples_dir)
    rng = np.random.default_rng(0)
    for f in fits:
        f.res.weights = rng.uniform(0.5, 2.0, f.res.N)
    stack = Stack(fits)
    rows = np.arange(len(fits))
    for disturb in (0.05, 0.5):  # the larger one stretches links past assembly and steps out of order
        X = np.array([f.x + rng.normal(0, disturb, len(f.x)) for f in fits])
        r, J = stack.residuals(rows, X), stack.jacobian(rows, X)
        for k, f in enumerate(fits):
            assert np.abs(r[k] - f._residuals(X[k])).max() < 1e-12
            assert np.abs(J[k] - f._jacobian(X[k])).max() < 1e-10 * max(1.0, np.abs(J[k]).max())
        # a subset of the fits: the Jacobian of the last evaluation's rows, sliced
        sub = rows[1::2]
        assert np.array_equal(stack.jacobian(sub, X[sub]), J[sub])
    res = fits[0].res
    top = 2 * res.N + len(res.pose)
    assert np.any(r[:, top:top + len(res.theta)] > 0)  # the assembly penalty acted (and was differentiated)


def test_stacked_levenberg_marquardt_ends_where_each_fit_alone_does(examples_dir):
    """lm_stack is levenberg_marquardt for every fit at once: converged fits reach the same minimum."""
    from linkage_lab.refine import Stack, levenberg_marquardt, lm_stack

    _, fits = stacked_fits(examples_dir)
    x, r, conv, failed = lm_stack(Stack(fits), np.array([f.x for f in fits]), 60)
    assert not failed.any() and conv.sum() >= 2
    for k, f in enumerate(fits):
        xs, rs, cs = levenberg_marquardt(f._residuals, f._jacobian, f.x, 60)
        if conv[k] and cs:
            assert 0.5 * r[k] @ r[k] == pytest.approx(0.5 * rs @ rs, rel=1e-8, abs=1e-20)


def test_stacked_levenberg_marquardt_takes_the_same_steps(examples_dir):
    """lm_stack is the fast kernel of levenberg_marquardt: step by step, every fit's iterate is the readable
    iteration's (to round-off, over the first evaluations, before the fits' different round-off can grow)."""
    from linkage_lab.refine import Stack, levenberg_marquardt, lm_stack

    _, fits = stacked_fits(examples_dir)
    moved = 0.0
    for nfev in (2, 3, 4, 6):
        x, *_ = lm_stack(Stack(fits), np.array([f.x for f in fits]), nfev)
        for k, f in enumerate(fits):
            xs, _, _ = levenberg_marquardt(f._residuals, f._jacobian, f.x, nfev)
            assert np.abs(xs - x[k]).max() <= 1e-9 * max(1.0, np.abs(xs).max())
            moved = max(moved, float(np.abs(xs - f.x).max()))
    assert moved > 1e-3  # the iterations did move (the comparison is not of starts)


def test_refinement_with_poses_is_reproducible():
    """The stacked refinement (poses) gives the same linkage twice in one process, bit for bit."""
    problems = [p for _, p in random_problems(5, 7, 2, np.random.default_rng(19), noise=0.02)]
    runs = [[synthesize(p, refine=True).best for p in problems] for _ in range(2)]
    for a, b in zip(*runs):
        assert a.score == b.score and a.refined == b.refined
        for da, db in [(a.fourbar.input, b.fourbar.input), (a.fourbar.output, b.fourbar.output)]:
            assert (da.fixed_pivot, da.moving_pivot, da.length) == (db.fixed_pivot, db.moving_pivot, db.length)


@pytest.mark.parametrize("rank_by", ["quality", "error"])
def test_the_refined_best_is_never_worse_than_the_unrefined_best_on_both_counts(rank_by):
    """Issue 16: the refined best is never worse than the unrefined best by the design score and by the errors
    alike (defect-free first in each): noisy (5, 7) positions and exact (3, 5) ones over part of a turn, where
    the refinement, comparing by errors, had replaced algebraic linkages better than its own best."""
    from linkage_lab.input_link import given_mic
    from linkage_lab.refine.ranking import better_on_both

    problems = [p for _, p in random_problems(5, 7, 14, np.random.default_rng(19), noise=0.02)]
    problems += [p for _, p in random_problems(3, 5, 6, np.random.default_rng(1), span=(0.5, 0.95))]
    kept = 0
    for p in problems:
        before = synthesize(p, rank_by=rank_by).best
        after = synthesize(p, refine=True, rank_by=rank_by)
        assert not better_on_both(before, after.best, given_mic(p.mixed_constraints))
        if any("kept unrefined" in n for n in after.notes):
            assert not after.best.refined and after.best.fourbar.input.fixed_pivot == before.fourbar.input.fixed_pivot
            kept += 1
    if rank_by == "quality":
        assert kept >= 1  # the rule is exercised
