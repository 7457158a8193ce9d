"""Chapter 3, Table 1: each cell (m poses, n path points) solved or refused on exact data.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..errors import UnderconstrainedError
from ..fourbar import FourBar
from ..mechanisms import example1_circuit
from ..problem import Coupler, Crank, MixedConstraints, MotionConstraint, Position, Problem
from .kinematics import design_msp
from .widgets import live, require_ipywidgets

__all__ = ["MIC_KINDS", "exact_constraints", "table1_cell", "table1_grid", "table1_widget"]


MIC_KINDS = ("none", "fixed_pivot", "crank", "coupler")


def exact_constraints(fourbar: FourBar, problem: Problem, phi_start: float) -> dict:
    """MIC and MOC that the source linkage of an exact sample meets, to add where Table 1 asks.

    ``fixed_pivot``, ``crank`` and ``coupler`` are the MIC of Eqs. 13-15 at
    position 1 (crank angle ``phi_start``); ``moc`` the two lines that both
    dyads meet: the line through both fixed pivots and, in the moving frame,
    the line through both moving pivots. None of them depends on the circuit.

    Parameters
    ----------
    fourbar : FourBar
        The source linkage.
    problem : Problem
        The positions sampled from it (the moving frame is its coupler frame).
    phi_start : float
        The crank's angle at position 1.

    Returns
    -------
    dict
        ``fixed_pivot``, ``crank``, ``coupler`` (each a MixedConstraints with that
        one MIC) and ``moc`` (two MotionConstraints).

    Examples
    --------
    Example 1's mechanism: its input fixed pivot (-3, 0), crank length √2 and
    coupler distance r = √13:

    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> known = exact_constraints(example1_mechanism(), Problem(()), 0.0)
    >>> known["fixed_pivot"].fixed_pivot, round(known["crank"].crank.length ** 2, 9)
    ((-3.0, 0.0), 2.0)
    >>> round(known["coupler"].coupler.r ** 2, 9), [c.type for c in known["moc"]]
    (13.0, ['fixed_pivot_on_line', 'moving_pivot_on_line'])
    """
    z1, z2, z3 = design_msp(fourbar, phi_start, 1)
    # the moving frame of a problem's positions: the coupler frame, so moving pivots as stored
    f1, f2 = fourbar.input.fixed_pivot, fourbar.output.fixed_pivot
    m1, m2 = fourbar.input.moving_pivot, fourbar.output.moving_pivot
    return {
        "fixed_pivot": MixedConstraints(fixed_pivot=(f1.real, f1.imag)),
        "crank": MixedConstraints(crank=Crank(abs(z3), theta1=0.0, phi0=float(np.angle(-z3)))),
        "coupler": MixedConstraints(coupler=Coupler(1 / abs(z1), alpha=0.0, delta=float(np.angle(z1)))),
        "moc": (MotionConstraint("fixed_pivot_on_line", through=((f1.real, f1.imag), (f2.real, f2.imag))),
                MotionConstraint("moving_pivot_on_line", through=((m1.real, m1.imag), (m2.real, m2.imag)),
                                 frame="moving")),
    }


def table1_cell(m: int, n: int, mic: str = "auto", moc: str = "auto", seed: int = 3) -> dict:
    """Solve one cell of Table 1 on positions sampled exactly from a known linkage.

    m poses and n path points are taken along 0.8 of a crank turn of
    Example 1's mechanism on the circuit of Table 3
    (:func:`~linkage_lab.mechanisms.example1_circuit`; crank from angle 0,
    ccw). ``mic`` is one of
    "none", "fixed_pivot", "crank", "coupler" or "auto" (as many as the cell
    needs: fixed pivot first, then crank); ``moc`` "none" or "auto" (as many
    exact line constraints as the G-manifold needs). The MIC and MOC are the
    true ones of the source linkage.

    Parameters
    ----------
    m, n : int
        Poses and path points.
    mic : {"auto", "none", "fixed_pivot", "crank", "coupler"}
        Which MIC to add.
    moc : {"auto", "none"}
        Whether to add the MOC the G-manifold needs.
    seed : int
        Of the generator that would place a pose whose evenly spaced index collided
        with another's (never needed: the poses are spread evenly over the positions).

    Returns
    -------
    dict
        ``status`` ("solved" or "refused"), ``entry`` (Table 1), ``message``
        (the refusal), ``mean_path_error`` and ``max_angle_error`` of the best
        linkage, ``result`` (SynthesisResult or None), ``problem``,
        ``source`` (the circuit the data lie on) and ``true_angles`` (the
        source's coupler angle at every position, poses and path points).

    Examples
    --------
    >>> table1_cell(3, 5)["status"], table1_cell(2, 4, mic="none")["status"]
    ('solved', 'refused')
    >>> c = table1_cell(2, 4, mic="fixed_pivot")
    >>> c["status"], c["entry"], bool(c["mean_path_error"] < 1.0)
    ('solved', '1 MIC', True)
    """
    from ..synthesis import synthesize, table1_entry

    source = example1_circuit()
    fb = source.linkage
    rng = np.random.default_rng(seed)
    N = m + n
    entry = table1_entry(m, n)
    out = {"m": m, "n": n, "entry": entry, "status": "refused", "message": "", "mean_path_error": None,
           "max_angle_error": None, "result": None, "problem": None, "source": source, "true_angles": None}
    if N == 0:
        out["message"] = "no positions"
        return out
    phi = 2 * np.pi * 0.8 * np.arange(N) / max(N - 1, 1)
    point, zeta = fb.coupler_pose(phi, source.sign)
    out["true_angles"] = zeta
    poses = set(np.linspace(0, N - 1, m).round().astype(int).tolist()) if m else set()
    while len(poses) < m:  # pragma: no cover - linspace rounding never collides for m <= N
        poses.add(int(rng.integers(N)))
    positions = tuple(Position(float(p.real), float(p.imag), float(zeta[i]) if i in poses else None)
                      for i, p in enumerate(point))
    problem = Problem(positions, f"Table 1 cell ({m}, {n})")
    known = exact_constraints(fb, problem, 0.0)
    need_mic = max(0, 3 - m) if (m > 0 and n > 0) else 0
    if mic == "auto":
        kinds = ["fixed_pivot", "crank"][:need_mic]
    elif mic == "none":
        kinds = []
    else:
        kinds = [mic]
    mixed = MixedConstraints()
    for k in kinds:
        mixed = replace(mixed, **{k: getattr(known[k], k)})
    fitted = N if m > 0 or N >= 5 else 2 * N - 1
    mocs = known["moc"][:max(0, 5 - fitted)] if moc == "auto" else ()
    problem = replace(problem, mixed_constraints=mixed, motion_constraints=tuple(mocs))
    out["problem"] = problem
    try:
        result = synthesize(problem)
    except UnderconstrainedError as exc:
        out["message"] = str(exc)
        return out
    out["result"] = result
    if result.best is None:
        out["message"] = "; ".join(result.notes) or "no linkage"
        return out
    out.update(status="solved", mean_path_error=result.best.mean_path_error,
               max_angle_error=result.best.max_angle_error)
    return out


def table1_grid(m_max: int = 5, n_max: int = 5, mic: str = "auto", moc: str = "auto") -> dict:
    """:func:`table1_cell` for every cell m <= m_max, n <= n_max: {(m, n): cell}.

    Parameters
    ----------
    m_max, n_max : int
        The largest m and n.
    mic, moc : str
        As :func:`table1_cell`.

    Returns
    -------
    dict of (int, int) to dict

    Examples
    --------
    >>> g = table1_grid(2, 2)
    >>> sorted(k for k, c in g.items() if c["status"] == "solved")
    [(2, 2)]
    """
    return {(m, n): table1_cell(m, n, mic, moc) for m in range(m_max + 1) for n in range(n_max + 1)}


def table1_widget():
    """Choose m, n, the MIC and whether MOC are added; the cell is solved or refused (chapter 7).

    Returns
    -------
    ipywidgets.VBox
        ``.summary`` holds the last :func:`table1_cell`, ``.message`` its line.

    Examples
    --------
    Cell (2, 4) is solved with the one MIC it needs, and refused without it:

    >>> import contextlib, io
    >>> import matplotlib; matplotlib.use("Agg")
    >>> with contextlib.redirect_stdout(io.StringIO()):
    ...     box = table1_widget()
    >>> box.summary["status"], box.summary["entry"]
    ('solved', '1 MIC')
    >>> with contextlib.redirect_stdout(io.StringIO()):
    ...     box.controls["mic"].value = "none"
    >>> box.message.split(": refused: ")[1]
    '2 poses and 4 path points: add 1 mixed constraint (coupler (r, alpha, delta), fixed pivot or crank (length, theta1, phi0)) (Table 1: 1 MIC)'
    """
    w = require_ipywidgets()
    m = w.IntSlider(value=2, min=0, max=8, description="poses m")
    n = w.IntSlider(value=4, min=0, max=8, description="points n")
    mic = w.Dropdown(options=("auto",) + MIC_KINDS, value="auto", description="MIC")
    moc = w.Dropdown(options=("auto", "none"), value="auto", description="MOC")

    def draw(s, plt):
        from ..plotting import plot_result

        if s["result"] is not None and s["result"].best is not None:
            fig = plot_result(s["result"])
            fig.set_size_inches(5.5, 4.5)

    def text(s):
        if s["status"] == "solved":
            err = s["max_angle_error"]
            return (f"({s['m']}, {s['n']}) Table 1: {s['entry']}: solved, mean path error {s['mean_path_error']:.4f}"
                    + ("" if err is None else f", max angle error {err:.4f} rad"))
        return f"({s['m']}, {s['n']}) Table 1: {s['entry']}: refused: {s['message']}"

    return live({"m": m, "n": n, "mic": mic, "moc": moc}, table1_cell, draw, text)
