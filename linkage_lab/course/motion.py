"""Chapter 4, motion synthesis: the pencil's quartic (Eq. 42) and noisy Burmester poses.
"""

from __future__ import annotations

import numpy as np

from ..fourbar import FourBar
from ..mechanisms import example1_circuit
from ..problem import Position, Problem
from .widgets import live, require_ipywidgets

__all__ = ["pencil_quartic", "perturbed_motion", "motion_widget"]


def pencil_quartic(pencil: np.ndarray) -> tuple[np.ndarray, list[np.ndarray]]:
    """Eq. 42 on the pencil q = λ1 v1 + λ2 v2 + λ3 v3 as one quartic, and its real roots.

    On the pencil both conditions of Eq. 42 are conics λᵀ Q λ = 0 of the
    projective plane. Setting λ = (s, t, 1), each is a quadratic in t whose
    coefficients are polynomials in s; their resultant in t is a quartic in s
    (the "quartic equation" of Sec. 4), and each real root s gives back the
    common t and so one dyad q.

    Parameters
    ----------
    pencil : ndarray (8, 3)
        A basis v1, v2, v3 of the pencil (:attr:`~linkage_lab.gmanifold.ManifoldFit.pencil`).

    Returns
    -------
    coefficients : ndarray (5,)
        The quartic in s, highest power first.
    qs : list of ndarray (8,)
        Unit q of each real root.

    Examples
    --------
    >>> from linkage_lab.gmanifold import G1, G2, fit_manifold, manifold_rows, quadric_residuals
    >>> from linkage_lab.quaternion import to_quaternion
    >>> rng = np.random.default_rng(0)
    >>> fit = fit_manifold(manifold_rows(to_quaternion(*rng.normal(size=(3, 5)))))
    >>> coeffs, qs = pencil_quartic(fit.pencil)
    >>> len(coeffs), all(np.abs(quadric_residuals(q)).max() < 1e-8 for q in qs)
    (5, True)
    """
    from numpy.polynomial import polynomial as P

    from ..gmanifold import G1, G2

    conics = [pencil.T @ G @ pencil for G in (G1, G2)]

    def t_coefficients(Q):
        # λ = (s, t, 1): Q00 s² + 2 Q01 s t + 2 Q02 s + Q11 t² + 2 Q12 t + Q22, as (a0, a1, a2) in t,
        # each a polynomial in s (lowest power first)
        a2 = np.array([Q[1, 1]])
        a1 = np.array([2 * Q[1, 2], 2 * Q[0, 1]])
        a0 = np.array([Q[2, 2], 2 * Q[0, 2], Q[0, 0]])
        return a0, a1, a2

    a0, a1, a2 = t_coefficients(conics[0])
    b0, b1, b2 = t_coefficients(conics[1])
    # resultant of two quadratics in t: (a2 b0 - a0 b2)² - (a2 b1 - a1 b2)(a1 b0 - a0 b1)
    u = P.polysub(P.polymul(a2, b0), P.polymul(a0, b2))
    v = P.polysub(P.polymul(a2, b1), P.polymul(a1, b2))
    w = P.polysub(P.polymul(a1, b0), P.polymul(a0, b1))
    res = P.polysub(P.polymul(u, u), P.polymul(v, w))
    res = np.concatenate([res, np.zeros(max(0, 5 - len(res)))])[:5]
    qs = []
    for s in np.roots(res[::-1]):
        if abs(s.imag) > 1e-7 * max(1.0, abs(s)):
            continue
        s = s.real
        # common root t: from the two quadratics, eliminate t² (linear in t)
        A0, A1, A2 = (P.polyval(s, c) for c in (a0, a1, a2))
        B0, B1, B2 = (P.polyval(s, c) for c in (b0, b1, b2))
        den = A1 * B2 - B1 * A2
        if abs(den) < 1e-14:
            continue
        t = (B0 * A2 - A0 * B2) / den
        q = pencil @ np.array([s, t, 1.0])
        qs.append(q / np.linalg.norm(q))
    return res[::-1], qs


def perturbed_motion(noise: float = 0.0, seed: int = 0, fourbar: FourBar | None = None, count: int = 5,
                     moc=()) -> dict:
    """Singular values and dyads of ``count`` poses of a linkage, perturbed by ``noise``.

    Poses are taken at even crank steps over 0.8 of a turn of the linkage
    (Example 1's by default, on Table 3's circuit; another linkage on its
    first circuit); ``noise`` (in units of the linkage's size) is
    added to x, y and, in radians, to ζ. With five exact poses (Burmester)
    three singular values vanish and the linkage's two dyads are found exactly.

    Parameters
    ----------
    noise : float
        Standard deviation of the noise: of x and y in units of the positions' RMS
        radius, of ζ in radians.
    seed : int
        Of the noise.
    fourbar : FourBar, optional
        The source linkage; Example 1's mechanism by default.
    count : int
        Poses (five or more).
    moc : tuple of MotionConstraint
        Motion constraints added to the problem.

    Returns
    -------
    dict
        ``problem``, ``fit`` (ManifoldFit of the first orientation set),
        ``singular_values``, ``dyads`` (found), ``true`` (the source dyads),
        ``nearest`` (distance of each source fixed pivot to the nearest found one).

    Examples
    --------
    >>> r = perturbed_motion(0.0)
    >>> bool(r["singular_values"][-3:].max() < 1e-10), bool(max(r["nearest"]) < 1e-8)
    (True, True)
    """
    from ..synthesis import synthesize

    circuit = example1_circuit() if fourbar is None else fourbar.circuits()[0]
    fb = circuit.linkage
    rng = np.random.default_rng(seed)
    phi = 2 * np.pi * 0.8 * np.arange(count) / (count - 1)
    P, zeta = fb.coupler_pose(phi, circuit.sign)
    size = float(np.sqrt(np.mean(np.abs(P - P.mean()) ** 2)))
    dz = noise * size * (rng.normal(size=count) + 1j * rng.normal(size=count))
    dzeta = noise * rng.normal(size=count)
    positions = tuple(Position(float(p.real), float(p.imag), float(a)) for p, a in zip(P + dz, zeta + dzeta))
    problem = Problem(positions, f"{count} poses, noise {noise:g}", motion_constraints=tuple(moc))
    result = synthesize(problem)
    fit = result.orientation_sets[0].fit
    rr = [d for d in result.dyads if d.type == "RR"]
    true = [fb.input, fb.output]
    nearest = [min((abs(d.fixed_pivot - t.fixed_pivot) for d in rr), default=np.inf) for t in true]
    return {"problem": problem, "result": result, "fit": fit, "singular_values": fit.singular_values,
            "dyads": result.dyads, "true": true, "nearest": nearest}


def motion_widget():
    """A noise slider on five poses: watch singular values and dyads move (chapter 8).

    Each change re-runs :func:`perturbed_motion` and redraws it with
    :func:`~linkage_lab.plotting.plot_motion_fit`.

    Returns
    -------
    ipywidgets.VBox
        ``.summary`` holds the last :func:`perturbed_motion`, ``.message`` its line,
        ``.controls`` the noise, seed and pose-count sliders.

    Examples
    --------
    Exact poses give Example 1's fixed pivots back; with noise 0.02 they move:

    >>> import contextlib, io
    >>> import matplotlib; matplotlib.use("Agg")
    >>> with contextlib.redirect_stdout(io.StringIO()):
    ...     box = motion_widget()
    >>> bool(max(box.summary["nearest"]) < 1e-9)
    True
    >>> with contextlib.redirect_stdout(io.StringIO()):
    ...     box.controls["noise"].value = 0.02
    >>> [round(v, 3) for v in box.summary["nearest"]]
    [0.155, 5.247]
    """
    w = require_ipywidgets()
    noise = w.FloatSlider(value=0.0, min=0.0, max=0.05, step=0.005, readout_format=".3f", description="noise")
    seed = w.IntSlider(value=0, min=0, max=9, description="seed")
    count = w.IntSlider(value=5, min=5, max=9, description="poses")

    def draw(s, plt):
        from ..plotting import plot_motion_fit

        plot_motion_fit(s)

    return live({"noise": noise, "seed": seed, "count": count},
                 lambda noise, seed, count: perturbed_motion(noise, seed, count=count), draw,
                 lambda s: "singular values " + ", ".join(f"{v:.2e}" for v in s["singular_values"])
                           + f"; {len(s['dyads'])} dyads; source pivots found within "
                           + ", ".join(f"{v:.3f}" for v in s["nearest"]))
