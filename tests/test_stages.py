"""Each stage of Algorithm 1 on a stack of problems is the same stage on each problem alone.

synthesize() calls the stages for one problem, solve_batch() on stacks (leading batch axes);
where one problem takes a fast form (a cached pseudo-inverse, LAPACK without numpy's wrapper,
the pencil in plain floats) it must give the stacked, readable form's numbers.
"""

import numpy as np
import pytest

from linkage_lab.fourier import design_matrix, fit_descriptors, fit_task_curve, harmonic_set, lstsq
from linkage_lab.gmanifold import fit_manifold, intersect_pencils, manifold_rows, pencil_points
from linkage_lab.mechanisms import random_problems
from linkage_lab.orientation import eq17_system, msp_from_unknowns, solve_msp
from linkage_lab.parameters import chord_parameters
from linkage_lab.problem import MixedConstraints
from linkage_lab.quaternion import to_quaternion


def _stack(m, n, count, seed, noise=0.02):
    pose = list(range(0, m + n, max(1, (m + n) // m)))[:m] if n else list(range(m))
    cases = list(random_problems(m, n, count, np.random.default_rng(seed), alternate_sense=False,
                                 pose_indices=pose, noise=noise))
    z = np.array([p.z for _, p in cases])
    a = np.array([p.angles for _, p in cases])
    return z, a, np.array(pose)


@pytest.mark.parametrize("shape", [(5, 7), (6, 3), (3, 9)])
def test_task_curve_and_eq17_on_a_stack_are_each_problems(shape):
    z, a, pose = _stack(*shape, 15, seed=sum(shape))
    t, _ = chord_parameters(z)
    k = harmonic_set(z.shape[1])
    for omega in (2 * np.pi, -2 * np.pi):
        T, design = fit_descriptors(z, omega, t, k)
        np.testing.assert_array_equal(design, design_matrix(omega, t, k))
        e = np.exp(1j * omega * t)
        P = np.einsum("bnk,bk->bn", design, T)
        M, rhs, names = eq17_system(e[:, pose], P[:, pose], np.exp(1j * a[:, pose]))
        z1, z2, z3, ok = msp_from_unknowns(lstsq(M, rhs), names)
        assert ok.all()
        for i in range(len(z)):
            curve = fit_task_curve(z[i], omega, t=t[i])
            np.testing.assert_allclose(T[i], curve.T, atol=1e-10)  # pseudo-inverse alone, QR on the stack
            msp = solve_msp(curve, pose, a[i, pose])
            np.testing.assert_allclose([z1[i], z2[i], z3[i]], [msp.z1, msp.z2, msp.z3], atol=1e-9)


def test_eq17_with_a_mic_on_a_stack_is_each_problems():
    z, a, pose = _stack(2, 6, 10, seed=4)
    mic = MixedConstraints(fixed_pivot=(0.3, -0.2))
    t, _ = chord_parameters(z)
    T, design = fit_descriptors(z, 2 * np.pi, t, harmonic_set(z.shape[1]))
    e, P = np.exp(2j * np.pi * t), np.einsum("bnk,bk->bn", design, T)
    M, rhs, names = eq17_system(e[:, pose], P[:, pose], np.exp(1j * a[:, pose]), mic)
    assert names == ("w2", "w3")
    z1, z2, z3, _ = msp_from_unknowns(lstsq(M, rhs), names, mic)
    for i in range(len(z)):
        msp = solve_msp(fit_task_curve(z[i], t=t[i]), pose, a[i, pose], mic)
        np.testing.assert_allclose([z1[i], z3[i]], [msp.z1, msp.z3], atol=1e-9)
        assert z2 == msp.z2 == -(0.3 - 0.2j)


@pytest.mark.parametrize("N", [5, 7, 12])
def test_the_g_manifold_fit_and_the_pencil_on_a_stack_are_each_problems(N):
    rng = np.random.default_rng(N)
    z = rng.normal(size=(2, 20, N)) + 1j * rng.normal(size=(2, 20, N))
    zeta = rng.uniform(-3, 3, size=(2, 20, N))
    A = manifold_rows(to_quaternion(z.real, z.imag, zeta))
    fits = fit_manifold(A)
    q, valid = intersect_pencils(fits.pencil)
    free = fits.free_directions
    assert free.shape == (2, 20)
    counts = set()
    for s in range(2):
        for i in range(20):
            one = fit_manifold(A[s, i])
            np.testing.assert_allclose(fits.singular_values[s, i], one.singular_values, atol=1e-12)
            # the same pencil (a subspace): its projector
            np.testing.assert_allclose(fits.pencil[s, i] @ fits.pencil[s, i].T, one.pencil @ one.pencil.T, atol=1e-9)
            assert free[s, i] == one.free_directions
            fast = np.array(pencil_points(one.pencil)).reshape(-1, 8)
            slow = q[s, i][valid[s, i]]
            assert len(fast) == len(slow)
            assert all(np.abs(np.abs(slow @ f) - 1).min() < 1e-9 for f in fast)
            counts.add(len(fast))
    assert len(counts) >= 2


def test_the_frame_of_a_stack_is_each_problems_frame_and_moves_dyads_as_dyad_out():
    from linkage_lab.dyads import Dyad, q_from_rr
    from linkage_lab.frame import Frame

    rng = np.random.default_rng(12)
    z = (rng.normal(size=(20, 9)) + 1j * rng.normal(size=(20, 9))) * rng.uniform(1e-3, 1e3, (20, 1)) \
        + rng.normal(size=(20, 1)) * 50
    z[3] = 2 - 1j  # all at one point: scale 1
    stack = Frame.of(z)
    for i in range(len(z)):
        one = Frame.of(z[i])
        assert isinstance(one.center, complex) and isinstance(one.scale, float)
        assert one.center == stack.center[i] and one.scale == stack.scale[i]
        d = z[i] - z[i].mean()
        rms = np.sqrt(np.vdot(d, d).real / len(d))  # the RMS radius, written another way
        assert one.scale == pytest.approx(rms if i != 3 else 1.0, rel=1e-14)
        np.testing.assert_allclose(stack.point_in(z)[i], one.point_in(z[i]), rtol=0, atol=0)
    # RR dyads of the computation's coordinates, 4 a problem: the stacked read-out is dyad_out's
    fixed = rng.normal(size=(20, 4)) + 1j * rng.normal(size=(20, 4))
    moving = rng.normal(size=(20, 4)) + 1j * rng.normal(size=(20, 4))
    length = rng.uniform(0.1, 3, (20, 4))
    F, M, L, Q = stack.rr_out(fixed, moving, length)
    for i in range(len(z)):
        one = Frame.of(z[i])
        for k in range(4):
            d = one.dyad_out(Dyad("RR", q_from_rr(fixed[i, k], moving[i, k], length[i, k]), complex(fixed[i, k]),
                                  complex(moving[i, k]), float(length[i, k])))
            assert abs(d.fixed_pivot - F[i, k]) <= 1e-12 * abs(F[i, k]) + 1e-300
            assert abs(d.moving_pivot - M[i, k]) <= 1e-12 * abs(M[i, k])
            assert d.length == pytest.approx(L[i, k], rel=1e-14)
            np.testing.assert_allclose(d.q, Q[i, k], rtol=1e-9, atol=1e-12)
            # and q is the unit coefficient vector of the dyad moved out (Eq. 30, independent of both forms)
            truth = q_from_rr(d.fixed_pivot, d.moving_pivot, d.length)
            np.testing.assert_allclose(Q[i, k], truth / np.linalg.norm(truth), rtol=1e-9, atol=1e-12)


def test_a_stack_of_frames_refuses_points_without_its_leading_axes():
    from linkage_lab.frame import Frame

    stack = Frame.of(np.array([[0, 1, 2j], [0, 2, 4j], [1, 1j, 0]]))
    assert stack.point_in(np.zeros((3, 5), complex)).shape == (3, 5)
    for bad in (np.zeros(3, complex)[None], np.zeros((5, 3), complex), np.zeros(3, complex)[:2]):
        with pytest.raises(ValueError, match="leading axes"):
            stack.point_out(bad)
