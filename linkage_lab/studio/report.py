"""The studio's report of the chosen linkage and the dyads, as HTML for the panel.

:func:`solution_html` says what the problem is (its cell of Table 1), which
linkage is shown, its defects, transmission angle and score, and its errors on
each circuit of its dyad pair; :func:`dyad_table_html` lists the dyads with the
shown pair marked. Angles are in degrees, positions counted from 1.

Examples
--------
>>> import matplotlib; matplotlib.use("Agg")
>>> from linkage_lab.studio import Studio
>>> studio = Studio(ui=False)
>>> "linkage 1 of" in solution_html(studio), dyad_table_html(studio).startswith("<table class='lls-dyads'>")
(True, True)
"""

from __future__ import annotations

import html
import math

from ..input_link import given_mic
from ..io import dyad_to_dict

__all__ = ["dyad_table_html", "solution_html"]


def solution_html(s) -> str:
    """The problem's cell, the chosen linkage's errors on each circuit, defects, transmission angle and score.

    Parameters
    ----------
    s : Studio
        The studio whose problem and chosen linkage are shown.

    Returns
    -------
    str
        HTML: the problem (``lls-case``), the linkage (``lls-solution``), its
        defects, transmission angle and score (``lls-quality``), its errors on
        each circuit of its dyad pair, its own in bold (``lls-errors``); or the refusal.

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> from linkage_lab.studio import Studio
    >>> studio = Studio(ui=False)
    >>> f"{studio.linkage.mean_path_error:.4f}" in solution_html(studio)
    True
    """
    p = s.problem
    head = (f"<div class='lls-case'>{html.escape(p.name or 'problem')}: {p.m} pose(s), {p.n} path point(s)"
            + (f", {p.mixed_constraints.count} MIC" if p.mixed_constraints.count else "")
            + (f", {p.motion_rows} MOC row(s)" if p.motion_constraints else "") + "</div>")
    lk = s.linkage
    if lk is None:
        return head + f"<div class='lls-refusal' style='color:#c00'><b>Refused:</b> {html.escape(s.message or '')}</div>"
    rows = []
    for other in s.result.linkages:
        if other.dyads == lk.dyads and other.orientation_set == lk.orientation_set:
            ang = "-" if other.max_angle_error is None else f"{math.degrees(other.max_angle_error):.2f}°"
            mark = " style='font-weight:bold'" if other.circuit == lk.circuit else ""
            rows.append((other.circuit, f"<tr{mark}><td>{other.circuit}</td><td class='lls-mpe'>"
                                        f"{other.mean_path_error:.4f}</td><td class='lls-mae'>{ang}</td></tr>"))
    rows.sort()
    d = lk.defects
    if d is None:
        quality = "defects not computed"
    else:
        flaws = [name for name, bad in (("circuit defect", not d.one_circuit), ("branch defect", d.branch_defect),
                                        ("order defect", not d.in_order)) if bad]
        quality = ", ".join(flaws) if flaws else "no circuit, branch or order defect"
        if d.transmission_angle is not None:
            lo, hi = (math.degrees(v) for v in d.transmission_angle)
            quality += f"; transmission angle {lo:.1f}° to {hi:.1f}°"
    return (head + f"<div class='lls-solution'>linkage {s.linkage_index + 1} of {len(s.result.linkages)}"
            f"{' (the best)' if s.linkage_index == 0 else ''}: dyads {lk.dyads[0]} + {lk.dyads[1]}, {lk.grashof}, "
            f"circuit {lk.circuit}</div>"
            f"<div class='lls-quality'>{html.escape(quality)}; "
            f"{html.escape(_score_text(lk, given_mic(p.mixed_constraints)))}</div>"
            "<table class='lls-errors'><tr><th>circuit</th><th>mean path error</th><th>max angle error</th></tr>"
            + "".join(r for _, r in rows) + "</table>")

def _score_text(lk, given: tuple) -> str:
    """The chosen linkage's score (the ranking's key), the MIC its input dyad carries and the given MIC it misses."""
    q = lk.quality
    text = (f"score {lk.score:.4f}" if q is None else
            f"design score {q.score:.4f} (error {q.error:.4f} + transmission {q.transmission_term:.4f} "
            f"+ size {q.size_term:.4f})")
    if lk.mic:
        text += "; the input dyad carries the MIC: " + ", ".join(m.replace("_", " ") for m in lk.mic)
    missed = [m.replace("_", " ") for m in given if m not in lk.mic]
    if missed:
        text += "; it misses the " + " and ".join(missed) + " MIC"
    return text


def dyad_table_html(s) -> str:
    """The dyads (fixed frame, configuration of position 1), the shown pair marked, as HTML.

    Parameters
    ----------
    s : Studio
        The studio whose result's dyads are listed.

    Returns
    -------
    str
        An HTML table (``lls-dyads``): number, type, orientation set, fixed and
        moving pivot; the shown linkage's two dyads on a blue background.

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> from linkage_lab.studio import Studio
    >>> studio = Studio(ui=False)
    >>> dyad_table_html(studio).count("background"), len(studio.linkage.dyads)
    (2, 2)
    """
    if s.result is None:
        return "<table class='lls-dyads'></table>"
    result = s.result
    z0 = result.problem.z[0] if len(result.problem.z) else 0j
    data = [dict(dyad_to_dict(d, z0, float(result.orientation_sets[k].orientations[0])), orientation_set=k)
            for d, k in zip(result.dyads, result.dyad_sets)]  # as in to_dict(), without the rest
    lk = s.linkage
    chosen = set(lk.dyads) if lk is not None else set()
    fmt = lambda v: "-" if v is None else f"{v[0]:.3f}, {v[1]:.3f}"
    rows = []
    for i, d in enumerate(data):
        fixed = fmt(d.get("fixed_pivot")) if d.get("fixed_pivot") else "line " + fmt(d["line"][0])
        moving = fmt(d.get("moving_pivot")) if d.get("moving_pivot") else "line " + fmt(d["line"][0])
        mark = " style='background:#dbe9f6'" if i in chosen else ""
        rows.append(f"<tr{mark}><td>{i}</td><td>{d['type']}</td><td>{d['orientation_set']}</td>"
                    f"<td>{fixed}</td><td>{moving}</td></tr>")
    return ("<table class='lls-dyads'><tr><th>#</th><th>type</th><th>set</th><th>fixed pivot</th>"
            "<th>moving pivot</th></tr>" + "".join(rows) + "</table>")
