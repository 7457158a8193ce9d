"""Chapters 2, 5 and 6, path harmonics: coupler spectra, task-curve fits, Eqs. 4-17 on a simulated linkage.
"""

from __future__ import annotations

import numpy as np

from ..fourbar import FourBar
from ..fourier import fit_task_curve
from ..mechanisms import fourbar_from_points
from ..orientation import solve_msp
from ..parameters import chord_parameters, open_chord_parameters
from .kinematics import design_msp, paper_default
from .widgets import live, require_ipywidgets

__all__ = ["coupler_spectrum", "harmonic_fit", "harmonics_widget", "relation_check", "relation_widget",
           "harmonic_relations", "plot_descriptor_families"]


def coupler_spectrum(fourbar: FourBar | None = None, count: int = 256, circuit: int | None = None):
    """Fourier descriptors P_k of a coupler curve at uniform crank angle (Eq. 3).

    The crank turns once at constant speed (ω = 2π, t = φ / 2π), so the
    coupler point sampled at ``count`` even crank angles gives the P_k by the
    discrete Fourier transform. By default Example 1's mechanism on the
    paper's circuit (:func:`~linkage_lab.mechanisms.example1_circuit`); for another linkage circuit 0.

    Parameters
    ----------
    fourbar : FourBar, optional
        A linkage whose input turns fully; Example 1's mechanism by default.
    count : int
        Crank angles sampled over the turn (descriptors -count/2 .. count/2 - 1).
    circuit : int, optional
        Index in ``fourbar.circuits()`` (:func:`~linkage_lab.course.kinematics.paper_default`).

    Returns
    -------
    k : ndarray of int
        Frequency indices -count/2 .. count/2 - 1, sorted (not in FFT order).
    P : ndarray of complex
        Descriptors P_k.

    Examples
    --------
    >>> k, P = coupler_spectrum()
    >>> mag = dict(zip(k.tolist(), np.abs(P)))
    >>> bool(mag[1] > mag[2] > mag[5] > 100 * mag[12])
    True
    """
    fb, circuit = paper_default(fourbar, circuit)
    c = fb.circuits()[circuit]
    if c.arc is not None:
        raise ValueError("the input of this linkage does not turn fully: no uniform-crank spectrum")
    phi = 2 * np.pi * np.arange(count) / count
    P, _ = fb.coupler_pose(phi, c.sign)
    Pk = np.fft.fft(P) / count
    k = np.fft.fftfreq(count, 1.0 / count).astype(int)
    order = np.argsort(k)
    return k[order], Pk[order]


def harmonic_fit(p: int, t_max: float | None = None, points: int = 12, fourbar: FourBar | None = None,
                 span: float = 0.85, dense: int = 400, circuit: int | None = None) -> dict:
    """Fit a task curve with harmonics -p..p through points of a real coupler curve.

    ``points`` positions are taken along ``span`` of one crank turn of the
    linkage (Example 1's mechanism on the paper's circuit by default, at even
    crank steps; circuit 0 of another ``fourbar``), and the
    task curve of Eq. 18 is fitted to them with chord-length parameters
    scaled to end at ``t_max`` (the closing-chord choice when None). The fit
    is judged against the true coupler curve between the first and the last
    point: the largest distance of the fitted arc to the true arc, both
    sampled at the same crank fraction.

    Parameters
    ----------
    p : int
        Harmonics -p..p (2p + 1 descriptors, at most ``points``).
    t_max : float, optional
        The last point's parameter; None: the closing-chord choice of :func:`~linkage_lab.fourier.chord_parameters`.
    points : int
        Positions taken along the coupler curve.
    fourbar : FourBar, optional
        Example 1's mechanism by default.
    span : float
        The part of a crank turn the points cover.
    dense : int
        Samples of the true and fitted arcs compared.
    circuit : int, optional
        Index in ``fourbar.circuits()``.

    Returns
    -------
    dict
        ``curve`` (TaskCurve), ``z`` (the points), ``true`` (true arc),
        ``fitted`` (fitted arc), ``rms_at_points``, ``max_deviation``,
        ``t_max``, ``harmonics``.

    Examples
    --------
    >>> f = harmonic_fit(3)
    >>> f["harmonics"].tolist(), round(f["t_max"], 3)
    ([-3, -2, -1, 0, 1, 2, 3], 0.88)
    >>> bool(f["max_deviation"] < 0.15 < harmonic_fit(1)["max_deviation"])
    True
    """
    fb, circuit = paper_default(fourbar, circuit)
    c = fb.circuits()[circuit]
    frac = np.linspace(0.0, span, points)  # even crank steps
    z, _ = fb.coupler_pose(2 * np.pi * frac, c.sign)
    t_end = chord_parameters(z)[1] if t_max is None else float(t_max)
    t = open_chord_parameters(z, t_end)  # chord lengths, the last position at t_end
    k = np.arange(-p, p + 1)
    if len(k) > points:
        raise ValueError(f"{len(k)} descriptors need at least {len(k)} points, got {points}")
    curve = fit_task_curve(z, t=t, t_max=t_end, harmonics=k)
    s = np.linspace(0, span, dense)
    true, _ = fb.coupler_pose(2 * np.pi * s, c.sign)
    fitted = curve(np.linspace(0.0, t_end, 2 * dense))
    rms = float(np.sqrt(np.mean(np.abs(curve(t) - z) ** 2)))
    deviation = np.abs(true[:, None] - fitted[None, :]).min(axis=1).max()
    return {"curve": curve, "z": z, "true": true, "fitted": fitted, "rms_at_points": rms,
            "max_deviation": float(deviation), "t_max": t_end, "harmonics": k}


def harmonics_widget(points: int = 12):
    """Sliders for p and t_max re-fitting the task curve of :func:`harmonic_fit` (chapter 5).

    Each change re-runs :func:`harmonic_fit` and redraws it with
    :func:`~linkage_lab.plotting.plot_harmonic_fit`.

    Parameters
    ----------
    points : int
        Positions taken along Example 1's coupler curve (p goes up to (points - 1) / 2).

    Returns
    -------
    ipywidgets.VBox
        The sliders and the figure; ``.summary`` holds the dict of the last fit,
        ``.message`` its line, ``.controls`` the sliders.

    Examples
    --------
    One harmonic each side cannot follow the arc that three follow:

    >>> import contextlib, io
    >>> import matplotlib; matplotlib.use("Agg")
    >>> with contextlib.redirect_stdout(io.StringIO()):
    ...     box = harmonics_widget()
    >>> box.message
    'rms at points 0.0570, max deviation from the true curve 0.0894'
    >>> with contextlib.redirect_stdout(io.StringIO()):
    ...     box.controls["p"].value = 1
    >>> round(box.summary["max_deviation"], 4)
    0.3183
    """
    w = require_ipywidgets()
    p = w.IntSlider(value=3, min=1, max=(points - 1) // 2, description="p")
    t_max = w.FloatSlider(value=0.86, min=0.5, max=0.99, step=0.01, description="t_max")

    def compute(p, t_max):
        return harmonic_fit(p, t_max, points=points)

    def draw(s, plt):
        from ..plotting import plot_harmonic_fit

        plot_harmonic_fit(s)

    return live({"p": p, "t_max": t_max}, compute, draw,
                 lambda s: f"rms at points {s['rms_at_points']:.4f}, max deviation from the true curve "
                           f"{s['max_deviation']:.4f}")


def relation_check(fourbar: FourBar | None = None, count: int = 96, harmonics: int = 30, sense: int = 1,
                   phi_start: float = 0.4, poses=(3, 40, 77), circuit: int | None = None) -> dict:
    """Eqs. 13-17 verified on a simulated linkage.

    The coupler is sampled at ``count`` true crank angles φ = φ_start ± 2π t,
    a task curve with ``harmonics`` descriptors each side is fitted (so it is
    the coupler curve to machine precision), and (Example 1's mechanism on
    the paper's circuit by default)

    * Eq. 16 with the design MSP gives the coupler angle: ``eq16_error``;
    * the bracket z2 + z3 e^{jωt} + P(t) has constant modulus r: ``bracket_spread``;
    * Eq. 17 solved from three poses gives back the design MSP: ``msp_error``.

    Parameters
    ----------
    fourbar : FourBar, optional
        A linkage whose input turns fully; Example 1's mechanism by default.
    count : int
        Samples over one crank turn.
    harmonics : int
        Descriptors each side of the fitted task curve.
    sense : int
        +1: the crank turns counter-clockwise; -1 clockwise.
    phi_start : float
        The crank's angle at t = 0.
    poses : tuple of int
        The samples used as the three poses of Eq. 17.
    circuit : int, optional
        Index in ``fourbar.circuits()``.

    Returns
    -------
    dict
        ``eq16_error``, ``bracket_spread``, ``msp_error``, ``r``; the samples
        ``t``, ``P``, ``zeta``, ``zeta_eq16``, ``modulus``; the ``curve``, the
        ``design`` and ``fitted`` MSP, the ``fourbar`` and the ``poses``.

    Examples
    --------
    >>> c = relation_check()
    >>> bool(c["eq16_error"] < 1e-6 and c["bracket_spread"] < 1e-6 and c["msp_error"] < 1e-6)
    True
    """
    fb, index = paper_default(fourbar, circuit)
    circuit = fb.circuits()[index]
    if circuit.arc is not None:
        raise ValueError("the input of this linkage does not turn fully")
    t = np.arange(count) / count
    phi = phi_start + sense * 2 * np.pi * t
    P, zeta = fb.coupler_pose(phi, circuit.sign)
    curve = fit_task_curve(P, omega=sense * 2 * np.pi, t=t, t_max=t[-1], harmonics=np.arange(-harmonics, harmonics + 1))
    z1, z2, z3 = design_msp(fb, phi_start, circuit.sign)
    rhs = z1 * (z2 + z3 * np.exp(1j * curve.omega * t) + curve(t))
    bracket = rhs / z1
    poses = np.asarray(poses)
    msp = solve_msp(curve, poses, zeta[poses])
    return {"t": t, "P": P, "zeta": zeta, "curve": curve, "design": (z1, z2, z3), "fitted": msp,
            "zeta_eq16": np.angle(rhs), "modulus": np.abs(rhs),
            "eq16_error": float(np.abs(rhs - np.exp(1j * zeta)).max()),
            "bracket_spread": float(np.ptp(np.abs(bracket))), "r": float(1 / abs(z1)),
            "msp_error": float(max(abs(msp.z1 - z1), abs(msp.z2 - z2), abs(msp.z3 - z3))),
            "fourbar": fb, "poses": poses}


def relation_widget():
    """Sliders changing the crank length and coupler point of Example 1's linkage (chapter 6).

    Each change re-simulates the linkage and re-runs :func:`relation_check`;
    a linkage whose crank cannot turn fully is refused in one line.

    Returns
    -------
    ipywidgets.VBox
        ``.summary`` holds the last check (None after a refusal), ``.message`` its line.

    Examples
    --------
    >>> import contextlib, io
    >>> import matplotlib; matplotlib.use("Agg")
    >>> with contextlib.redirect_stdout(io.StringIO()):
    ...     box = relation_widget()
    >>> round(box.summary["r"], 4), bool(box.summary["eq16_error"] < 1e-9)
    (3.6056, True)
    >>> with contextlib.redirect_stdout(io.StringIO()):
    ...     box.controls["l2"].value = 2.5
    >>> box.summary, box.message
    (None, 'ValueError: with the crank 2.5 times as long the crank does not turn fully (double-rocker)')
    """
    w = require_ipywidgets()
    l2 = w.FloatSlider(value=1.0, min=0.5, max=2.5, step=0.1, description="crank x")
    px = w.FloatSlider(value=1.0, min=-1.0, max=3.0, step=0.1, description="P x")
    py = w.FloatSlider(value=-1.0, min=-3.0, max=1.0, step=0.1, description="P y")

    def compute(l2, px, py):
        fb = fourbar_from_points((-3, 0), (-3 + l2, l2), (2, 1), (-1, 4), (px, py))
        if not fb.circuits() or fb.circuits()[0].arc is not None:
            raise ValueError(f"with the crank {l2:.1f} times as long the crank does not turn fully ({fb.grashof()})")
        return relation_check(fb)

    def draw(s, plt):
        from ..plotting import plot_relation_check

        plot_relation_check(s)

    return live({"l2": l2, "px": px, "py": py}, compute, draw,
                 lambda s: f"r = {s['r']:.4f}, max |e^(j zeta) - Eq. 16| = {s['eq16_error']:.1e}, "
                           f"|MSP fitted - design| = {s['msp_error']:.1e}")


def harmonic_relations(fourbar: FourBar | None = None, phi_start: float = 0.4, count: int = 128,
                       circuit: int | None = None) -> dict:
    """Eqs. 4-6 and 10-12 checked harmonic by harmonic on a simulated crank-driven linkage.

    The coupler is sampled at ``count`` even crank angles φ = φ_start + 2π t.
    With θ1 the ground line's angle, λ the coupler line AB's angle from it, r
    and α the coupler point's distance and angle from A along AB, and
    δ = ζ - (θ1 + λ) the frame's constant offset, the discrete Fourier
    transform gives C_k e^{jkφ0} (of e^{jλ}, Eq. 1), P_k (Eq. 3) and C*_k
    (of e^{jζ}, Eq. 8). Returned: the largest violation of Eqs. 4-6 and of
    Eqs. 10-12 over all harmonics, and the design parameters. ``k`` and the
    descriptors are sorted by k (-count/2 .. count/2 - 1), ready to draw.

    Parameters
    ----------
    fourbar : FourBar, optional
        Example 1's mechanism by default.
    phi_start : float
        The crank's angle at t = 0.
    count : int
        Samples over one crank turn.
    circuit : int, optional
        Index in ``fourbar.circuits()``.

    Returns
    -------
    dict
        ``eqs_4_6`` and ``eqs_10_12`` (largest violations), ``k``, ``C``, ``P``,
        ``C_star`` (sorted by k), the design parameters ``theta1``, ``phi0``,
        ``l2``, ``r``, ``alpha``, ``delta`` and the MSP ``z``.

    Examples
    --------
    >>> h = harmonic_relations()
    >>> bool(h["eqs_4_6"] < 1e-9 and h["eqs_10_12"] < 1e-9), round(h["r"], 4), round(h["l2"], 4)
    (True, 3.6056, 1.4142)
    """
    fb, circuit = paper_default(fourbar, circuit)
    c = fb.circuits()[circuit]
    t = np.arange(count) / count
    phi_abs = phi_start + 2 * np.pi * t
    conf = fb.pivots(phi_abs, np.full(count, c.sign))
    A0, B0 = conf["fixed"]
    A, B = conf["moving"]
    P, zeta = conf["point"], conf["angle"]
    theta1 = float(np.angle(B0 - A0))
    l2 = fb.input.length
    lam = np.angle(B - A) - theta1
    rvec = (P - A) / np.exp(1j * (theta1 + lam))  # r e^{jα}, constant
    r, alpha = float(np.abs(rvec).mean()), float(np.angle(rvec.mean()))
    delta = float(np.angle(np.exp(1j * (zeta - theta1 - lam)).mean()))
    phi0 = phi_start - theta1  # crank angle from the ground line at t = 0
    dft = lambda f: np.fft.fft(f) / count
    Ck = dft(np.exp(1j * lam))  # C_k e^{jkφ0}
    Pk = dft(P)
    Cs = dft(np.exp(1j * zeta))
    k = np.fft.fftfreq(count, 1.0 / count).astype(int)
    rot = r * np.exp(1j * (alpha + theta1))
    model = Ck * rot + np.where(k == 0, A0, 0) + np.where(k == 1, l2 * np.exp(1j * (theta1 + phi0)), 0)
    z1, z2, z3 = np.exp(1j * (delta - alpha)) / r, -A0, -l2 * np.exp(1j * theta1) * np.exp(1j * phi0)
    model_star = (Pk + np.where(k == 0, z2, 0) + np.where(k == 1, z3, 0)) * z1
    order = np.argsort(k)
    return {"k": k[order], "C": Ck[order], "P": Pk[order], "C_star": Cs[order],
            "eqs_4_6": float(np.abs(model - Pk).max()),
            "eqs_10_12": float(np.abs(model_star - Cs).max()), "theta1": theta1, "phi0": phi0, "l2": l2,
            "r": r, "alpha": alpha, "delta": delta, "z": (complex(z1), complex(z2), complex(z3))}


def plot_descriptor_families(h: dict, axes=None, p_max: int = 8):
    """The three descriptor families of :func:`harmonic_relations`, sorted by k, none hidden.

    Left: |C_k| (large open circles), |C*_k| (dots inside them: Eq. 9 makes
    |C*_k| = |C_k|, so the two curves coincide and both are marked) and |P_k|.
    Right: |C*_k| / |P_k| against k, the constant 1 / r = |z1| away from
    k = 0, 1 (Eq. 12).

    Parameters
    ----------
    h : dict
        A :func:`harmonic_relations` result.
    axes : pair of matplotlib Axes, optional
    p_max : int
        Harmonics -p_max..p_max drawn.

    Returns
    -------
    pair of matplotlib Axes

    Examples
    --------
    The right panel's points all lie on 1 / r (Eq. 12):

    >>> import matplotlib; matplotlib.use("Agg")
    >>> h = harmonic_relations()
    >>> left, right = plot_descriptor_families(h)
    >>> ratio = right.lines[0].get_ydata()
    >>> len(ratio), bool(np.allclose(ratio, 1 / h["r"]))
    (15, True)
    """
    import matplotlib.pyplot as plt

    if axes is None:
        _, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    a, b = axes
    k = np.asarray(h["k"])
    keep = np.abs(k) <= p_max
    order = np.argsort(k[keep])
    kk = k[keep][order]
    mag = {name: np.maximum(np.abs(np.asarray(h[key])[keep][order]), 1e-17)
           for name, key in (("C", "C"), ("P", "P"), ("Cs", "C_star"))}
    a.semilogy(kk, mag["C"], "o-", ms=10, mfc="none", color="C0", label="|C_k| (coupler angle, Eq. 1)")
    a.semilogy(kk, mag["Cs"], ".", ms=5, color="C3", label="|C*_k| (orientation, Eq. 8) = |C_k|")
    a.semilogy(kk, mag["P"], "s-", ms=4, color="C1", label="|P_k| (path, Eq. 3)")
    a.set_xlabel("harmonic k")
    a.set_ylabel("modulus")
    a.set_title("descriptors, sorted by k")
    a.legend(loc="lower center", fontsize=8)
    ratio = mag["Cs"] / mag["P"]
    a_side = (kk != 0) & (kk != 1)
    b.plot(kk[a_side], ratio[a_side], "o", color="C3", label="|C*_k| / |P_k|, k ≠ 0, 1")
    b.plot(kk[~a_side], ratio[~a_side], "x", color="0.4", ms=8, label="k = 0, 1 (Eqs. 10-11)")
    b.axhline(1 / h["r"], color="C2", lw=1, label=f"1 / r = {1 / h['r']:.4f}")
    b.set_xlabel("harmonic k")
    b.set_title("Eq. 12: C*_k = P_k z1")
    b.legend(loc="best", fontsize=8)
    return axes
