"""Eqs. 10-17 checked on simulated four-bars: the relation must hold for a real linkage."""
import numpy as np
import pytest

from linkage_lab.errors import UnderconstrainedError
from linkage_lab.fourier import fit_task_curve
from linkage_lab.mechanisms import example1_mechanism, random_grashof_fourbar
from linkage_lab.orientation import path_msp, solve_msp
from linkage_lab.problem import Coupler, Crank, MixedConstraints


def traced(fb, count=96, sense=1):
    """Coupler points and angles at uniform true crank angles over one turn, and the design MSP."""
    phi0 = 0.4
    t = np.arange(count) / count
    phi = phi0 + sense * 2 * np.pi * t
    c = fb.circuits()[0]
    P, zeta = fb.coupler_pose(phi, c.sign)
    A0, w, l2 = fb.input.fixed_pivot, fb.input.moving_pivot, fb.input.length
    # design MSP (Eqs. 13-15): P - A = -w e^{jζ}, so e^{jζ} = (P - A) / (-w) and z1 = -1/w
    z1, z2, z3 = -1 / w, -A0, -l2 * np.exp(1j * phi0)
    curve = fit_task_curve(P, omega=sense * 2 * np.pi, t=t, t_max=t[-1], harmonics=np.arange(-30, 31))
    return curve, P, zeta, (z1, z2, z3)


@pytest.mark.parametrize("sense", [1, -1])
def test_eq16_gives_the_coupler_orientation_from_the_path(sense):
    curve, P, zeta, (z1, z2, z3) = traced(example1_mechanism(), sense=sense)
    rhs = z1 * (z2 + z3 * np.exp(1j * curve.omega * curve.t) + curve(curve.t))
    assert np.abs(rhs - np.exp(1j * zeta)).max() < 1e-6
    # the bracket is the vector A -> P of constant modulus r = 1/|z1|
    bracket = z2 + z3 * np.exp(1j * curve.omega * curve.t) + curve(curve.t)
    assert np.ptp(np.abs(bracket)) < 1e-6 and np.abs(bracket).mean() == pytest.approx(1 / abs(z1), rel=1e-6)


@pytest.mark.parametrize("seed", range(5))
def test_msp_from_three_poses_match_the_design_parameters(seed):
    fb = random_grashof_fourbar(np.random.default_rng(seed))
    curve, P, zeta, (z1, z2, z3) = traced(fb)
    poses = np.array([3, 40, 77])
    msp = solve_msp(curve, poses, zeta[poses])
    assert msp.case == "fully constrained"
    assert (msp.z1, msp.z2, msp.z3) == pytest.approx((z1, z2, z3), abs=1e-6)
    over = solve_msp(curve, np.arange(0, 96, 7), zeta[::7])
    assert over.case == "over-constrained" and over.residual < 1e-6
    assert (over.z1, over.z2, over.z3) == pytest.approx((z1, z2, z3), abs=1e-6)


@pytest.mark.parametrize("given", ["fixed_pivot", "crank", "coupler"])
def test_each_mixed_constraint_fixes_one_msp(given):
    fb = example1_mechanism()
    curve, P, zeta, (z1, z2, z3) = traced(fb)
    r, d_minus_a = 1 / abs(z1), np.angle(z1)
    mic = {"fixed_pivot": MixedConstraints(fixed_pivot=(-z2.real, -z2.imag)),
           "crank": MixedConstraints(crank=Crank(abs(z3), theta1=0.1, phi0=np.angle(-z3) - 0.1)),
           "coupler": MixedConstraints(coupler=Coupler(r, alpha=0.2, delta=0.2 + d_minus_a))}[given]
    poses = np.array([10, 60])
    msp = solve_msp(curve, poses, zeta[poses], mic)
    assert msp.case == "fully constrained"
    assert (msp.z1, msp.z2, msp.z3) == pytest.approx((z1, z2, z3), abs=1e-6)
    with pytest.raises(UnderconstrainedError, match="add 1 mixed constraint"):
        solve_msp(curve, poses[:1], zeta[poses[:1]], mic)


def test_pure_path_synthesis_finds_a_constant_radius_input_link():
    fb = example1_mechanism()
    t = np.linspace(0, 0.9, 14)
    P, _ = fb.coupler_pose(-3 + 2 * np.pi * t, fb.circuits()[0].sign)
    best = path_msp(fit_task_curve(P, t=t, t_max=0.9))[0]
    # the relative spread of |P - A| is small: a near-exact crank was found
    assert best.residual < 1e-2


# -- pure path synthesis: the batched least squares of path_msp ------------------------------------------------
def path_objective(curve, samples=64):
    """The residuals of path_msp in the caller's coordinates, for scipy: (|P + z2 + z3 e| - r) / size."""
    t = np.linspace(0, curve.t_max, samples)
    P, e = curve(t), np.exp(1j * curve.omega * t)
    size = np.sqrt(np.mean(np.abs(P - P.mean()) ** 2))
    return (lambda x: (np.abs(P + complex(x[0], x[1]) + complex(x[2], x[3]) * e) - x[4]) / size), P, e, size


def noisy_curve(seed, n=12, noise=0.02):
    """A task curve through n points near a random four-bar's coupler curve: minima of nonzero residual."""
    from linkage_lab.mechanisms import sample_problem

    rng = np.random.default_rng(seed)
    p = sample_problem(random_grashof_fourbar(rng), 0, n, rng)
    z = p.z + noise * np.sqrt(np.mean(np.abs(p.z - p.z.mean()) ** 2)) * (rng.normal(size=n) + 1j * rng.normal(size=n))
    return fit_task_curve(z, 2 * np.pi if seed % 2 else -2 * np.pi)


class CurveFit:
    """y = a exp(b s) + c, not exactly of the data (a nonzero minimum), as a stack of fits for lm_stack."""

    s = np.linspace(0, 2, 30)
    y = 1.5 * np.exp(-0.8 * s) + 0.3 + 0.01 * np.sin(7 * s)

    def residuals(self, rows, x):
        return x[:, :1] * np.exp(x[:, 1:2] * self.s) + x[:, 2:] - self.y

    def jacobian(self, rows, x):
        g = np.exp(x[:, 1:2] * self.s)
        return np.stack([g, x[:, :1] * self.s * g, np.ones_like(g)], axis=2)

    def normal_equations(self, rows, x, r):
        J = self.jacobian(rows, x)
        return J.transpose(0, 2, 1) @ J, np.einsum("kni,kn->ki", J, r)


CURVE_STARTS = np.array([[1.5, -0.8, 0.3], [1.0, -0.5, 0.0], [2.0, -1.5, 1.0], [0.5, -0.1, 0.5]])


def test_unscaled_stacked_levenberg_marquardt_matches_least_squares_start_by_start():
    """lm_stack damped by λ I (scaled=False, the pure-path MSP's) ends where scipy's Levenberg-Marquardt ends."""
    from scipy.optimize import least_squares

    from linkage_lab.least_squares import lm_stack

    fit = CurveFit()
    x, r, conv, failed = lm_stack(fit, CURVE_STARTS, 400, xtol=1e-12, ftol=1e-12, gtol=1e-12, lam0=1e-3,
                                  scaled=False)
    assert conv.all() and not failed.any()
    for x0, xi, ri in zip(CURVE_STARTS, x, r):
        ref = least_squares(lambda v: fit.residuals(0, v[None])[0], x0, method="lm", xtol=1e-14, ftol=1e-14)
        assert xi == pytest.approx(ref.x, abs=1e-8)
        assert np.sum(ri ** 2) == pytest.approx(np.sum(ref.fun ** 2), rel=1e-10)


def path_fit(seed):
    """The pure-path MSP's own fit (orientation.ConstantLength) of a noisy curve, and its 25 starts."""
    from linkage_lab.orientation import ConstantLength, _path_starts

    curve = noisy_curve(seed)
    t = np.linspace(0, curve.t_max, 64)
    P, e = curve(t), np.exp(1j * curve.omega * t)
    size = np.sqrt(np.mean(np.abs(P - P.mean()) ** 2))
    Q = (P - P.mean()) / size
    z2, z3, r = _path_starts(Q, e, curve.descriptor(1) / size)
    return ConstantLength(Q, e, np.full(5, np.nan)), np.column_stack([z2.real, z2.imag, z3.real, z3.imag, r]), Q, e


@pytest.mark.parametrize("seed", [1, 2])
def test_unscaled_stacked_levenberg_marquardt_takes_the_readable_steps(seed):
    """lm_stack with scaled=False and an escape test is levenberg_marquardt with the same options, step by step:
    on the pure-path MSP's fit, every start's iterate after 2-8 evaluations is the readable iteration's (to
    round-off, before the starts' different round-off can grow), and both stop the same starts by escape."""
    from linkage_lab.least_squares import levenberg_marquardt, lm_stack

    fit, X, _, _ = path_fit(seed)
    limit = 3.0  # tighter than path_msp's ESCAPE, so that some starts do escape within the steps compared
    options = dict(xtol=1e-12, ftol=1e-12, gtol=1e-12, lam0=1e-3, scaled=False)
    moved, escaped = 0.0, 0
    for nfev in (2, 3, 5, 8):
        x, r, conv, failed = lm_stack(fit, X, nfev, escaped=lambda x: np.abs(x[:, [0, 1, 4]]).max(axis=1) > limit,
                                      **options)
        for k in range(len(X)):
            xs, rs, cs = levenberg_marquardt(lambda v: fit.residuals(0, v[None])[0],
                                             lambda v: fit.jacobian(0, v[None])[0], X[k], nfev,
                                             escaped=lambda v: np.abs(v[[0, 1, 4]]).max() > limit, **options)
            assert np.abs(xs - x[k]).max() <= 1e-9 * max(1.0, np.abs(xs).max())
            assert cs == conv[k]
            moved = max(moved, float(np.abs(xs - X[k]).max()))
            escaped += nfev == 8 and np.abs(xs[[0, 1, 4]]).max() > limit
    assert moved > 1e-2 and escaped  # the iterations did move, and the escape test did stop some


def test_unscaled_damping_turns_with_the_problem():
    """Damped by λ I, the iterates of a turned problem are the turned iterates (scaled by column norms, not)."""
    from linkage_lab.least_squares import lm_stack
    from linkage_lab.orientation import ConstantLength

    fit, X, Q, e = path_fit(3)
    turn = np.exp(0.7j)
    turned = ConstantLength(Q * turn, e, np.full(5, np.nan))  # the curve turned: (z2, z3) turn with it

    def rotate(x):
        z2, z3 = (x[:, 0] + 1j * x[:, 1]) * turn, (x[:, 2] + 1j * x[:, 3]) * turn
        return np.column_stack([z2.real, z2.imag, z3.real, z3.imag, x[:, 4]])

    for scaled, agree in ((False, True), (True, False)):
        a, *_ = lm_stack(fit, X, 6, lam0=1e-3, scaled=scaled)
        b, *_ = lm_stack(turned, rotate(X), 6, lam0=1e-3, scaled=scaled)
        assert (np.abs(rotate(a) - b).max() < 1e-9) == agree


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("sense", [1, -1])
def test_path_msp_finds_the_input_crank_of_a_four_bar(seed, sense):
    """On a four-bar's exact coupler curve the design crank (Eqs. 13-15) is a minimum of zero residual."""
    fb = random_grashof_fourbar(np.random.default_rng(seed))
    curve, P, zeta, (z1, z2, z3) = traced(fb, sense=sense)
    size = np.sqrt(np.mean(np.abs(P - P.mean()) ** 2))
    found = path_msp(curve)
    # (the Fourier fit of the traced curve is exact to about 1e-7; the cognate's crank is a second zero minimum)
    hit = [m for m in found if abs(m.z2 - z2) < 1e-6 * size and abs(m.z3 - z3) < 1e-6 * size]
    assert hit and hit[0].r == pytest.approx(1 / abs(z1), rel=1e-6) and hit[0].residual < 1e-6
    assert found[0].residual < 1e-6


def test_path_msp_reaches_the_crank_when_a_mic_fixes_part_of_it():
    """Given the true fixed pivot, crank or radius (each MIC), the rest of the design crank is found; with all
    three given there is nothing to fit and the residual is the spread of |P - A| itself."""
    fb = random_grashof_fourbar(np.random.default_rng(7))
    curve, P, zeta, (z1, z2, z3) = traced(fb)
    size = np.sqrt(np.mean(np.abs(P - P.mean()) ** 2))
    r, phi0 = 1 / abs(z1), np.angle(-z3)
    mics = [MixedConstraints(fixed_pivot=(-z2.real, -z2.imag)),
            MixedConstraints(crank=Crank(abs(z3), theta1=0.0, phi0=phi0)),
            MixedConstraints(coupler=Coupler(r, alpha=0.0, delta=0.4)),
            MixedConstraints(fixed_pivot=(-z2.real, -z2.imag), crank=Crank(abs(z3), theta1=0.0, phi0=phi0))]
    for mic in mics:
        best = path_msp(curve, mic)[0]
        assert abs(best.z2 - z2) < 1e-6 * size and abs(best.z3 - z3) < 1e-6 * size and best.residual < 1e-6
        assert best.r == pytest.approx(r, rel=1e-6)
    assert np.angle(path_msp(curve, mics[2])[0].z1) == pytest.approx(0.4)  # the given z1 keeps its phase
    fun, *_ = path_objective(curve)
    off = MixedConstraints(fixed_pivot=(-z2.real + 0.1 * size, -z2.imag), crank=Crank(abs(z3), 0.0, phi0),
                           coupler=Coupler(r, 0.0, 0.0))
    (only,) = path_msp(curve, off)
    x = [z2.real - 0.1 * size, z2.imag, z3.real, z3.imag, r]
    assert only.residual == pytest.approx(np.sqrt(np.mean(fun(x) ** 2)), rel=1e-9)
    assert (only.z2, only.z3, only.r) == pytest.approx((x[0] + 1j * x[1], z3, r), rel=1e-12)


@pytest.mark.parametrize("seed", range(6))
def test_path_msp_minima_are_those_of_least_squares(seed):
    """On curves no four-bar traces exactly, every minimum returned is one where scipy's least_squares stays
    put (up to the flat valleys of far pivots), with the residual reported; and none of scipy's runs from the
    same 25 starts ends lower."""
    from scipy.optimize import least_squares

    from linkage_lab.orientation import _path_starts

    curve = noisy_curve(seed)
    fun, P, e, size = path_objective(curve)
    found = path_msp(curve)
    assert 1 <= len(found) <= 3 and [m.residual for m in found] == sorted(m.residual for m in found)
    for m in found:
        x = np.array([m.z2.real, m.z2.imag, m.z3.real, m.z3.imag, m.r])
        assert np.sqrt(np.mean(fun(x) ** 2)) == pytest.approx(m.residual, rel=1e-9)
        ref = least_squares(fun, x, method="lm", xtol=1e-14, ftol=1e-14)
        assert np.abs(ref.x - x).max() < 1e-4 * size  # the same minimum (path_msp merges those within 1e-3)
        assert np.sqrt(np.mean(ref.fun ** 2)) == pytest.approx(m.residual, rel=1e-9)
    center = P.mean()
    best_scipy = np.inf
    for z2s, z3s, rs in zip(*_path_starts((P - center) / size, e, curve.descriptor(1) / size)):
        x0 = np.array([(z2s * size - center).real, (z2s * size - center).imag, (z3s * size).real,
                       (z3s * size).imag, rs * size])
        ref = least_squares(fun, x0, method="lm", xtol=1e-12, ftol=1e-12, max_nfev=400)
        z2 = complex(ref.x[0], ref.x[1])
        if ref.x[4] > 0 and abs(z2 + center) <= 50 * size and ref.x[4] <= 50 * size:
            best_scipy = min(best_scipy, np.sqrt(np.mean(ref.fun ** 2)))
    assert found[0].residual <= best_scipy * (1 + 1e-6) + 1e-12


@pytest.mark.parametrize("scale, turn, shift", [(1e3, 0.7, 5 - 2j), (1e-2, -2.0, 1e3 + 1e3j)])
def test_path_msp_does_not_depend_on_where_the_curve_is(scale, turn, shift):
    """Moving the task by a similarity moves the minima with it (z2 -> s R z2 - c, z3 -> s R z3, r -> s r)."""
    curve = noisy_curve(3)
    z = curve(curve.t)
    R = scale * np.exp(1j * turn)
    moved = fit_task_curve(R * z + shift, curve.omega, t=curve.t, t_max=curve.t_max)
    a, b = path_msp(curve), path_msp(moved)
    assert len(a) == len(b)
    size = np.sqrt(np.mean(np.abs(z - z.mean()) ** 2))
    for m, n in zip(a, b):
        assert n.residual == pytest.approx(m.residual, rel=1e-7, abs=1e-12)
        assert abs(n.z2 - (R * m.z2 - shift)) < 1e-6 * scale * (size + abs(m.z2))
        assert abs(n.z3 - R * m.z3) < 1e-6 * scale * size and n.r == pytest.approx(scale * m.r, rel=1e-6)


def test_path_msp_rejects_fixed_pivots_beyond_50_sizes():
    """A fixed pivot given 40 sizes (RMS radius of the sampled curve) from its centre is kept; at 60 sizes every
    minimum is rejected and path synthesis refuses."""
    curve = noisy_curve(1)
    zs = curve.sample(64)
    size = np.sqrt(np.mean(np.abs(zs - zs.mean()) ** 2))
    near, far = zs.mean() + 40 * size, zs.mean() + 60 * size
    kept = path_msp(curve, MixedConstraints(fixed_pivot=(near.real, near.imag)))[0]
    assert kept.fixed_pivot == pytest.approx(near, abs=1e-12) and kept.r > 30 * size
    with pytest.raises(UnderconstrainedError, match="found no input link"):
        path_msp(curve, MixedConstraints(fixed_pivot=(far.real, far.imag)))
