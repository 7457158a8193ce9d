"""The view of a result: limits that keep the task readable, far pivots marked at the edge, labels that do not collide.
"""

from __future__ import annotations

import numpy as np

__all__ = ["FAR_SPREADS", "VIEW_MARGIN", "view_box", "edge_point", "mark_far_points", "place_labels",
           "in_view"]


# Beyond this many task spreads from the task's centre a pivot is drawn at the edge of the view
# instead: farther, and the task would fill less than a third of the drawing's width.
FAR_SPREADS = 3.0

VIEW_MARGIN = 0.35  # the view reaches this fraction of the task's spread beyond it on each side


def view_box(task, pivots) -> tuple[tuple[float, float], tuple[float, float], list[complex]]:
    """Limits that keep the task readable: the task and the pivots near it, not the far ones.

    Parameters
    ----------
    task : array of complex
        What must be seen whole (the positions, and the task curve).
    pivots : array of complex
        Pivots to show if they lie within ``FAR_SPREADS`` task spreads of the task's centre.

    Returns
    -------
    xlim, ylim : tuple of float
    far : list of complex
        The pivots left outside the limits (drawn at the edge by :func:`mark_far_points`).

    Examples
    --------
    >>> xlim, ylim, far = view_box(np.array([0, 1 + 1j]), np.array([2 + 0j, 500j]))
    >>> far
    [500j]
    >>> xlim[0] < 0 and xlim[1] > 2
    True
    """
    task = np.asarray(task, dtype=complex).ravel()
    pivots = np.asarray(pivots, dtype=complex).ravel()
    centre = (task.real.min() + task.real.max()) / 2 + 1j * (task.imag.min() + task.imag.max()) / 2
    spread = max(np.ptp(task.real), np.ptp(task.imag), 1e-9)
    near = pivots[np.abs(pivots - centre) <= FAR_SPREADS * spread]
    shown = np.concatenate([task, near])
    pad = VIEW_MARGIN * spread
    xlim = (float(shown.real.min() - pad), float(shown.real.max() + pad))
    ylim = (float(shown.imag.min() - pad), float(shown.imag.max() + pad))
    far = [complex(p) for p in pivots if not (xlim[0] <= p.real <= xlim[1] and ylim[0] <= p.imag <= ylim[1])]
    return xlim, ylim, far


def edge_point(centre: complex, target: complex, xlim, ylim) -> complex:
    """Where the segment from ``centre`` (inside the box) towards ``target`` leaves the box.

    Parameters
    ----------
    centre : complex
        A point inside the box.
    target : complex
        A point outside it.
    xlim, ylim : (float, float)
        The box.

    Returns
    -------
    complex
        The crossing of the box's edge (``target`` itself if inside).

    Examples
    --------
    >>> edge_point(0j, 10 + 5j, (-1, 1), (-1, 1))
    (1+0.5j)
    """
    d = target - centre
    t = 1.0
    for lo, hi, c, dc in ((xlim[0], xlim[1], centre.real, d.real), (ylim[0], ylim[1], centre.imag, d.imag)):
        if dc > 0:
            t = min(t, (hi - c) / dc)
        elif dc < 0:
            t = min(t, (lo - c) / dc)
    return centre + t * d


def mark_far_points(ax, far, names, xlim, ylim, color="k", placed=None):
    """An arrow at the edge of the view pointing at each far point, labelled with its name and coordinates.

    Parameters
    ----------
    ax : matplotlib Axes
        With its final limits.
    far : list of complex
        The points outside the view.
    names : list of str
        Their names.
    xlim, ylim : (float, float)
        The view.
    color : str
    placed : list of (x0, y0, x1, y1), optional
        Label boxes to keep clear of.

    Returns
    -------
    list of (x0, y0, x1, y1)
        The label boxes (display coordinates), for :func:`place_labels` to avoid.

    Examples
    --------
    A fixed pivot 50 units away is named at the edge of a view 2 across:

    >>> import matplotlib; matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> fig, ax = plt.subplots()
    >>> ax.set_xlim(-1, 1); ax.set_ylim(-1, 1)  # doctest: +ELLIPSIS
    (...)
    >>> boxes = mark_far_points(ax, [50 + 0j], ["B0"], (-1, 1), (-1, 1))
    >>> len(boxes), [t.get_text() for t in ax.texts]
    (1, ['B0 (50, 0)'])
    """
    centre = (xlim[0] + xlim[1]) / 2 + 1j * (ylim[0] + ylim[1]) / 2
    anchors = [edge_point(centre, p, xlim, ylim) for p in far]
    texts = [f"{name} ({p.real:.4g}, {p.imag:.4g})" for p, name in zip(far, names)]
    if far:
        ax.plot([], [], ">", color=color, label="pivot outside the view (arrow at the edge)")
    return place_labels(ax, anchors, texts, fontsize=7, color=color, gid="far-pivot", toward=centre,
                        placed=placed, arrows=True)


def place_labels(ax, points, texts, fontsize=8, color="k", gid="position-label", toward=None, placed=None,
                 arrows=False):
    """Text beside each point, each placed where it overlaps no other label and no point.

    Greedy, in display coordinates, once the view is final: for each point in
    turn, the first of eight directions (at two distances) whose box is clear
    of the labels placed so far (and ``placed``) and of all the points; the
    nearest direction if none is clear. With ``toward`` (a point in data
    coordinates) only directions towards it are tried, farther out (labels of
    arrows at the edge of the view). ``arrows`` draws an arrow from each label to its point.

    Parameters
    ----------
    ax : matplotlib Axes
        With its final limits.
    points : array_like of complex
    texts : list of str
        One a point.
    fontsize : float
    color : str
    gid : str
        The texts' gid (the tests and the browser find them by it).
    toward : complex, optional
        Place labels only on the side towards this point.
    placed : list of (x0, y0, x1, y1), optional
        Boxes already taken.
    arrows : bool
        Draw an arrow from each label to its point.

    Returns
    -------
    list of (x0, y0, x1, y1)
        The boxes of all labels placed, ``placed`` included.

    Examples
    --------
    Two points 0.07 apart get labels that do not overlap:

    >>> import matplotlib; matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> fig, ax = plt.subplots()
    >>> ax.set_xlim(-1, 2); ax.set_ylim(-1, 2)  # doctest: +ELLIPSIS
    (...)
    >>> boxes = place_labels(ax, np.array([0, 0.05 + 0.05j, 1 + 1j]), ["1", "2", "3"])
    >>> len(boxes), any(a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]
    ...                 for i, a in enumerate(boxes) for b in boxes[i + 1:])
    (3, False)
    """
    fig = ax.figure
    ax.apply_aspect()
    to_display = ax.transData.transform
    pts = to_display(np.column_stack([np.real(points), np.imag(points)])) if len(points) else np.zeros((0, 2))
    scale = fig.dpi / 72.0
    h = fontsize * scale * 1.25
    placed = [] if placed is None else list(placed)
    dot = 4 * scale  # a marker's half-size, kept clear

    def clear(box):
        x0, y0, x1, y1 = box
        if any(x0 < b[2] and b[0] < x1 and y0 < b[3] and b[1] < y1 for b in placed):
            return False
        return not np.any((pts[:, 0] > x0 - dot) & (pts[:, 0] < x1 + dot) & (pts[:, 1] > y0 - dot)
                          & (pts[:, 1] < y1 + dot))

    all_directions = [np.exp(1j * a) for a in np.radians([45, 135, -45, -135, 0, 90, 180, -90])]
    centre = None if toward is None else to_display([[toward.real, toward.imag]])[0]
    for (x, y), text in zip(pts, texts):
        w = 0.62 * fontsize * scale * len(text)
        directions, radii = all_directions, (6 * scale, 14 * scale)
        if centre is not None:
            inward = complex(centre[0] - x, centre[1] - y)
            inward /= abs(inward) or 1.0
            directions = sorted((d for d in all_directions if (d * inward.conjugate()).real > 0.3),
                                key=lambda d: -(d * inward.conjugate()).real)
            radii = (26 * scale, 40 * scale, 54 * scale)
        choice = None
        for r in radii:
            for d in directions:
                cx, cy = x + (r + w / 2) * d.real, y + (r + h / 2) * d.imag
                box = (cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2)
                if clear(box):
                    choice = (cx, cy, box)
                    break
            if choice:
                break
        if choice is None:
            d = directions[0]
            cx, cy = x + (radii[0] + w / 2) * d.real, y + (radii[0] + h / 2) * d.imag
            choice = (cx, cy, (cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2))
        cx, cy, box = choice
        placed.append(box)
        where = tuple(ax.transData.inverted().transform((cx, cy)))
        if arrows:
            ax.annotate(text, ax.transData.inverted().transform((x, y)), xytext=where, fontsize=fontsize, color=color,
                        ha="center", va="center", gid=gid, annotation_clip=False,
                        arrowprops=dict(arrowstyle="-|>", color=color, lw=1.2, shrinkA=2, shrinkB=0))
        else:
            ax.text(*where, text, fontsize=fontsize, color=color, ha="center", va="center", gid=gid)
    return placed


def in_view(line, xlim, ylim, steps: int = 50) -> bool:
    """Whether any part of a drawn line (its points, or its segments sampled) lies within the limits.

    Parameters
    ----------
    line : matplotlib Line2D
    xlim, ylim : (float, float)
        The view.
    steps : int
        Samples along each segment of a drawn (not only marked) line.

    Returns
    -------
    bool
        True also for an empty line (a legend's proxy).

    Examples
    --------
    A segment whose ends both lie outside still crosses the view:

    >>> import matplotlib; matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> ax = plt.subplots()[1]
    >>> crossing, = ax.plot([-5, 5], [0.5, 0.5])
    >>> beyond, = ax.plot([5, 6], [5, 6])
    >>> in_view(crossing, (-1, 2), (-1, 2)), in_view(beyond, (-1, 2), (-1, 2))
    (True, False)
    """
    xy = np.asarray(line.get_xydata(), dtype=float)
    if len(xy) == 0:
        return True  # a legend proxy
    if len(xy) > 1 and line.get_linestyle() not in ("None", "none", ""):
        t = np.linspace(0, 1, steps)[:, None, None]
        xy = (xy[:-1] + t * (xy[1:] - xy[:-1])).reshape(-1, 2)
    inside = (xy[:, 0] >= xlim[0]) & (xy[:, 0] <= xlim[1]) & (xy[:, 1] >= ylim[0]) & (xy[:, 1] <= ylim[1])
    return bool(inside.any())
