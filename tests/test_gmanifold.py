import numpy as np
import pytest

from linkage_lab.dyads import dyad_from_q
from linkage_lab.gmanifold import G1, G2, fit_manifold, intersect_pencil, manifold_rows
from linkage_lab.mechanisms import random_grashof_fourbar
from linkage_lab.quaternion import to_quaternion


@pytest.mark.parametrize("seed", range(10))
def test_five_exact_poses_give_back_both_dyads(seed):
    rng = np.random.default_rng(seed)
    fb = random_grashof_fourbar(rng)
    phi = np.sort(rng.uniform(0, 2 * np.pi, 5))
    P, zeta = fb.coupler_pose(phi, fb.circuits()[0].sign)
    fit = fit_manifold(manifold_rows(to_quaternion(P.real, P.imag, zeta)))
    dyads = [dyad_from_q(q) for q in intersect_pencil(fit.pencil)]
    dyads = [d for d in dyads if d is not None and d.type == "RR"]
    for true in (fb.input, fb.output):
        err = min(max(abs(d.fixed_pivot - true.fixed_pivot), abs(d.moving_pivot - true.moving_pivot),
                      abs(d.length - true.length)) for d in dyads)
        assert err < 1e-8


def test_pencil_intersection_finds_all_four_real_points_in_any_chart(rng):
    # a pencil spanned by four known solutions' combinations: build q's from 4 RR dyads of
    # 5 exact poses, then rotate the pencil basis so no coordinate chart is special
    fb = random_grashof_fourbar(rng)
    phi = np.sort(rng.uniform(0, 2 * np.pi, 5))
    P, zeta = fb.coupler_pose(phi, fb.circuits()[0].sign)
    fit = fit_manifold(manifold_rows(to_quaternion(P.real, P.imag, zeta)))
    base = intersect_pencil(fit.pencil)
    for _ in range(5):
        Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        again = intersect_pencil(fit.pencil @ Q)
        assert len(again) == len(base)
        for q in base:
            assert min(1 - abs(q @ r) for r in again) < 1e-10
    for q in base:
        assert abs(q @ G1 @ q) < 1e-12 and abs(q @ G2 @ q) < 1e-12


def test_roots_on_the_line_at_infinity_of_a_chart_are_not_missed(rng):
    # basis the pencil by two of its own solutions: both have lambda_3 = 0, the line that
    # the affine chart lambda_3 = 1 sends to infinity
    fb = random_grashof_fourbar(rng)
    phi = np.sort(rng.uniform(0, 2 * np.pi, 5))
    P, zeta = fb.coupler_pose(phi, fb.circuits()[0].sign)
    fit = fit_manifold(manifold_rows(to_quaternion(P.real, P.imag, zeta)))
    base = intersect_pencil(fit.pencil)
    assert len(base) >= 2
    third = fit.pencil @ np.linalg.svd((fit.pencil.T @ np.stack(base[:2], axis=1)).T)[2][-1]
    again = intersect_pencil(np.stack([base[0], base[1], third], axis=1))
    assert len(again) == len(base)
    for q in base:
        assert min(1 - abs(q @ r) for r in again) < 1e-10


def test_fit_does_not_depend_on_the_turn_of_the_fixed_frame(rng):
    P = rng.normal(size=7) + 1j * rng.normal(size=7)
    zeta = rng.uniform(-np.pi, np.pi, 7)
    P -= P.mean()
    s1 = fit_manifold(manifold_rows(to_quaternion(P.real, P.imag, zeta))).singular_values
    beta = 0.7
    Pr = P * np.exp(1j * beta)
    s2 = fit_manifold(manifold_rows(to_quaternion(Pr.real, Pr.imag, zeta + beta))).singular_values
    assert np.allclose(s1, s2, atol=1e-12)
