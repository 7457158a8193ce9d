import numpy as np
import pytest

from linkage_lab.dyads import (dyad_from_q, meets_constraint, motion_constraint_rows, q_from_pr, q_from_rp,
                               q_from_rr)
from linkage_lab.gmanifold import manifold_rows, quadric_residuals
from linkage_lab.problem import MotionConstraint
from linkage_lab.quaternion import from_quaternion, to_quaternion


def test_quaternion_round_trip(rng):
    x, y, zeta = rng.normal(size=(3, 50))
    zeta = np.mod(zeta, 2 * np.pi) - np.pi
    back = from_quaternion(to_quaternion(x, y, zeta))
    assert np.allclose(back, (x, y, zeta))


def test_rr_coefficients_vanish_on_every_pose_of_the_dyad(rng):
    a0, w, l = 0.3 - 1j, 1 + 2j, 2.5
    phi, zeta = rng.uniform(0, 2 * np.pi, (2, 20))
    d = a0 + l * np.exp(1j * phi) - w * np.exp(1j * zeta)
    A = manifold_rows(to_quaternion(d.real, d.imag, zeta))
    q = q_from_rr(a0, w, l)
    assert np.abs(A @ q).max() < 1e-12
    assert np.abs(quadric_residuals(q)).max() < 1e-12


def test_pr_coefficients_vanish_on_every_pose_of_the_dyad(rng):
    L = (0.6, 0.8, -1.3)
    w = 0.4 - 0.7j
    s, zeta = rng.uniform(-3, 3, (2, 20))
    B = -L[2] * complex(L[0], L[1]) + s * complex(-L[1], L[0])
    d = B - w * np.exp(1j * zeta)
    A = manifold_rows(to_quaternion(d.real, d.imag, zeta))
    assert np.abs(A @ q_from_pr(L, w)).max() < 1e-12
    dy = dyad_from_q(q_from_pr(L, w))
    assert dy.type == "PR" and dy.moving_pivot == pytest.approx(w) and np.allclose(dy.line, L)


def test_rp_coefficients_vanish_on_every_pose_of_the_dyad(rng):
    M = (0.28, -0.96, 0.5)
    C = 1.2 + 0.3j
    s, zeta = rng.uniform(-3, 3, (2, 20))
    w = -M[2] * complex(M[0], M[1]) + s * complex(-M[1], M[0])  # moving-line points that sit at C
    d = C - w * np.exp(1j * zeta)
    A = manifold_rows(to_quaternion(d.real, d.imag, zeta))
    assert np.abs(A @ q_from_rp(C, M)).max() < 1e-12
    dy = dyad_from_q(q_from_rp(C, M))
    assert dy.type == "RP" and dy.fixed_pivot == pytest.approx(C) and np.allclose(dy.line, M)


def test_rr_round_trip_through_q():
    dy = dyad_from_q(-3.7 * q_from_rr(-2 + 0.5j, 0.25 - 1j, 1.75))
    assert dy.type == "RR"
    assert dy.fixed_pivot == pytest.approx(-2 + 0.5j)
    assert dy.moving_pivot == pytest.approx(0.25 - 1j)
    assert dy.length == pytest.approx(1.75)


def test_negative_squared_length_is_no_dyad():
    q = q_from_rr(0j, 0j, 1.0)
    q[7] = 1.0  # l^2 = -4
    assert dyad_from_q(q) is None


def test_motion_constraint_rows_hold_for_matching_rr_dyads():
    on_line = MotionConstraint("fixed_pivot_on_line", through=((-4, 1), (1, 4)))
    at = MotionConstraint("fixed_pivot_at", point=(0.5, 2.0))
    moving = MotionConstraint("moving_pivot_on_line", through=((0, 0), (1, 1)), frame="moving")
    q_line = q_from_rr(complex(-4, 1) + 0.3 * complex(5, 3), 0.2 + 0.2j, 1.0)
    C = motion_constraint_rows([on_line, moving])
    assert np.allclose(C @ q_line, 0)
    assert np.allclose(motion_constraint_rows([at]) @ q_from_rr(0.5 + 2j, 1 + 3j, 2.0), 0)
    assert not np.allclose(motion_constraint_rows([at]) @ q_from_rr(0.5 + 2.1j, 1 + 3j, 2.0), 0)


def test_prismatic_dyads_meet_line_rows_only_at_infinity():
    on_line = MotionConstraint("fixed_pivot_on_line", through=((-4, 1), (1, 4)))
    C = motion_constraint_rows([on_line])
    rp = dyad_from_q(q_from_rp(5 + 5j, (0.6, 0.8, 0.1)))  # fixed point (5, 5) is off the line
    assert abs(C @ rp.q) < 1e-15  # the row vanishes identically ...
    assert not meets_constraint(rp, on_line, 1e-6)  # ... but the constraint is not met
    L = on_line.line()
    pr = dyad_from_q(q_from_pr((L[1], -L[0], 0.3), 1 + 1j))  # slider line perpendicular to the line
    assert abs(C @ pr.q) < 1e-15
    assert not meets_constraint(pr, on_line, 1e-6)
