"""The drawing primitives: positions, pose frames, curves, linkages, circuits and dyads on one axes.

Conventions: equal aspect, labelled axes, path points as dots, poses as small
frames (x axis red, y axis green), the two circuits of a linkage as solid and
dashed coupler curves.
"""

from __future__ import annotations

import numpy as np

__all__ = ["pyplot", "equal_axes", "frame_size", "draw_positions", "draw_curve", "draw_linkage",
           "draw_circuits", "draw_frame", "draw_line", "draw_dyads", "draw_fourbar", "zoom"]


def pyplot():
    """matplotlib.pyplot, imported when a drawing is first made (``import linkage_lab.plotting`` stays light).

    Returns
    -------
    module
        ``matplotlib.pyplot``.

    Examples
    --------
    >>> pyplot().__name__
    'matplotlib.pyplot'
    """
    import matplotlib.pyplot as plt

    return plt


def equal_axes(ax):
    """``ax`` (a new figure's when None) with equal aspect and its axes labelled x and y.

    Parameters
    ----------
    ax : matplotlib Axes or None

    Returns
    -------
    matplotlib Axes

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> ax = equal_axes(None)
    >>> ax.get_aspect(), ax.get_xlabel(), ax.get_ylabel()
    (1.0, 'x', 'y')
    """
    if ax is None:
        fig, ax = pyplot().subplots(figsize=(6, 5))
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    return ax


def frame_size(z) -> float:
    """A pose-frame arrow length suited to the spread of the positions: 8 % of their larger extent.

    Parameters
    ----------
    z : array_like of complex
        The positions.

    Returns
    -------
    float

    Examples
    --------
    >>> round(float(frame_size([0, 2 + 1j])), 9)
    0.16
    """
    z = np.asarray(z, dtype=complex)
    spread = max(np.ptp(z.real), np.ptp(z.imag), 1e-9)
    return 0.08 * spread


def draw_positions(problem, ax=None, orientations=None, size=None, label=True, numbers=True):
    """Path points as dots and poses as frames; ``orientations`` draws the computed ones dotted.

    Only what is present gets a legend entry: path points, poses (their frames:
    x axis red, y axis green) and, with ``orientations``, the orientations
    Eq. 16 gives the path points. ``numbers`` writes each position's number
    beside it (:func:`place_labels` does it without collisions once the view is set).

    Parameters
    ----------
    problem : Problem
    ax : matplotlib Axes, optional
    orientations : array_like of float, optional
        An orientation for every position (Eq. 16's at the path points); drawn dotted at path points.
    size : float, optional
        The frames' arrow length (:func:`frame_size` by default).
    label : bool
        Give the legend entries.
    numbers : bool
        Write each position's number.

    Returns
    -------
    matplotlib Axes

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> from linkage_lab import Problem
    >>> p = Problem.from_dict({"positions": [{"x": 0, "y": 0, "angle": 0.5}, {"x": 1, "y": 1}]})
    >>> ax = draw_positions(p)
    >>> len(ax.lines) >= 2
    True
    """
    ax = equal_axes(ax)
    z = problem.z
    size = size or frame_size(z)
    pose = problem.pose_mask
    if (~pose).any():
        ax.plot(z[~pose].real, z[~pose].imag, "o", color="k", ms=5, ls="none", label="path points" if label else None)
    if pose.any():
        ax.plot(z[pose].real, z[pose].imag, "s", color="C3", ms=5, ls="none",
                label="poses (frame: x red, y green)" if label else None)
    dotted = False
    for i, p in enumerate(problem.positions):
        angle = p.angle if p.is_pose else (None if orientations is None else orientations[i])
        if angle is not None:
            style = "-" if p.is_pose else ":"
            for a, colour in ((angle, "C3"), (angle + np.pi / 2, "C2")):
                e = size * np.exp(1j * a)
                tag = "orientation from Eq. 16 (dotted frame)" if label and not p.is_pose and not dotted else None
                dotted = dotted or tag is not None
                ax.plot([p.x, p.x + e.real], [p.y, p.y + e.imag], style, color=colour, lw=1.5, label=tag)
        if numbers:
            ax.annotate(str(i + 1), (p.x, p.y), textcoords="offset points", xytext=(4, 4), fontsize=8)
    return ax


def draw_curve(points, ax=None, **kw):
    """A curve given as complex samples.

    Parameters
    ----------
    points : array_like of complex
    ax : matplotlib Axes, optional
    **kw
        Passed to ``ax.plot``.

    Returns
    -------
    matplotlib Axes

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> ax = draw_curve(np.exp(1j * np.linspace(0, 2 * np.pi, 50)), color="C1")
    >>> ax.lines[0].get_xydata().shape
    (50, 2)
    """
    ax = equal_axes(ax)
    points = np.asarray(points)
    ax.plot(points.real, points.imag, **kw)
    return ax


def draw_linkage(fourbar, phi: float, sign: int, ax=None, color="C0", label=None):
    """The linkage's links at input angle φ on assembly sign ``sign``.

    Parameters
    ----------
    fourbar : FourBar
    phi : float
        The input angle, radians from the x axis.
    sign : int
        The assembly sign (:attr:`~linkage_lab.circuits.Circuit.sign`).
    ax : matplotlib Axes, optional
    color : str
    label : str, optional
        The input link's legend entry.

    Returns
    -------
    matplotlib Axes

    Examples
    --------
    Table 2's configuration of Example 1's mechanism: the crank runs from (-3, 0) to (-2, 1):

    >>> import matplotlib; matplotlib.use("Agg")
    >>> from linkage_lab.mechanisms import example1_circuit
    >>> circuit = example1_circuit()
    >>> ax = draw_linkage(circuit.linkage, np.pi / 4, circuit.sign)
    >>> ax.lines[0].get_xydata().round(9).tolist()
    [[-3.0, 0.0], [-2.0, 1.0]]
    """
    ax = equal_axes(ax)
    conf = fourbar.pivots(np.array([phi]), np.array([sign]))
    (f1, f2), (m1, m2), P = conf["fixed"], conf["moving"], conf["point"][0]
    m1 = m1[0]
    ax.plot([f1.real, m1.real], [f1.imag, m1.imag], "-", color=color, lw=2.5, label=label)
    if m2 is not None:
        m2 = m2[0]
        tri = np.array([m1, m2, P, m1])
        ax.fill(tri.real, tri.imag, color=color, alpha=0.2)
        ax.plot(tri.real, tri.imag, "-", color=color, lw=1.5)
        if f2 is not None:
            ax.plot([f2.real, m2.real], [f2.imag, m2.imag], "-", color=color, lw=2.5)
    else:
        ax.plot([m1.real, P.real], [m1.imag, P.imag], "-", color=color, lw=1.5)
    fixed = [f for f in (f1, f2) if f is not None]
    ax.plot([f.real for f in fixed], [f.imag for f in fixed], "^", color="k", ms=9)
    return ax


def draw_circuits(fourbar, ax=None, highlight: int | None = None, count: int = 400, color="C0"):
    """Coupler curves of every circuit: the highlighted one solid, others dashed.

    Parameters
    ----------
    fourbar : FourBar
    ax : matplotlib Axes, optional
    highlight : int, optional
        The circuit drawn solid (all of them when None).
    count : int
        Samples of each circuit.
    color : str

    Returns
    -------
    matplotlib Axes

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> ax = draw_circuits(example1_mechanism(), highlight=1)
    >>> [(line.get_label(), line.get_linestyle()) for line in ax.lines]
    [('circuit 0', '--'), ('circuit 1', '-')]
    """
    ax = equal_axes(ax)
    for i, c in enumerate(fourbar.circuits()):
        _, pts, _ = c.sample(count)
        pts = np.append(pts, pts[0])
        solid = highlight is None or i == highlight
        ax.plot(pts.real, pts.imag, "-" if solid else "--", color=color, lw=1.5 if solid else 1.0,
                alpha=1.0 if solid else 0.6, label=f"circuit {i}")
    return ax


def draw_frame(ax, point: complex, angle: float, size: float, style: str = "-", label: str | None = None):
    """One pose as a frame: x axis red, y axis green, from ``point`` turned by ``angle``.

    Parameters
    ----------
    ax : matplotlib Axes
    point : complex
        The frame's origin.
    angle : float
        Its orientation, radians.
    size : float
        The arrows' length.
    style : str
        Their line style.
    label : str, optional
        The x arrow's legend entry.

    Returns
    -------
    matplotlib Axes

    Examples
    --------
    Turned a quarter turn, the x axis points up and the y axis left:

    >>> import matplotlib; matplotlib.use("Agg")
    >>> ax = draw_frame(pyplot().subplots()[1], 1 + 1j, np.pi / 2, 0.5)
    >>> [line.get_xydata().round(9).tolist() for line in ax.lines]
    [[[1.0, 1.0], [1.0, 1.5]], [[1.0, 1.0], [0.5, 1.0]]]
    """
    for a, colour in ((angle, "C3"), (angle + np.pi / 2, "C2")):
        e = size * np.exp(1j * a)
        ax.plot([point.real, point.real + e.real], [point.imag, point.imag + e.imag], style, color=colour, lw=1.5,
                label=label if a == angle else None)
    return ax


def draw_line(ax, through, color="C4", label=None, extend: float = 0.3):
    """A straight line through two points (a motion constraint), a little beyond them.

    Parameters
    ----------
    ax : matplotlib Axes
    through : ((float, float), (float, float))
        Two points of the line.
    color : str
    label : str, optional
    extend : float
        How far beyond each point, in units of their distance.

    Returns
    -------
    matplotlib Axes

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> ax = draw_line(pyplot().subplots()[1], ((0, 0), (1, 1)), extend=0.5)
    >>> ax.lines[0].get_xydata().tolist()
    [[-0.5, -0.5], [1.5, 1.5]]
    """
    (x1, y1), (x2, y2) = through
    a, b = complex(x1, y1), complex(x2, y2)
    s = np.array([-extend, 1 + extend])
    p = a + s * (b - a)
    ax.plot(p.real, p.imag, "-.", color=color, lw=1.2, label=label)
    return ax


def draw_dyads(dyads, point: complex, angle: float, ax=None, labels: bool = True, color="C1"):
    """Dyads placed with the coupler frame at (point, angle): fixed pivot, link, moving pivot.

    RR dyads are drawn as a link from a triangle (fixed pivot) to a circle;
    a PR dyad as its sliding point and line, an RP dyad as its fixed point.

    Parameters
    ----------
    dyads : sequence of Dyad
    point : complex
        The coupler point (the moving frame's origin).
    angle : float
        The moving frame's angle.
    ax : matplotlib Axes, optional
    labels : bool
        Write each dyad's type and index.
    color : str

    Returns
    -------
    matplotlib Axes

    Examples
    --------
    The four dyads of Example 2, placed at position 1:

    >>> import matplotlib; matplotlib.use("Agg")
    >>> from linkage_lab import load_problem, synthesize
    >>> result = synthesize(load_problem("data/examples/example2.json"))
    >>> first = result.problem.positions[0]
    >>> ax = draw_dyads(result.dyads, first.z, first.angle)
    >>> [t.get_text() for t in ax.texts]
    ['RR 0', 'RR 1', 'RR 2', 'RR 3']
    """
    ax = equal_axes(ax)
    rot = np.exp(1j * angle)
    for i, d in enumerate(dyads):
        tag = f"{i}" if labels else None
        if d.type == "RR":
            m = point + rot * d.moving_pivot
            ax.plot([d.fixed_pivot.real, m.real], [d.fixed_pivot.imag, m.imag], "-", color=color, lw=1)
            ax.plot([m.real, point.real], [m.imag, point.imag], ":", color=color, lw=0.8)
            ax.plot(d.fixed_pivot.real, d.fixed_pivot.imag, "^", color=color, ms=7)
            ax.plot(m.real, m.imag, "o", color=color, ms=5, mfc="white")
            where = d.fixed_pivot
        elif d.type == "PR":
            m = point + rot * d.moving_pivot
            L1, L2, _ = d.line
            e = complex(-L2, L1)
            seg = m + np.array([-1, 1]) * e
            ax.plot(seg.real, seg.imag, "-", color=color, lw=2, alpha=0.5)
            ax.plot(m.real, m.imag, "s", color=color, ms=6, mfc="white")
            where = m
        else:
            ax.plot(d.fixed_pivot.real, d.fixed_pivot.imag, "D", color=color, ms=6)
            where = d.fixed_pivot
        if tag is not None:
            ax.annotate(f"{d.type} {tag}", (where.real, where.imag), textcoords="offset points", xytext=(5, -10),
                        fontsize=8, color=color)
    return ax


def draw_fourbar(fourbar, ax=None, positions=None, title=None, phi=None, sign=None):
    """A four-bar with every circuit in its own colour, one configuration per circuit drawn.

    Parameters
    ----------
    fourbar : FourBar
    ax : matplotlib Axes, optional
    positions : Problem, optional
        Drawn over it (:func:`draw_positions`).
    title : str, optional
    phi, sign : float and int, optional
        The configuration drawn on every circuit (by default one near the start of each).

    Returns
    -------
    matplotlib Axes

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> ax = draw_fourbar(example1_mechanism(), title="Example 1")
    >>> [t.get_text() for t in ax.get_legend().get_texts()], ax.get_title()
    (['circuit 0', 'circuit 1'], 'Example 1')
    """
    ax = equal_axes(ax)
    for i, c in enumerate(fourbar.circuits()):
        colour = f"C{i}"
        _, pts, _ = c.sample(400)
        pts = np.append(pts, pts[0])
        ax.plot(pts.real, pts.imag, "-" if i == 0 else "--", color=colour, lw=1.5, label=f"circuit {i}")
        ph, sg = c.parameters(np.array([0.1]))
        draw_linkage(fourbar, float(ph[0]) if phi is None else phi, int(sg[0]) if sign is None else sign, ax,
                     color=colour)
    if positions is not None:
        draw_positions(positions, ax)
    if title is not None:
        ax.set_title(title)
    ax.legend(loc="best")
    return ax


def zoom(ax, z, margin: float = 0.4):
    """Limit ``ax`` to the positions ``z`` (complex) plus ``margin`` of their spread, equal aspect kept.

    For linkages whose pivots lie far away: the coupler curve near the task stays readable.

    Parameters
    ----------
    ax : matplotlib Axes
    z : array_like of complex
        The positions.
    margin : float
        Added round them, in units of their larger extent.

    Returns
    -------
    matplotlib Axes

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> ax = zoom(plt.subplots()[1], np.array([0, 2 + 1j]), margin=0.5)
    >>> [float(v) for v in ax.get_xlim()]
    [-1.0, 3.0]
    """
    z = np.asarray(z, dtype=complex)
    c = (z.real.min() + z.real.max()) / 2 + 1j * (z.imag.min() + z.imag.max()) / 2
    half = (0.5 + margin) * max(np.ptp(z.real), np.ptp(z.imag), 1e-9)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlim(c.real - half, c.real + half)
    ax.set_ylim(c.imag - half, c.imag + half)
    return ax
