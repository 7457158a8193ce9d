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
