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
