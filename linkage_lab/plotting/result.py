"""A synthesis result drawn: the CLI's figure and animation, Fig. 1's pipeline, the paper's dyads beside ours.
"""

from __future__ import annotations

import numpy as np

from .drawing import draw_circuits, draw_curve, draw_positions, equal_axes, pyplot
from .view import in_view, mark_far_points, place_labels, view_box

__all__ = ["CLI_FIGSIZE", "CLI_DPI", "plot_result", "save_result_plot", "motion_parameters", "save_animation",
           "plot_pipeline", "plot_paper_comparison"]


CLI_FIGSIZE = (8.0, 6.5)  # inches: at the CLI's 150 dpi, 1200 x 975 pixels

CLI_DPI = 150


def _draw_constraints(ax, problem, lk):
    """The problem's MIC fixed pivot and its MOC: lines and points, moving-frame ones at position 1."""
    mic = problem.mixed_constraints
    if mic.fixed_pivot is not None:
        x, y = mic.fixed_pivot
        ax.plot(x, y, "*", color="C6", ms=16, mfc="none", mew=1.5, ls="none", label="MIC: input fixed pivot",
                gid="mic-pivot")
    conf = lk.configuration if lk is not None else None
    seen = set()
    for c in problem.motion_constraints:
        moving = c.type.startswith("moving")
        if moving and conf is None:
            continue
        to_fixed = (lambda p: conf["point"] + np.exp(1j * conf["angle"]) * complex(*p)) if moving else (lambda p: complex(*p))
        where = "moving pivot" if moving else "fixed pivot"
        label = f"MOC: {where} on this line" + (" (moving frame, at position 1)" if moving else "")
        if c.through is not None:
            a, b = (to_fixed(p) for p in c.through)
            ext = 40.0  # a line is drawn far beyond its two points: the view clips it
            seg = a + np.array([-ext, 1 + ext]) * (b - a)
            ax.plot(seg.real, seg.imag, "-.", color="C4", lw=1.2, label=None if label in seen else label,
                    gid="moc-line")
        else:
            label = f"MOC: {where} here" + (" (moving frame, at position 1)" if moving else "")
            q = to_fixed(c.point)
            ax.plot(q.real, q.imag, "X", color="C4", ms=9, ls="none", label=None if label in seen else label,
                    gid="moc-point")
        seen.add(label)


def _draw_chosen_linkage(ax, lk, phi: float, sign: int, color="C0"):
    """Ground link, input crank (driven), coupler and output of one linkage, each labelled."""
    conf = lk.fourbar.pivots(np.array([phi]), np.array([sign]))
    (f1, f2), (m1, m2), P = conf["fixed"], conf["moving"], conf["point"][0]
    m1 = m1[0]
    if f2 is not None:
        ax.plot([f1.real, f2.real], [f1.imag, f2.imag], "-", color="0.35", lw=4, alpha=0.5, solid_capstyle="round",
                label="ground link", gid="ground")
    ax.plot([f1.real, m1.real], [f1.imag, m1.imag], "-", color="C3", lw=3.5, label="input crank (driven)",
            gid="input-crank")
    if m2 is not None:
        m2 = m2[0]
        tri = np.array([m1, m2, P, m1])
        ax.fill(tri.real, tri.imag, color=color, alpha=0.2)
        ax.plot(tri.real, tri.imag, "-", color=color, lw=1.5, label="coupler", gid="coupler")
        if f2 is not None:
            ax.plot([f2.real, m2.real], [f2.imag, m2.imag], "-", color=color, lw=2.5, label="output link",
                    gid="output-link")
        else:
            L = lk.fourbar.output.line
            n = complex(L[0], L[1])
            seg = m2 + np.array([-1, 1]) * 40 * 1j * n
            ax.plot(seg.real, seg.imag, "-", color="0.35", lw=1, label="slider line", gid="slider-line")
    else:
        ax.plot([m1.real, P.real], [m1.imag, P.imag], "-", color=color, lw=1.5, label="coupler", gid="coupler")
    ax.plot(f1.real, f1.imag, "^", color="C3", ms=11, mec="k", ls="none", label="input fixed pivot (motor)",
            gid="input-pivot")
    if f2 is not None:
        ax.plot(f2.real, f2.imag, "^", color="w", ms=11, mec="k", ls="none", label="output fixed pivot",
                gid="output-pivot")
    moving = [m for m in (m1, m2) if m is not None]
    ax.plot([m.real for m in moving], [m.imag for m in moving], "o", color=color, mfc="w", ms=6, ls="none",
            label="moving pivots", gid="moving-pivots")
    return {"A0": f1, "B0": f2, "A": m1, "B": m2, "P": P}


def plot_result(result, linkage: int = 0, ax=None, show_task_curve: bool = True):
    """Positions, task curve and one synthesized linkage with both circuits (Figs. 3-8).

    Drawn: the ground link and the input crank (marked as driven), coupler and
    output at the configuration nearest to position 1, the problem's MIC fixed
    pivot and MOC, every circuit's coupler curve (the linkage's own solid). The
    view is zoomed on the task (:func:`view_box`); pivots far from it are marked
    at the edge with their coordinates. The legend lists only what is drawn.

    Parameters
    ----------
    result : SynthesisResult
    linkage : int
        Index in ``result.linkages`` (0: the best; the CLI's ``--rank`` minus 1).
    ax : matplotlib Axes, optional
    show_task_curve : bool

    Returns
    -------
    matplotlib Figure

    Examples
    --------
    Example 2's best linkage, every part of it drawn and named:

    >>> import matplotlib; matplotlib.use("Agg")
    >>> from linkage_lab import load_problem, synthesize
    >>> result = synthesize(load_problem("data/examples/example2.json"))
    >>> ax = plot_result(result).axes[0]
    >>> ax.get_title()
    'Example 2: rank 1 of 9: crank-rocker, mean path error 0.0188, max angle error 0.0130 rad'
    >>> sorted({line.get_gid() for line in ax.lines if line.get_gid()})
    ['coupler', 'ground', 'input-crank', 'input-pivot', 'moving-pivots', 'output-link', 'output-pivot']
    """
    ax = equal_axes(ax)
    fig = ax.figure
    problem = result.problem
    lk = result.linkages[linkage] if result.linkages else None
    oset = result.orientation_sets[lk.orientation_set] if lk is not None else None
    task = problem.z
    if show_task_curve and oset is not None and oset.curve is not None:
        pts = result.frame.point_out(oset.curve.sample(300))
        draw_curve(pts, ax, color="0.6", lw=1, label="task curve")
        task = np.concatenate([task, pts])
    pivots, names = [], []
    if lk is not None:
        draw_circuits(lk.fourbar, ax, highlight=lk.circuit)
        circuit = lk.fourbar.circuits()[lk.circuit]
        phi, sign = circuit.parameters(np.array([lk.errors.parameters[0]]))
        joints = _draw_chosen_linkage(ax, lk, float(phi[0]), int(sign[0]))
        names = [k for k in ("A0", "B0", "A", "B") if joints[k] is not None]
        pivots = [joints[k] for k in names]
    _draw_constraints(ax, problem, lk)
    draw_positions(problem, ax, orientations=None if oset is None else oset.orientations, numbers=False)
    if problem.mixed_constraints.fixed_pivot is not None:
        pivots.append(complex(*problem.mixed_constraints.fixed_pivot))
        names.append("MIC pivot")
    xlim, ylim, _ = view_box(task, np.array(pivots, dtype=complex))
    ax.set_aspect("equal", adjustable="box")  # the limits stay as set: the axes take their shape
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_autoscale_on(False)
    far = [p for p in pivots if not (xlim[0] <= p.real <= xlim[1] and ylim[0] <= p.imag <= ylim[1])]
    placed = mark_far_points(ax, far, [names[pivots.index(p)] for p in far], xlim, ylim)
    place_labels(ax, problem.z, [str(i + 1) for i in range(len(problem.positions))], placed=placed)
    for line in ax.lines:  # the legend lists only what can be seen
        if not line.get_label().startswith("_") and not in_view(line, xlim, ylim):
            line.set_label("_outside the view")
    if lk is None:
        ax.set_title(f"{problem.name}: no linkage")
    else:
        err = lk.max_angle_error
        rank = f"rank {linkage + 1} of {len(result.linkages)}: "
        ax.set_title(f"{problem.name}: {rank}{lk.grashof}, mean path error {lk.mean_path_error:.4f}"
                     + ("" if err is None else f", max angle error {err:.4f} rad"), fontsize=9)
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=7, borderaxespad=0)
    return fig


def save_result_plot(result, path, linkage: int = 0, dpi: int = CLI_DPI):
    """:func:`plot_result` written to ``path``, the format from its extension (png, svg, pdf, ...).

    Parameters
    ----------
    result : SynthesisResult
    path : str or os.PathLike
    linkage : int
        Index in ``result.linkages``.
    dpi : int
        Dots per inch (the figure is ``CLI_FIGSIZE`` inches).

    Returns
    -------
    matplotlib Figure (closed)

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from linkage_lab import load_problem, synthesize
    >>> result = synthesize(load_problem("data/examples/example2.json"))
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "example2.png"
    >>> fig = save_result_plot(result, path)
    >>> path.read_bytes()[:8], fig.get_size_inches().tolist()
    (b'\\x89PNG\\r\\n\\x1a\\n', [8.0, 6.5])
    """
    import os

    from matplotlib.figure import Figure

    fig = Figure(figsize=CLI_FIGSIZE)
    ax = fig.add_subplot()
    plot_result(result, linkage=linkage, ax=ax)
    fig.savefig(path, dpi=dpi, bbox_inches="tight", format=os.path.splitext(str(path))[1].lstrip(".").lower())
    return fig


def motion_parameters(linkage, frames: int = 48) -> np.ndarray:
    """Loop parameters s of the linkage's motion from position 1 to the last, ``frames`` of them.

    Along its circuit in the sense that meets the positions in order
    (:class:`~linkage_lab.defects.Defects` ``direction`` and ``travel``);
    once around the circuit from position 1 where they are not met in order.

    Parameters
    ----------
    linkage : Linkage
    frames : int

    Returns
    -------
    ndarray (frames,)
        Loop parameters in [0, 1).

    Examples
    --------
    Example 2's best linkage turns 0.30 of its loop forward from position 1 to the last:

    >>> from linkage_lab import load_problem, synthesize
    >>> best = synthesize(load_problem("data/examples/example2.json")).best
    >>> s = motion_parameters(best, 24)
    >>> len(s), bool(np.isclose(s[0], best.errors.parameters[0]))
    (24, True)
    >>> round(best.defects.direction * best.defects.travel, 4), round(float(s[-1] - s[0]), 4)
    (0.2996, 0.2996)
    """
    s0 = float(linkage.errors.parameters[0])
    d = linkage.defects
    if d is not None and d.in_order and d.direction != 0 and d.travel > 0:
        span = d.direction * d.travel
    else:
        span = 1.0 - 1.0 / frames
    return np.mod(s0 + span * np.linspace(0.0, 1.0, frames), 1.0)


def save_animation(result, path, linkage: int = 0, frames: int = 48, writer: str = "pillow", fps: int = 16,
                   dpi: int = 100) -> int:
    """The linkage moving through its positions, written as .gif (Pillow) or .mp4 (ffmpeg).

    Each frame draws the ground link, input crank, coupler and output at one
    loop parameter of :func:`motion_parameters`; the positions, the task curve
    and the coupler curve stay.

    Parameters
    ----------
    result : SynthesisResult
    path : str or os.PathLike
    linkage : int
        Index in ``result.linkages``.
    frames : int
    writer : {"pillow", "ffmpeg"}
        As :func:`linkage_lab.cli.animation_writer` chooses.
    fps, dpi : int

    Returns
    -------
    int
        The number of frames written.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from linkage_lab import load_problem, synthesize
    >>> result = synthesize(load_problem("data/examples/example2.json"))
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "example2.gif"
    >>> save_animation(result, path, frames=8, dpi=40), path.read_bytes()[:6]
    (8, b'GIF89a')
    """
    from matplotlib.animation import FFMpegWriter, FuncAnimation, PillowWriter
    from matplotlib.figure import Figure

    lk = result.linkages[linkage]
    circuit = lk.fourbar.circuits()[lk.circuit]
    s = motion_parameters(lk, frames)
    phi, sign = circuit.parameters(s)
    conf = lk.fourbar.pivots(phi, sign)
    (f1, f2), (m1, m2), P = conf["fixed"], conf["moving"], conf["point"]
    moving = [np.atleast_1d(m) for m in (m1, m2) if m is not None]
    fixed = [f for f in (f1, f2) if f is not None]
    xlim, ylim, _ = view_box(np.concatenate([result.problem.z, P]), np.concatenate(moving + [np.array(fixed)]))
    # the figure takes the view's shape (a GIF frame cannot be trimmed afterwards), within 0.5-1.2
    shape = min(max((ylim[1] - ylim[0]) / (xlim[1] - xlim[0]), 0.5), 1.2)
    fig = Figure(figsize=(7.2, 7.2 * shape + 0.8))
    ax = fig.add_subplot()
    equal_axes(ax)
    _, trace, _ = circuit.sample(400)
    trace = np.append(trace, trace[0])
    ax.plot(trace.real, trace.imag, "-", color="C0", lw=1, alpha=0.7, label="coupler curve")
    draw_positions(result.problem, ax, orientations=result.orientation_sets[lk.orientation_set].orientations,
                   numbers=False)
    ax.set_aspect("equal", adjustable="box")  # the limits stay: the axes take their shape
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_title(f"{result.problem.name}: rank {linkage + 1}, {lk.grashof}", fontsize=9)
    fig.tight_layout()
    place_labels(ax, result.problem.z, [str(i + 1) for i in range(len(result.problem.positions))])
    ax.plot([f.real for f in fixed], [f.imag for f in fixed], "^", color="k", ms=9, ls="none")
    if f2 is not None:
        ax.plot([f1.real, f2.real], [f1.imag, f2.imag], "-", color="0.35", lw=4, alpha=0.5, label="ground link")
    (crank,) = ax.plot([], [], "-", color="C3", lw=3.5, label="input crank (driven)")
    (rest,) = ax.plot([], [], "-o", color="C0", lw=2, ms=4, mfc="w", label="coupler and output")
    ax.legend(loc="best", fontsize=7)

    def draw(i):
        a = m1[i]
        crank.set_data([f1.real, a.real], [f1.imag, a.imag])
        chain = [P[i], a] if m2 is None else [P[i], a, m2[i], P[i], m2[i]] + ([f2] if f2 is not None else [])
        chain = np.array(chain)
        rest.set_data(chain.real, chain.imag)
        return crank, rest

    anim = FuncAnimation(fig, draw, frames=len(s), blit=False)
    out = PillowWriter(fps=fps) if writer == "pillow" else FFMpegWriter(fps=fps)
    anim.save(str(path), writer=out, dpi=dpi)
    return len(s)


def plot_pipeline(result, axes=None):
    """Fig. 1 redrawn from a result: (a) the positions, (b) the task curve, (c) the orientations, (d) the linkage.

    Parameters
    ----------
    result : SynthesisResult
    axes : 2 x 2 matplotlib Axes, optional

    Returns
    -------
    ndarray of matplotlib Axes (4,)

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> from linkage_lab import load_problem, synthesize
    >>> result = synthesize(load_problem("data/examples/example2.json"))
    >>> [ax.get_title() for ax in plot_pipeline(result)]  # doctest: +NORMALIZE_WHITESPACE
    ['(a) 3 poses and 5 path points', '(b) task curve through all positions',
     '(c) every path point made a pose (Eq. 16)', '(d) four-bar: crank-rocker']
    """
    plt = pyplot()
    if axes is None:
        fig, axes = plt.subplots(2, 2, figsize=(10, 8))
    axes = np.ravel(axes)
    problem = result.problem
    oset = result.orientation_sets[result.best_set]
    curve = None if oset.curve is None else result.frame.point_out(oset.curve.sample(300))
    draw_positions(problem, equal_axes(axes[0]))
    axes[0].set_title(f"(a) {problem.m} poses and {problem.n} path points")
    draw_positions(problem, equal_axes(axes[1]), label=False)
    if curve is not None:
        axes[1].plot(curve.real, curve.imag, "-", color="C0", label="Fourier task curve (Eq. 18)")
    axes[1].set_title("(b) task curve through all positions")
    draw_positions(problem, equal_axes(axes[2]), orientations=oset.orientations, label=False)
    axes[2].plot([], [], ":", color="C3", label="orientation from Eq. 16")
    axes[2].set_title("(c) every path point made a pose (Eq. 16)")
    plot_result(result, ax=axes[3])
    axes[3].set_title(f"(d) four-bar: {result.best.grashof}")
    for ax in axes[:3]:
        ax.legend(loc="best")
    return axes


def plot_paper_comparison(result, paper: dict, ax=None):
    """Our dyads (blue) and the paper's printed dyads (grey) at the configuration of position 1.

    Parameters
    ----------
    result : SynthesisResult
    paper : dict
        One example of ``data/examples/paper_tables.json``.
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib Axes

    Examples
    --------
    Example 2 beside Table 6: the paper's two dyads and our four RR dyads, each fixed pivot numbered:

    >>> import matplotlib; matplotlib.use("Agg")
    >>> import json
    >>> from linkage_lab import load_problem, synthesize
    >>> result = synthesize(load_problem("data/examples/example2.json"))
    >>> tables = json.load(open("data/examples/paper_tables.json"))
    >>> ax = plot_paper_comparison(result, tables["example2"])
    >>> [t.get_text() for t in ax.get_legend().get_texts()], [t.get_text() for t in ax.texts][:4]
    (["paper's dyads", 'our dyads'], ['0', '1', '2', '3'])
    """
    ax = equal_axes(ax)
    P = complex(*paper["coupler_point"])
    for i, (f, m) in enumerate(paper["dyads"]):
        f, m = complex(*f), complex(*m)
        ax.plot([f.real, m.real, P.real], [f.imag, m.imag, P.imag], "-", color="0.6", lw=3, alpha=0.6,
                label="paper's dyads" if i == 0 else None)
        ax.plot(f.real, f.imag, "^", color="0.5", ms=10)
    data = result.to_dict()
    for i, d in enumerate(data["dyads"]):
        if d["type"] != "RR":
            continue
        f, m = complex(*d["fixed_pivot"]), complex(*d["moving_pivot"])
        ax.plot([f.real, m.real, P.real], [f.imag, m.imag, P.imag], "-", color="C0", lw=1,
                label="our dyads" if i == 0 else None)
        ax.plot(f.real, f.imag, "^", color="C0", ms=6)
        ax.annotate(str(i), (f.real, f.imag), textcoords="offset points", xytext=(4, 4), fontsize=8, color="C0")
    draw_positions(result.problem, ax, label=False)
    ax.legend(loc="best")
    return ax
