"""The drawings of the notebook course's chapters: spectra, fits, Eq. 16, singular values, Table 1, Fig. 2.
"""

from __future__ import annotations

import numpy as np

from .drawing import draw_circuits, draw_dyads, draw_frame, draw_linkage, draw_positions, equal_axes, pyplot

__all__ = ["use_course_style", "plot_spectrum", "plot_harmonic_fit", "plot_relation_check",
           "plot_singular_values", "plot_motion_fit", "plot_table1", "plot_discriminant", "animate_linkage",
           "plot_fourbar_parameters"]


def use_course_style(dpi: int = 80):
    """Small, readable figures for the notebooks: ``dpi`` dots per inch, 5.5 x 4.5 in, grid on.

    Parameters
    ----------
    dpi : int
        Dots per inch of the notebooks' figures.

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> use_course_style(72)
    >>> import matplotlib.pyplot as plt; plt.rcParams["figure.dpi"]
    72.0
    """
    plt = pyplot()
    plt.rcParams.update({"figure.dpi": dpi, "figure.figsize": (5.5, 4.5), "axes.grid": True,
                         "grid.alpha": 0.3, "legend.fontsize": 8, "axes.titlesize": 10})


def plot_spectrum(k, P, ax=None, p_max: int = 12, label=None):
    """|P_k| against k on a log scale (how fast a coupler curve's harmonics decay).

    Parameters
    ----------
    k : array_like of int
        Harmonic indices.
    P : array_like of complex
        Descriptors P_k.
    ax : matplotlib Axes, optional
    p_max : int
        Harmonics -p_max..p_max drawn.
    label : str, optional

    Returns
    -------
    matplotlib Axes

    Examples
    --------
    Example 1's coupler curve (:func:`linkage_lab.course.coupler_spectrum`), harmonics -6..6:

    >>> import matplotlib; matplotlib.use("Agg")
    >>> from linkage_lab.course import coupler_spectrum
    >>> k, P = coupler_spectrum()
    >>> ax = plot_spectrum(k, P, p_max=6, label="Example 1")
    >>> ax.lines[0].get_xdata().tolist() == list(range(-6, 7))
    True
    """
    if ax is None:
        _, ax = pyplot().subplots(figsize=(5.5, 3.2))
    keep = np.abs(np.asarray(k)) <= p_max
    mag = np.abs(np.asarray(P))[keep]
    ax.semilogy(np.asarray(k)[keep], np.maximum(mag, 1e-17), "o-", ms=4, label=label)
    ax.set_xlabel("harmonic k")
    ax.set_ylabel("|P_k|")
    if label:
        ax.legend()
    return ax


def plot_harmonic_fit(fit: dict, ax=None):
    """A task-curve fit of :func:`linkage_lab.course.harmonic_fit`: points, true arc, fitted curve.

    Parameters
    ----------
    fit : dict
        A :func:`~linkage_lab.course.harmonic_fit` result.
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib Axes

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> from linkage_lab.course import harmonic_fit
    >>> plot_harmonic_fit(harmonic_fit(3)).get_title()
    'p = 3, t_max = 0.88: max deviation 0.133'
    """
    ax = equal_axes(ax)
    curve = fit["curve"]
    full = curve(np.linspace(0, 1, 400))
    ax.plot(fit["true"].real, fit["true"].imag, "-", color="0.6", lw=4, alpha=0.5, label="true coupler curve")
    ax.plot(full.real, full.imag, ":", color="C1", lw=1, label="task curve over [t_max, 1]")
    ax.plot(fit["fitted"].real, fit["fitted"].imag, "-", color="C0", lw=1.5, label="task curve over [0, t_max]")
    z = fit["z"]
    ax.plot(z.real, z.imag, "ko", ms=4, label="positions")
    ax.set_title(f"p = {len(curve.harmonics) // 2}, t_max = {fit['t_max']:.2f}: max deviation "
                 f"{fit['max_deviation']:.3f}")
    ax.legend(loc="best")
    return ax


def plot_relation_check(check: dict, axes=None):
    """Chapter 6: the linkage, and coupler angle ζ(t) simulated vs. from Eq. 16, with |Eq. 16|.

    Parameters
    ----------
    check : dict
        A :func:`~linkage_lab.course.relation_check` result.
    axes : pair of matplotlib Axes, optional

    Returns
    -------
    pair of matplotlib Axes

    Examples
    --------
    On Example 1 Eq. 16 gives the simulated angle to rounding:

    >>> import matplotlib; matplotlib.use("Agg")
    >>> from linkage_lab.course import relation_check
    >>> linkage_axes, angle_axes = plot_relation_check(relation_check())
    >>> linkage_axes.get_title(), float(angle_axes.get_title().split()[-1]) < 1e-9
    ('the simulated linkage', True)
    """
    plt = pyplot()
    if axes is None:
        fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    ax0, ax1 = axes
    fb = check["fourbar"]
    equal_axes(ax0)
    draw_circuits(fb, ax0, highlight=0)
    c = fb.circuits()[0]
    draw_linkage(fb, 0.4, c.sign, ax0)
    P = check["P"]
    pz = check["poses"]
    ax0.plot(P[pz].real, P[pz].imag, "s", color="C3", label="poses used for Eq. 17")
    ax0.legend(loc="best")
    ax0.set_title("the simulated linkage")
    t = check["t"]
    sim = np.unwrap(check["zeta"])
    eq16 = sim + (np.pi - np.mod(np.pi - (check["zeta_eq16"] - sim), 2 * np.pi))  # same branch as sim
    ax1.plot(t, sim, "-", color="0.6", lw=4, alpha=0.6, label="ζ simulated")
    ax1.plot(t, eq16, "--", color="C0", label="ζ from Eq. 16")
    ax1.plot(t, check["modulus"], ":", color="C1", label="|right side of Eq. 16|")
    ax1.set_xlabel("t (crank turns)")
    ax1.set_ylabel("angle (rad) / modulus")
    ax1.legend(loc="best")
    ax1.set_title(f"max error {check['eq16_error']:.1e}")
    return axes


def plot_singular_values(fits, labels=None, ax=None):
    """Singular values of G-manifold fits on a log scale, one series per fit.

    Parameters
    ----------
    fits : sequence of ManifoldFit
    labels : sequence of str, optional
        One a fit.
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib Axes

    Examples
    --------
    Example 2's first orientation set: eight singular values, none zero (eight positions):

    >>> import matplotlib; matplotlib.use("Agg")
    >>> from linkage_lab import load_problem, synthesize
    >>> fit = synthesize(load_problem("data/examples/example2.json")).orientation_sets[0].fit
    >>> ax = plot_singular_values([fit], labels=["set 0"])
    >>> ax.lines[0].get_xdata().tolist(), bool(ax.lines[0].get_ydata().min() > 1e-4)
    ([1, 2, 3, 4, 5, 6, 7, 8], True)
    """
    if ax is None:
        _, ax = pyplot().subplots(figsize=(5.5, 3.2))
    for i, fit in enumerate(fits):
        s = np.asarray(fit.singular_values)
        ax.semilogy(np.arange(1, len(s) + 1), np.maximum(s, 1e-17), "o-", ms=4,
                    label=None if labels is None else labels[i])
    ax.set_xlabel("index")
    ax.set_ylabel("singular value of A")
    if labels is not None:
        ax.legend()
    return ax


def plot_motion_fit(summary: dict, axes=None):
    """Chapter 8: poses, source and found dyads, and the singular values of the fit.

    Parameters
    ----------
    summary : dict
        A :func:`~linkage_lab.course.perturbed_motion` result.
    axes : pair of matplotlib Axes, optional

    Returns
    -------
    pair of matplotlib Axes

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> from linkage_lab.course import perturbed_motion
    >>> dyads_axes, values_axes = plot_motion_fit(perturbed_motion(0.0))
    >>> dyads_axes.get_title(), values_axes.get_title()
    ('5 poses, noise 0', 'three smallest span the pencil')
    """
    plt = pyplot()
    if axes is None:
        fig, axes = plt.subplots(1, 2, figsize=(10, 4), gridspec_kw={"width_ratios": [1.4, 1]})
    ax0, ax1 = axes
    problem = summary["problem"]
    p0 = problem.positions[0]
    draw_dyads(summary["true"], p0.z, p0.angle, ax0, labels=False, color="0.6")
    draw_dyads(summary["dyads"], p0.z, p0.angle, ax0, color="C0")
    draw_positions(problem, ax0)
    ax0.plot([], [], "^", color="0.6", label="source dyads")
    ax0.plot([], [], "^", color="C0", label="found dyads")
    ax0.legend(loc="best")
    ax0.set_title(problem.name)
    plot_singular_values([summary["fit"]], ax=ax1)
    ax1.set_title("three smallest span the pencil")
    return axes


def plot_table1(grid: dict, ax=None):
    """Table 1 as a coloured grid: each cell's entry, solved (green) or refused (red).

    Parameters
    ----------
    grid : dict
        A :func:`~linkage_lab.course.table1_grid` result.
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib Axes

    Examples
    --------
    Cells m, n <= 2: only (2, 2) is solved (with one MIC), the others refused:

    >>> import matplotlib; matplotlib.use("Agg")
    >>> from linkage_lab.course import table1_grid
    >>> ax = plot_table1(table1_grid(2, 2))
    >>> len(ax.patches), [t.get_text().split()[0] for t in ax.texts].count("X")
    (9, 8)
    """
    plt = pyplot()
    if ax is None:
        _, ax = plt.subplots(figsize=(6.5, 5))
    ms = sorted({m for m, _ in grid})
    ns = sorted({n for _, n in grid})
    for (m, n), c in grid.items():
        ok = c["status"] == "solved"
        ax.add_patch(plt.Rectangle((n - 0.5, m - 0.5), 1, 1, color="#b7e4b0" if ok else "#f4b6b6"))
        extra = f"\n{c['mean_path_error']:.1e}" if ok else ""
        ax.text(n, m, c["entry"] + extra, ha="center", va="center", fontsize=8)
    ax.set_xlim(min(ns) - 0.5, max(ns) + 0.5)
    ax.set_ylim(max(ms) + 0.5, min(ms) - 0.5)
    ax.set_xticks(ns)
    ax.set_yticks(ms)
    ax.set_xlabel("path points n")
    ax.set_ylabel("poses m")
    ax.grid(False)
    ax.set_title("Table 1, each cell solved (green: mean path error) or refused (red)")
    return ax


def plot_discriminant(fourbar, ax=None):
    """E² + F² - G² over the input angle: where it is negative the linkage cannot be assembled.

    Parameters
    ----------
    fourbar : FourBar
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib Axes

    Examples
    --------
    Example 1's crank-rocker assembles at every input angle; with its crank made
    long it becomes a double-rocker that does not:

    >>> import matplotlib; matplotlib.use("Agg")
    >>> from linkage_lab.mechanisms import example1_mechanism, fourbar_from_points
    >>> ax = plot_discriminant(example1_mechanism())
    >>> ax.get_title(), bool(ax.lines[0].get_ydata().min() > 0)
    ('crank-rocker', True)
    >>> ax = plot_discriminant(fourbar_from_points((-3, 0), (-0.5, 2.5), (2, 1), (-1, 4), (1, -1)))
    >>> ax.get_title(), bool(ax.lines[0].get_ydata().min() < 0)
    ('double-rocker', True)
    """
    if ax is None:
        _, ax = pyplot().subplots(figsize=(5.5, 3))
    phi = np.linspace(0, 2 * np.pi, 721)
    d = fourbar.discriminant(phi)
    ax.plot(phi, d, "-", color="C0", label="E² + F² - G²")
    ax.fill_between(phi, d, 0, where=d < 0, color="C3", alpha=0.3, label="no assembly")
    ax.axhline(0, color="k", lw=0.8)
    ax.set_xlabel("input angle φ (rad)")
    ax.set_ylabel("discriminant")
    ax.set_title(fourbar.grashof())
    ax.legend(loc="best")
    return ax


def animate_linkage(fourbar, circuit: int = 0, frames: int = 48, problem=None, figsize=(4.5, 3.6), dpi: int = 60):
    """The linkage moving through one circuit as HTML (``FuncAnimation.to_jshtml``, no ffmpeg).

    Parameters
    ----------
    fourbar : FourBar
    circuit : int
        Index in ``fourbar.circuits()``.
    frames : int
    problem : Problem, optional
        Positions drawn under the motion.
    figsize : (float, float)
    dpi : int

    Returns
    -------
    str
        The HTML; the figure is closed. Its random 32-hex id changes every run
        (sanitize it for nbval).

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> html = animate_linkage(example1_mechanism(), frames=6)
    >>> html.count("frames[5]"), "<img" in html
    (1, True)
    """
    plt = pyplot()
    from matplotlib.animation import FuncAnimation

    c = fourbar.circuits()[circuit]
    s = np.arange(frames) / frames
    phi, sign = c.parameters(s)
    _, trace, _ = c.sample(400)
    fig, ax = plt.subplots(figsize=figsize, dpi=dpi)
    equal_axes(ax)
    conf = fourbar.pivots(phi, sign)
    pts = [conf["fixed"][0], conf["fixed"][1], conf["moving"][0], conf["moving"][1], conf["point"]]
    allp = np.concatenate([np.atleast_1d(p) for p in pts if p is not None] + [trace])
    pad = 0.1 * max(np.ptp(allp.real), np.ptp(allp.imag))
    ax.set_xlim(allp.real.min() - pad, allp.real.max() + pad)
    ax.set_ylim(allp.imag.min() - pad, allp.imag.max() + pad)
    ax.plot(np.append(trace, trace[0]).real, np.append(trace, trace[0]).imag, "--", color="0.6", lw=1)
    if problem is not None:
        draw_positions(problem, ax, label=False)
    # both limits are fixed, so the equal aspect is kept by the box, not by moving the limits
    ax.set_aspect("equal", adjustable="box")
    (links,) = ax.plot([], [], "-o", color="C0", lw=2.5, ms=4)
    (coupler,) = ax.plot([], [], "-", color="C0", lw=1)
    ax.set_title(f"{fourbar.grashof()}, circuit {circuit}")

    def frame(i):
        f1, f2 = conf["fixed"]
        m1 = conf["moving"][0][i]
        m2 = None if conf["moving"][1] is None else conf["moving"][1][i]
        P = conf["point"][i]
        chain = [f1, m1] + ([m2, f2] if (m2 is not None and f2 is not None) else [])
        chain = np.array(chain)
        links.set_data(chain.real, chain.imag)
        tri = np.array([m1, P] + ([m2, m1] if m2 is not None else []))
        coupler.set_data(tri.real, tri.imag)
        return links, coupler

    anim = FuncAnimation(fig, frame, frames=frames, interval=60, blit=True)
    html = anim.to_jshtml(default_mode="loop")
    plt.close(fig)
    return html


def plot_fourbar_parameters(fourbar, phi: float, sign: int, ax=None):
    """Fig. 2: a four-bar labelled with A0 = x0 + j y0, l2, θ1, the coupler r, α, the frame at P.

    Parameters
    ----------
    fourbar : FourBar
    phi : float
        The input angle, radians from the x axis.
    sign : int
        The assembly sign.
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib Axes

    Examples
    --------
    Example 1's mechanism in Table 2's configuration:

    >>> import matplotlib; matplotlib.use("Agg")
    >>> from linkage_lab.mechanisms import example1_circuit
    >>> circuit = example1_circuit()
    >>> ax = plot_fourbar_parameters(circuit.linkage, np.pi / 4, circuit.sign)
    >>> sorted(t.get_text() for t in ax.texts)
    ['A', 'A0 = (x0, y0)', 'B', 'B0', 'P', 'l1', 'l2', 'l3', 'l4', 'r', 'θ1']
    """
    ax = equal_axes(ax)
    conf = fourbar.pivots(np.array([phi]), np.array([sign]))
    A0, B0 = conf["fixed"]
    A, B = conf["moving"][0][0], conf["moving"][1][0]
    P, zeta = conf["point"][0], float(conf["angle"][0])
    draw_linkage(fourbar, phi, sign, ax)
    ax.plot([A0.real, B0.real], [A0.imag, B0.imag], ":", color="k", lw=1)
    for name, p, off in (("A0 = (x0, y0)", A0, (-30, -14)), ("B0", B0, (6, -12)), ("A", A, (-12, 6)),
                         ("B", B, (6, 6)), ("P", P, (6, -12))):
        ax.annotate(name, (p.real, p.imag), textcoords="offset points", xytext=off, fontsize=9)
    mid = lambda a, b: (a + b) / 2
    for name, a, b in (("l1", A0, B0), ("l2", A0, A), ("l3", A, B), ("l4", B0, B), ("r", A, P)):
        m = mid(a, b)
        ax.annotate(name, (m.real, m.imag), textcoords="offset points", xytext=(4, 4), fontsize=9, color="C1")
    ax.plot([A.real, P.real], [A.imag, P.imag], "-", color="C1", lw=1)
    size = 0.25 * abs(B - A)
    draw_frame(ax, P, zeta, size, label="moving frame at P (ζ)")
    th1 = np.angle(B0 - A0)
    arc = A0 + 0.6 * size * np.exp(1j * np.linspace(0, th1, 20))
    ax.plot(arc.real, arc.imag, "-", color="C2", lw=1)
    ax.annotate("θ1", (arc[10].real, arc[10].imag), textcoords="offset points", xytext=(4, 0), fontsize=9, color="C2")
    ax.legend(loc="best")
    ax.set_title("Fig. 2: design parameters of a four-bar")
    return ax
