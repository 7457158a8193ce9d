"""Chapter 6, the parameters t_i: chord length is not crank time, and what that does to Eq. 16.
"""

from __future__ import annotations

import numpy as np

from ..fourbar import FourBar
from ..fourier import fit_task_curve
from ..parameters import chord_parameters
from ..orientation import solve_msp
from .kinematics import paper_default
from .widgets import live, require_ipywidgets

__all__ = ["chord_and_crank_time", "PARAMETRIZATIONS", "parametrization_check", "plot_parametrization",
           "plot_chord_and_crank_time", "parametrization_widget"]


def _arc_positions(fb: FourBar, circuit: int, points: int, span: float, sense: int = 1):
    """Coupler points and angles at ``points`` even crank steps over ``span`` of a turn, and their crank time."""
    c = fb.circuits()[circuit]
    if c.arc is not None:
        raise ValueError(f"the input of this {fb.grashof()} does not turn fully: it has no crank time")
    crank_time = np.linspace(0.0, span, points)
    z, zeta = fb.coupler_pose(sense * 2 * np.pi * crank_time, c.sign)
    return z, zeta, crank_time


def chord_and_crank_time(fourbar: FourBar | None = None, points: int = 12, span: float = 0.8,
                         circuit: int | None = None) -> dict:
    """Chord-length parameters t_i beside the true crank time of positions on a coupler curve.

    ``points`` positions are taken at even crank steps over ``span`` of a turn
    (crank time t = φ / 2π from the first). Eq. 16 holds with the crank time;
    the task curve gets the chord-length t_i with the closing chord
    (:func:`linkage_lab.fourier.chord_parameters`), which follow the arc length
    of the path, not the crank: where the coupler point is fast they run ahead.

    Parameters
    ----------
    fourbar : FourBar, optional
        A linkage whose input turns fully; Example 1's mechanism by default.
    points : int
        Positions, at even crank steps.
    span : float
        The part of a turn they cover.
    circuit : int, optional
        Index in ``fourbar.circuits()``.

    Returns
    -------
    dict
        ``z`` (positions), ``crank_time``, ``chord`` (t_i), ``chord_t_max``,
        ``max_gap`` (largest |chord - crank time|).

    Examples
    --------
    >>> d = chord_and_crank_time()
    >>> round(d["max_gap"], 3), round(d["chord_t_max"], 3)
    (0.043, 0.816)
    """
    fb, circuit = paper_default(fourbar, circuit)
    z, _, crank_time = _arc_positions(fb, circuit, points, span)
    t, t_max = chord_parameters(z)
    return {"z": z, "crank_time": crank_time, "chord": t, "chord_t_max": t_max,
            "max_gap": float(np.abs(t - crank_time).max())}


PARAMETRIZATIONS = ("crank time", "chord length")


def parametrization_check(noise: float = 0.0, parametrization: str = "crank time", seed: int = 0,
                          fourbar: FourBar | None = None, points: int = 12, span: float = 0.8,
                          poses=(0, 5, 11), circuit: int | None = None) -> dict:
    """Eq. 16 on a linkage's own positions, with parameters t_i that are not its crank time.

    ``points`` positions are taken at even crank steps over ``span`` of a turn
    (Example 1's mechanism on the paper's circuit by default), with their true
    orientations. Their parameters t_i are the true crank time or the
    chord-length t_i (``parametrization``), plus Gaussian ``noise`` (in units
    of a full turn) on every t_i but the first. The task curve (Eq. 18, the
    package's harmonic set) is fitted with these t_i, the MSP are solved from
    the three ``poses`` by Eq. 17, and Eq. 16 is evaluated at every position.

    With the crank time the modulus of Eq. 16's right-hand side stays 1 to
    the task curve's truncation error and the orientations at the path points
    are right; with other t_i, e^{jωt} is no longer the crank's turn: the
    modulus leaves 1 and the orientations given to the path points go wrong.

    Parameters
    ----------
    noise : float
        Standard deviation of the noise on the t_i (in turns); >= 0.
    parametrization : {"crank time", "chord length"}
        The t_i before the noise.
    seed : int
        Of the noise.
    fourbar : FourBar, optional
        A linkage whose input turns fully; Example 1's mechanism by default.
    points : int
        Positions, at even crank steps.
    span : float
        The part of a turn they cover.
    poses : tuple of int
        The three positions given as poses (Eq. 17).
    circuit : int, optional
        Index in ``fourbar.circuits()``.

    Returns
    -------
    dict
        ``t`` (used), ``crank_time``, ``z``, ``zeta`` (true), ``curve``, ``msp``,
        ``modulus`` |RHS| at the positions, ``t_dense`` / ``modulus_dense`` over
        [0, t_max], ``zeta_eq16``, ``orientation_errors`` (wrapped, path points
        only), ``modulus_deviation`` max | |RHS| - 1 | at the positions,
        ``max_orientation_error``.

    Examples
    --------
    >>> exact = parametrization_check()
    >>> bool(exact["modulus_deviation"] < 0.01 and exact["max_orientation_error"] < 0.01)
    True
    >>> chord = parametrization_check(parametrization="chord length")
    >>> bool(chord["modulus_deviation"] > 10 * exact["modulus_deviation"])
    True
    """
    from ..fourier import harmonic_set
    from ..metrics import wrap_angle

    if parametrization not in PARAMETRIZATIONS:
        raise ValueError(f"parametrization {parametrization!r}: use one of {', '.join(PARAMETRIZATIONS)}")
    if noise < 0:
        raise ValueError(f"noise {noise} is negative: give a standard deviation >= 0")
    fb, circuit = paper_default(fourbar, circuit)
    z, zeta, crank_time = _arc_positions(fb, circuit, points, span)
    t = crank_time.copy() if parametrization == "crank time" else chord_parameters(z)[0]
    t[1:] += noise * np.random.default_rng(seed).normal(size=points - 1)
    poses = np.asarray(poses, dtype=int)
    curve = fit_task_curve(z, t=t, t_max=float(t.max()), harmonics=harmonic_set(points))
    msp = solve_msp(curve, poses, zeta[poses])
    zeta16, modulus = msp.orientation(curve, t)
    t_dense = np.linspace(0.0, float(t.max()), 300)
    path = np.setdiff1d(np.arange(points), poses)
    err = wrap_angle(zeta16[path] - zeta[path])
    return {"t": t, "crank_time": crank_time, "z": z, "zeta": zeta, "curve": curve, "msp": msp,
            "modulus": modulus, "t_dense": t_dense, "modulus_dense": msp.orientation(curve, t_dense)[1],
            "zeta_eq16": zeta16, "path_points": path, "orientation_errors": err,
            "modulus_deviation": float(np.abs(modulus - 1).max()),
            "max_orientation_error": float(np.abs(err).max()), "parametrization": parametrization,
            "noise": noise, "poses": poses}


def plot_parametrization(check: dict, axes=None):
    """A :func:`parametrization_check`: |RHS of Eq. 16| along t, and the orientation error at each path point.

    Parameters
    ----------
    check : dict
        A :func:`parametrization_check` result.
    axes : pair of matplotlib Axes, optional

    Returns
    -------
    pair of matplotlib Axes

    Examples
    --------
    With chord-length t_i the modulus leaves 1 by 0.13, and each of the nine path
    points gets a bar of its orientation error:

    >>> import matplotlib; matplotlib.use("Agg")
    >>> left, right = plot_parametrization(parametrization_check(parametrization="chord length"))
    >>> left.get_title(), len(right.patches)
    ('chord length, noise 0.000: max ||RHS| - 1| 0.134', 9)
    """
    import matplotlib.pyplot as plt

    if axes is None:
        _, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    a, b = axes
    a.axhline(1.0, color="0.6", lw=3, alpha=0.5, label="|e^{jζ}| = 1")
    a.plot(check["t_dense"], check["modulus_dense"], "-", color="C0", label="|RHS of Eq. 16| on the task curve")
    a.plot(check["t"], check["modulus"], "ko", ms=4, label="at the positions")
    a.plot(check["t"][check["poses"]], check["modulus"][check["poses"]], "s", mfc="none", mec="C3", ms=9,
           label="poses (Eq. 17)")
    a.set_xlabel("parameter t")
    a.set_ylabel("modulus")
    a.set_title(f"{check['parametrization']}, noise {check['noise']:.3f}: max ||RHS| - 1| "
                f"{check['modulus_deviation']:.3f}")
    a.legend(loc="best", fontsize=8)
    b.bar(check["path_points"] + 1, check["orientation_errors"], color="C1")
    b.axhline(0, color="k", lw=0.8)
    b.set_xlabel("position (path points only)")
    b.set_ylabel("ζ from Eq. 16 - true ζ (rad)")
    b.set_title(f"orientation error, max {check['max_orientation_error']:.3f} rad")
    return axes


def plot_chord_and_crank_time(d: dict, ax=None):
    """Chord-length t_i against the true crank time of :func:`chord_and_crank_time`.

    Parameters
    ----------
    d : dict
        A :func:`chord_and_crank_time` result.
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib Axes

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> ax = plot_chord_and_crank_time(chord_and_crank_time())
    >>> ax.get_title()
    'chord length is not crank time (largest gap 0.043)'
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(4.8, 4))
    top = max(d["crank_time"].max(), d["chord"].max())
    ax.plot([0, top], [0, top], "--", color="0.6", label="t_i = crank time")
    ax.plot(d["crank_time"], d["chord"], "o-", color="C0", label="chord-length t_i")
    ax.set_xlabel("true crank time φ / 2π")
    ax.set_ylabel("parameter t_i given to the position")
    ax.set_title(f"chord length is not crank time (largest gap {d['max_gap']:.3f})")
    ax.set_aspect("equal")
    ax.legend(loc="upper left")
    return ax


def parametrization_widget():
    """Noise on the t_i and the choice of t_i: watch |RHS of Eq. 16| leave 1 (chapter 6).

    Each change re-runs :func:`parametrization_check` and redraws it with
    :func:`plot_parametrization`.

    Returns
    -------
    ipywidgets.VBox
        ``.summary`` holds the last check, ``.message`` its line, ``.controls`` the
        noise and seed sliders and the choice of t_i.

    Examples
    --------
    Crank time keeps the modulus at 1 (to the task curve's truncation); chord length does not:

    >>> import contextlib, io
    >>> import matplotlib; matplotlib.use("Agg")
    >>> with contextlib.redirect_stdout(io.StringIO()):
    ...     box = parametrization_widget()
    >>> round(box.summary["modulus_deviation"], 4)
    0.0001
    >>> with contextlib.redirect_stdout(io.StringIO()):
    ...     box.controls["parametrization"].value = "chord length"
    >>> box.message
    'max ||RHS| - 1| at the positions 0.1339, max orientation error at the path points 0.0861 rad'
    """
    w = require_ipywidgets()
    noise = w.FloatSlider(value=0.0, min=0.0, max=0.03, step=0.002, readout_format=".3f", description="t noise")
    kind = w.Dropdown(options=PARAMETRIZATIONS, value="crank time", description="t_i")
    seed = w.IntSlider(value=0, min=0, max=9, description="seed")

    def draw(s, plt):
        plot_parametrization(s)
        plt.tight_layout()

    return live({"noise": noise, "parametrization": kind, "seed": seed}, parametrization_check, draw,
                 lambda s: f"max ||RHS| - 1| at the positions {s['modulus_deviation']:.4f}, "
                           f"max orientation error at the path points {s['max_orientation_error']:.4f} rad")
