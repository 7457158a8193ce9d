import numpy as np
import pytest

from linkage_lab.fourier import chord_parameters, fit_task_curve, harmonic_set


def test_chord_parameters_close_the_polygon():
    z = np.array([0, 3, 3 + 4j])
    t, t_max = chord_parameters(z)
    # chords 3 and 4, closing chord 5: t = [0, 3/12, 7/12]
    assert np.allclose(t, [0, 0.25, 7 / 12])
    assert t_max == pytest.approx(7 / 12)


@pytest.mark.parametrize("count, expected", [(4, [-1, 0, 1, 2]), (5, [-2, -1, 0, 1, 2]), (6, [-2, -1, 0, 1, 2]),
                                             (11, list(range(-5, 6))), (30, list(range(-5, 6)))])
def test_harmonic_set(count, expected):
    assert harmonic_set(count).tolist() == expected


def test_harmonic_set_refuses_three_positions():
    with pytest.raises(ValueError, match="at least 4"):
        harmonic_set(3)


def test_four_positions_are_interpolated_by_the_unsymmetric_set():
    z = np.array([0, 1 + 0.2j, 1.5 + 1j, 0.3 + 1.1j])
    curve = fit_task_curve(z)
    assert np.allclose(curve(curve.t), z, atol=1e-12)


def test_known_trigonometric_curve_is_recovered_in_both_senses():
    t = np.linspace(0, 0.85, 12)
    for omega in (2 * np.pi, -2 * np.pi):
        z = 0.5 + 2 * np.exp(1j * omega * t) + 0.3j * np.exp(-2j * omega * t)
        curve = fit_task_curve(z, omega=omega, t=t)
        assert curve.descriptor(1) == pytest.approx(2)
        assert curve.descriptor(-2) == pytest.approx(0.3j)
        assert curve.descriptor(0) == pytest.approx(0.5)


# -- LAPACK's gelsy directly, and the design matrices both senses share ----------------------------
from linkage_lab import fourier  # noqa: E402
from linkage_lab.fourier import lstsq  # noqa: E402


@pytest.mark.parametrize("shape", [(12, 11), (5, 3), (4, 4), (30, 7)])
def test_lstsq_is_numpys(shape):
    rng = np.random.default_rng(shape[0])
    M = rng.normal(size=shape) + 1j * rng.normal(size=shape)
    b = rng.normal(size=shape[0]) + 1j * rng.normal(size=shape[0])
    assert np.allclose(lstsq(M, b), np.linalg.lstsq(M, b, rcond=None)[0], atol=1e-12)
    assert np.allclose(lstsq(M.real, b.real), np.linalg.lstsq(M.real, b.real, rcond=None)[0], atol=1e-12)


def test_lstsq_leaves_rank_deficient_and_wide_systems_to_numpy():
    rng = np.random.default_rng(1)
    M = rng.normal(size=(6, 3)) + 0j
    M[:, 2] = M[:, 0] + M[:, 1]  # rank 2: the minimum-norm solution, as lstsq gives it
    b = rng.normal(size=6) + 0j
    assert np.allclose(lstsq(M, b), np.linalg.lstsq(M, b, rcond=None)[0], atol=1e-12)
    W = rng.normal(size=(3, 5)) + 0j
    assert np.allclose(lstsq(W, b[:3]), np.linalg.lstsq(W, b[:3], rcond=None)[0], atol=1e-12)


def test_both_senses_share_one_design_and_agree_with_a_fresh_fit():
    rng = np.random.default_rng(2)
    z = rng.normal(size=9) + 1j * rng.normal(size=9)
    fourier._DESIGNS.clear()
    ccw = fit_task_curve(z, 2 * np.pi)
    cw = fit_task_curve(z, -2 * np.pi)  # from the conjugates of the first one's matrices
    assert np.array_equal(cw.basis, np.conj(ccw.basis)) and not cw.basis.flags.writeable
    for curve, omega in ((ccw, 2 * np.pi), (cw, -2 * np.pi)):
        design = np.exp(1j * omega * np.multiply.outer(curve.t, curve.harmonics))
        assert np.allclose(curve.basis, design, atol=1e-15)
        assert np.allclose(curve.T, np.linalg.lstsq(design, z, rcond=None)[0], atol=1e-12)
        assert np.allclose(curve(curve.t), design @ curve.T, atol=1e-12)  # through the kept design
        assert np.allclose(curve.crank(), np.exp(1j * omega * curve.t), atol=0)
    again = fit_task_curve(z, -2 * np.pi)
    assert np.array_equal(again.T, cw.T)
    for i in range(fourier._DESIGNS_KEPT + 3):  # the store stays bounded
        fit_task_curve(rng.normal(size=6) + 1j * rng.normal(size=6))
    assert len(fourier._DESIGNS) <= fourier._DESIGNS_KEPT


def test_a_hand_built_curve_has_no_design():
    from linkage_lab.fourier import TaskCurve

    c = TaskCurve(np.arange(-1, 2), np.array([0, 1, 0.5j]), 2 * np.pi, np.array([0.0, 0.3, 0.6]), 0.6)
    assert c.basis is None
    assert np.allclose(c(c.t), np.exp(2j * np.pi * np.outer(c.t, c.harmonics)) @ c.T)
    assert np.allclose(c.crank([1]), np.exp(2j * np.pi * 0.3))
