"""The result as JSON-ready data (the CLI's ``--json``) and as a readable report.

JSON contract (keys other tools read; see README "Result format"):

* ``orientations`` -- one angle per position: given at poses, computed at path
  points, for the orientation set of the best linkage;
* ``dyads`` -- each with ``type`` and its pivots in the fixed frame at the
  configuration of position 1 (coupler point at position 1, moving-frame angle
  the set's orientation of position 1), as the paper's Tables 4, 6, 8 and 10;
  prismatic dyads carry a ``line`` (two points it passes through) instead of
  the pivot at infinity;
* ``linkages`` -- best first, each stating one assembled configuration of
  itself at position 1 (on its circuit, nearest to it, or with the crank at a
  carried crank MIC's direction) and its errors.
"""

from __future__ import annotations

import numpy as np

from .input_link import given_mic
from .io import result_to_dict
from .io import point_xy as _xy

__all__ = ["TABLE1_LEGEND", "RANKING_LEGEND", "format_report"]


def _fmt_xy(p, digits=3) -> str:
    return "-" if p is None else f"{p[0]:.{digits}f}, {p[1]:.{digits}f}"


def _defect_text(item: dict) -> str:
    """'none' or the defects of one JSON linkage, with the transmission-angle range (degrees)."""
    d = item.get("defects")
    if d is None:
        return "-"
    words = [w for w, bad in (("circuit", not d["one_circuit"]), ("branch", d["branch_defect"]),
                              ("order", not d["in_order"])) if bad]
    text = ", ".join(words) if words else "none"
    if d["transmission_angle"] is not None:
        lo, hi = np.degrees(d["transmission_angle"])
        text += f" (μ {lo:.0f}-{hi:.0f}°)"
    return text + (" refined" if item.get("refined") else "")


TABLE1_LEGEND = ("Table 1 entries: FD fully defined (no constraint to add); k MIC / k MOC: k mixed / "
                 "motion constraints needed; *: a four-point task curve, unsymmetric harmonics; X: cannot be solved.")
RANKING_LEGEND = ("Columns: dyads (input first) of the dyad table; sense: the crank's turn along the positions; "
                  "circuit: the closed coupler curve the linkage runs on; defects: circuit, branch, order or none; "
                  "μ: the transmission angle's range over the motion from position 1 to the last "
                  "(90° transmits force best, near 0° or 180° poorly); μ min: its worst, min(μ, 180° - μ); "
                  "size: the largest link over the task's extent; score: the number the ranking sorts by "
                  "(after defect-free first).")


def _wrap(text: str, width: int = 100) -> list[str]:
    """A legend as indented lines of at most ``width`` characters."""
    import textwrap

    return textwrap.wrap(text, width, initial_indent="  ", subsequent_indent="  ")


def _ranking_columns(item: dict, rank_by: str) -> str:
    """Max angle error, the ranking score, worst transmission angle and size ratio of one JSON linkage.

    The score is the design score (``rank_by`` "quality") or the error score ("error"):
    the number the linkages are ranked by.
    """
    ang = "-" if item["max_angle_error"] is None else f"{item['max_angle_error']:.4f}"
    q = item["quality"]
    mu = "-" if q["transmission_min"] is None else f"{np.degrees(q['transmission_min']):.0f}°"
    score = q["score"] if rank_by == "quality" else item["score"]
    return f"{ang:>13}  {score:>7.4f}  {mu:>5}  {q['size_ratio']:>5.2f}"


def format_report(result, max_linkages: int = 10, chosen: int = 0) -> str:
    """A readable report: the case, the dyads as in the paper's tables, the ranked linkages.

    Parameters
    ----------
    result : SynthesisResult
    max_linkages : int
        Rows of the ranking shown (the chosen one is always shown).
    chosen : int
        Index of the linkage described in full (0: the best), as ``--rank chosen + 1``.

    Returns
    -------
    str
        The report, as ``linkage-lab solve`` prints it.

    Examples
    --------
    Example 2 of the paper: its Table 1 cell, and the best linkage's input
    fixed pivot, near the paper's (0.771, 3.424) of Table 6:

    >>> from linkage_lab import load_problem, synthesize
    >>> lines = format_report(synthesize(load_problem("data/examples/example2.json"))).splitlines()
    >>> print(lines[0])
    Example 2: 3 poses, 5 path points; Table 1 cell (3, 5): FD
    >>> print(next(line for line in lines if line.lstrip().startswith("fixed pivots")))
      fixed pivots   0.809, 3.480 (input) | -4.019, -2.994
    """
    data = result.to_dict()
    p = result.problem
    case = result.case
    lines = [f"{p.name or 'Problem'}: {_count(p.m, 'pose')}, {_count(p.n, 'path point')}; "
             f"Table 1 cell ({p.m}, {p.n}): {case.table1}",
             *_wrap(TABLE1_LEGEND),
             f"MSP: {case.msp}; G-manifold fit: {case.motion}; mixed constraints (MIC): "
             f"{case.mixed_constraints}, motion-constraint rows (MOC): {case.motion_constraint_rows}", ""]
    lines.append("Orientations (rad): " + ", ".join(f"{v:.3f}" for v in data["orientations"]))
    lines.append("")
    lines.append("Dyads (fixed frame, configuration of position 1):")
    lines.append(f"{'#':>3}  {'type':4}  {'set':>3}  {'fixed pivot':>18}  {'moving pivot':>18}  {'coupler point':>16}")
    cp = _fmt_xy(_xy(p.z[0]))
    for i, d in enumerate(data["dyads"]):
        fixed = _fmt_xy(d.get("fixed_pivot")) if d.get("fixed_pivot") else "line " + _fmt_xy(d["line"][0], 2)
        moving = _fmt_xy(d.get("moving_pivot")) if d.get("moving_pivot") else "line " + _fmt_xy(d["line"][0], 2)
        lines.append(f"{i:>3}  {d['type']:4}  {d['orientation_set']:>3}  {fixed:>18}  {moving:>18}  {cp:>16}")
    lines.append("")
    linkages = data["linkages"]
    if not linkages:
        lines.append("No linkage.")
    else:
        by = {"quality": "design score: errors, worst transmission angle, size", "error": "the paper's errors"}
        given = given_mic(p.mixed_constraints)
        tier = "keeping every given MIC, then " if given else ""
        lines.append(f"Linkages, best first (defect-free first, then {tier}by {by[data['rank_by']]}):")
        lines.append(f"{'rank':>4}  {'dyads':>6}  {'sense':5}  {'circuit':>7}  {'grashof':22}  {'mean path err':>13}  "
                     f"{'max angle err':>13}  {'score':>7}  {'μ min':>5}  {'size':>5}  defects")
        shown = [r for r in range(len(linkages)) if r < max_linkages or r == chosen]
        for r in shown:
            l = linkages[r]
            mark = "*" if chosen and r == chosen else " "
            lines.append(f"{r + 1:>3}{mark}  {l['dyads'][0]:>2}, {l['dyads'][1]:<2}  {str(l['sense'] or '-'):5}  "
                         f"{l['circuit']:>7}  {l['grashof']:22}  {l['mean_path_error']:>13.4f}  "
                         f"{_ranking_columns(l, data['rank_by'])}  {_defect_text(l)}")
        if len(linkages) > len(shown):
            lines.append(f"      ... {_count(len(linkages) - len(shown), 'more linkage')} (see --json)")
        lines += _wrap(RANKING_LEGEND.replace("first).", "first, then keeping every given MIC).") if given
                       else RANKING_LEGEND)
        b = linkages[chosen]
        lines.append("")
        which = "Best linkage" if chosen == 0 else f"Linkage of rank {chosen + 1} (*)"
        where = ("at position 1 with its crank at the MIC's direction" if "crank" in b["mic"]
                 else "nearest to position 1")  # a crank MIC prescribes the configuration there
        lines.append(f"{which}, assembled {where}:")
        lines.append(f"  fixed pivots   {_fmt_xy(b['fixed_pivots'][0])} (input) | {_fmt_xy(b['fixed_pivots'][1])}")
        lines.append(f"  moving pivots  {_fmt_xy(b['moving_pivots'][0])} | {_fmt_xy(b['moving_pivots'][1])}")
        lines.append(f"  coupler point  {_fmt_xy(b['coupler_point'])}, angle {b['coupler_angle']:.4f} rad")
        names = {"fixed_pivot": "fixed pivot", "crank": "crank", "coupler": "coupler"}
        missed = [names[k] for k in given if k not in b["mic"]]
        see = " (see the note)" if chosen == 0 else ""  # lost_mic_note's is of the best
        if b["mic"]:
            lines.append(f"  the input dyad (dyad {b['dyads'][0]}) carries the MIC: "
                         + ", ".join(names[k] for k in b["mic"])
                         + (f"; not the {' and '.join(missed)} MIC{see}" if missed else ""))
        elif missed:
            lines.append(f"  it carries none of the given MIC: not the {' and '.join(missed)} MIC{see}")
    if data["notes"]:
        lines.append("")
        lines += ["Note: " + n for n in data["notes"]]
    return "\n".join(lines)


def _count(k: int, word: str) -> str:
    """'1 pose', '2 poses', '0 poses'."""
    return f"{k} {word}" + ("" if k == 1 else "s")
