"""The course's helpers for chapters 7-10: Table 1 against its source, readable figures, design.

Chapters 7-10 of the notebook course use the package as a designer would:
solve the cells of Table 1, compare with the paper's examples, and design.
These helpers measure what the chapters claim, so each claim is a number a
test checks (``tests/test_course_design.py``):

=========================  ===================================================  =======
function                   what it measures or draws                            chapter
=========================  ===================================================  =======
``source_comparison``      a solved Table 1 cell against the linkage its data   7
                           came from: the method's error, the source's error,
                           the Eq. 16 orientations, the pivots recovered
``zoom_to_task``           a linkage figure zoomed on the task, pivots outside  8, 9
                           the view marked at its edge with their coordinates
=========================  ===================================================  =======
"""

from __future__ import annotations

import numpy as np

from .metrics import circuit_errors

__all__ = ["source_comparison", "zoom_to_task"]


def _wrap(angle):
    """Angles folded into (-pi, pi]."""
    return np.angle(np.exp(1j * np.asarray(angle, dtype=float)))


def source_comparison(cell: dict) -> dict:
    """A solved Table 1 cell against the linkage its positions were sampled from (chapter 7).

    Every cell of :func:`linkage_lab.course.table1_cell` takes its positions
    exactly from one circuit of Example 1's mechanism, so that linkage solves
    every cell with zero error. What the method returns is compared with it.

    Parameters
    ----------
    cell : dict
        A solved cell of :func:`~linkage_lab.course.table1_cell`.

    Returns
    -------
    dict
        ``conditions`` (m + n), ``method_error`` (mean path error of the best
        linkage), ``source_error`` (mean path error of the source linkage on
        the same positions: round-off, as the data are its own),
        ``orientation_error`` (largest difference, in radians, between the
        orientations Eq. 16 gives the path points and the source's coupler
        angles there; None without path points, and for pure path synthesis,
        whose frame angle is free), ``pivot_distance`` (largest distance from
        a fixed pivot of the best linkage to the nearer fixed pivot of the
        source, either order of the two taken at its best).

    Examples
    --------
    Five poses: the source linkage is among the exact answers, no orientation is guessed.

    >>> from linkage_lab.course import table1_cell
    >>> s = source_comparison(table1_cell(5, 0))
    >>> s["conditions"], bool(s["source_error"] < 1e-12), s["orientation_error"]
    (5, True, None)
    """
    if cell["status"] != "solved":
        raise ValueError(f"cell ({cell['m']}, {cell['n']}) is {cell['status']}: only a solved cell has a linkage to compare")
    result, source = cell["result"], cell["source"]
    problem = cell["problem"]
    best = result.best
    true_angles = np.asarray(cell["true_angles"], dtype=float)
    source_error = circuit_errors(source, problem.z, problem.angles).mean_path_error
    points = ~problem.pose_mask
    orientation_error = None
    if problem.m > 0 and points.any():
        orientation_error = float(np.abs(_wrap(result.orientations[points] - true_angles[points])).max())
    ours = (best.fourbar.input.fixed_pivot, best.fourbar.output.fixed_pivot)
    theirs = (source.linkage.input.fixed_pivot, source.linkage.output.fixed_pivot)
    pivot_distance = min(max(abs(ours[0] - theirs[i]), abs(ours[1] - theirs[1 - i])) for i in (0, 1))
    return {"conditions": problem.m + problem.n, "method_error": best.mean_path_error,
            "source_error": float(source_error), "orientation_error": orientation_error,
            "pivot_distance": float(pivot_distance)}


def zoom_to_task(ax, z, points=(), margin: float = 0.4, labels: bool = True):
    """Zoom ``ax`` on the task positions ``z``; mark each of ``points`` outside the view at its edge.

    A synthesized linkage can have a pivot hundreds of task sizes away; drawn
    whole, the task shrinks to a dot. Zoomed on the task
    (:func:`linkage_lab.plotting.zoom`), each point outside the view gets an
    arrow at the edge, on the line from the view's centre towards it, labelled
    with its coordinates, so the figure still says where the far pivot is.

    Parameters
    ----------
    ax : matplotlib Axes
    z : array of complex
        The task's positions.
    points : sequence of complex
        Pivots (or any points) to mark when they lie outside the view.
    margin : float
        Border around the positions, as a fraction of their spread.
    labels : bool
        Write each marked point's coordinates beside its arrow.

    Returns
    -------
    list of (complex, complex)
        For each marked point: the point and where its arrow sits on the edge.

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> marks = zoom_to_task(plt.subplots()[1], np.array([0, 2 + 2j]), [1 + 1j, 1 + 40j])
    >>> [(p, complex(round(e.real, 6), round(e.imag, 6))) for p, e in marks]
    [((1+40j), (1+2.728j))]
    """
    from .plotting import zoom

    zoom(ax, z, margin)
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    centre = complex((x0 + x1) / 2, (y0 + y1) / 2)
    half_x, half_y = (x1 - x0) / 2, (y1 - y0) / 2
    inset = 0.96  # the arrow's tip just inside the frame, so it is drawn whole
    marks = []
    for p in np.asarray(points, dtype=complex).ravel():
        d = p - centre
        if abs(d.real) <= half_x and abs(d.imag) <= half_y:
            continue
        s = inset * min(half_x / abs(d.real) if d.real else np.inf, half_y / abs(d.imag) if d.imag else np.inf)
        edge = centre + s * d
        tail = edge - 0.12 * min(half_x, half_y) * d / abs(d)
        ax.annotate("", xy=(edge.real, edge.imag), xytext=(tail.real, tail.imag),
                    arrowprops={"arrowstyle": "-|>", "color": "C3", "lw": 1.5})
        if labels:
            ax.annotate(f"({p.real:.1f}, {p.imag:.1f})", xy=(tail.real, tail.imag), fontsize=7, color="C3",
                        ha="center", va="center", xytext=(0, -8 if d.imag > 0 else 8), textcoords="offset points")
        marks.append((complex(p), complex(edge)))
    return marks
