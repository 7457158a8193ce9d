"""Every matplotlib drawing of the package: positions, pose frames, curves, linkages.

Conventions: equal aspect, labelled axes, path points as dots, poses as small
frames (x axis red, y axis green), the two circuits of a linkage as solid and
dashed coupler curves.
"""

from __future__ import annotations

import numpy as np


def _plt():
    import matplotlib.pyplot as plt

    return plt


def _axes(ax):
    if ax is None:
        fig, ax = _plt().subplots(figsize=(6, 5))
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    return ax


def frame_size(z) -> float:
    """A pose-frame arrow length suited to the spread of the positions."""
    z = np.asarray(z, dtype=complex)
    spread = max(np.ptp(z.real), np.ptp(z.imag), 1e-9)
    return 0.08 * spread


def draw_positions(problem, ax=None, orientations=None, size=None, label=True):
    """Path points as dots and poses as frames; ``orientations`` draws the computed ones dashed.

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> from linkage_lab import Problem
    >>> p = Problem.from_dict({"positions": [{"x": 0, "y": 0, "angle": 0.5}, {"x": 1, "y": 1}]})
    >>> ax = draw_positions(p)
    >>> len(ax.lines) >= 2
    True
    """
    ax = _axes(ax)
    z = problem.z
    size = size or frame_size(z)
    pose = problem.pose_mask
    ax.plot(z[~pose].real, z[~pose].imag, "o", color="k", ms=5, label="path points" if label else None)
    ax.plot(z[pose].real, z[pose].imag, "s", color="C3", ms=5, label="poses" if label else None)
    for i, p in enumerate(problem.positions):
        angle = p.angle if p.is_pose else (None if orientations is None else orientations[i])
        if angle is not None:
            style = "-" if p.is_pose else ":"
            for a, colour in ((angle, "C3"), (angle + np.pi / 2, "C2")):
                e = size * np.exp(1j * a)
                ax.plot([p.x, p.x + e.real], [p.y, p.y + e.imag], style, color=colour, lw=1.5)
        ax.annotate(str(i + 1), (p.x, p.y), textcoords="offset points", xytext=(4, 4), fontsize=8)
    return ax


def draw_curve(points, ax=None, **kw):
    """A curve given as complex samples."""
    ax = _axes(ax)
    points = np.asarray(points)
    ax.plot(points.real, points.imag, **kw)
    return ax


def draw_linkage(fourbar, phi: float, sign: int, ax=None, color="C0", label=None):
    """The linkage's links at input angle φ on assembly sign ``sign``."""
    ax = _axes(ax)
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
    """Coupler curves of every circuit: the highlighted one solid, others dashed."""
    ax = _axes(ax)
    for i, c in enumerate(fourbar.circuits()):
        _, pts, _ = c.sample(count)
        pts = np.append(pts, pts[0])
        solid = highlight is None or i == highlight
        ax.plot(pts.real, pts.imag, "-" if solid else "--", color=color, lw=1.5 if solid else 1.0,
                alpha=1.0 if solid else 0.6, label=f"circuit {i}")
    return ax


def plot_result(result, linkage: int = 0, ax=None, show_task_curve: bool = True):
    """Positions, task curve and one synthesized linkage with both circuits (Figs. 3-8).

    Returns the matplotlib Figure.
    """
    ax = _axes(ax)
    fig = ax.figure
    problem = result.problem
    if not result.linkages:
        draw_positions(problem, ax)
        ax.set_title(f"{problem.name}: no linkage")
        return fig
    lk = result.linkages[linkage]
    oset = result.orientation_sets[lk.orientation_set]
    if show_task_curve and oset.curve is not None:
        pts = result.frame.point_out(oset.curve.sample(300))
        draw_curve(pts, ax, color="0.6", lw=1, label="task curve")
    draw_circuits(lk.fourbar, ax, highlight=lk.circuit)
    circuit = lk.fourbar.circuits()[lk.circuit]
    phi, sign = circuit.parameters(np.array([lk.errors.parameters[0]]))
    draw_linkage(lk.fourbar, float(phi[0]), int(sign[0]), ax, color="C0")
    draw_positions(problem, ax, orientations=oset.orientations)
    err = lk.max_angle_error
    ax.set_title(f"{problem.name}: {lk.grashof}, mean path error {lk.mean_path_error:.4f}"
                 + ("" if err is None else f", max angle error {err:.4f} rad"), fontsize=9)
    ax.legend(loc="best", fontsize=7)
    return fig
