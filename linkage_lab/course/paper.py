"""Chapter 6, the paper's examples: its input tables, its dyads beside ours, its linkages, Fig. 6.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..fourbar import FourBar
from ..mechanisms import fourbar_from_points
from ..problem import MixedConstraints, Problem

__all__ = ["positions_table", "compare_with_paper", "all_poses_problem", "paper_linkage"]


def positions_table(problem: Problem) -> str:
    """The positions as the paper's input tables (Tables 3, 5, 7, 9).

    Parameters
    ----------
    problem : Problem

    Returns
    -------
    str
        One row a position: number, pose or point, x, y and ζ.

    Examples
    --------
    >>> from linkage_lab import Position
    >>> print(positions_table(Problem((Position(1.0, 2.0, 0.5), Position(0.25, -1.0)))))
    No.  Type of data        x        y   ζ (rad)
      1  Pose            1.000    2.000     0.500
      2  Point           0.250   -1.000         -
    """
    lines = [f"{'No.':>3}  {'Type of data':<12} {'x':>8} {'y':>8} {'ζ (rad)':>9}"]
    for i, p in enumerate(problem.positions):
        kind = "Pose" if p.is_pose else "Point"
        ang = f"{p.angle:9.3f}" if p.is_pose else f"{'-':>9}"
        lines.append(f"{i + 1:>3}  {kind:<12} {p.x:8.3f} {p.y:8.3f} {ang}")
    return "\n".join(lines)


def compare_with_paper(result, paper: dict) -> tuple[str, list[float]]:
    """Each of the paper's dyads (Tables 4, 6, 8, 10) beside our nearest RR dyad.

    Dyads are compared as the paper prints them: fixed and moving pivot in the
    fixed frame at the configuration of position 1. Returns the table and,
    for each paper dyad, the distance (max over both pivots) to our nearest.

    Parameters
    ----------
    result : SynthesisResult
    paper : dict
        One example of ``data/examples/paper_tables.json``: its ``dyads``.

    Returns
    -------
    table : str
    distances : list of float
        One a paper dyad (inf where we have no RR dyad).

    Examples
    --------
    Example 2: both dyads of Table 6 are found within 0.9 (the paper's optimal
    parametrization of its Ref. 24 differs from the chord length used here):

    >>> import json
    >>> from linkage_lab import load_problem, synthesize
    >>> tables = json.load(open("data/examples/paper_tables.json"))
    >>> table, distances = compare_with_paper(synthesize(load_problem("data/examples/example2.json")),
    ...                                       tables["example2"])
    >>> [round(d, 3) for d in distances]
    [0.269, 0.847]
    >>> print(table.splitlines()[1])
        1     0.771,   3.424    -2.927,   0.266  |    1     0.809,   3.480    -2.862,   0.527     0.269
    """
    ours = [d for d in result.to_dict()["dyads"] if d["type"] == "RR"]
    fmt = lambda p: f"{p[0]:8.3f},{p[1]:8.3f}"
    lines = [f"{'paper':>5}  {'fixed pivot':>17}  {'moving pivot':>17}  | {'ours':>4}  {'fixed pivot':>17}  "
             f"{'moving pivot':>17}  {'distance':>8}"]
    dist = []
    for i, (f, m) in enumerate(paper["dyads"]):
        gaps = [max(np.hypot(*np.subtract(f, d["fixed_pivot"])), np.hypot(*np.subtract(m, d["moving_pivot"])))
                for d in ours]
        j = int(np.argmin(gaps)) if gaps else None
        if j is None:
            lines.append(f"{i + 1:>5}  {fmt(f)}  {fmt(m)}  |  none")
            dist.append(np.inf)
            continue
        d = ours[j]
        dist.append(float(gaps[j]))
        lines.append(f"{i + 1:>5}  {fmt(f)}  {fmt(m)}  | {j:>4}  {fmt(d['fixed_pivot'])}  {fmt(d['moving_pivot'])}"
                     f"  {gaps[j]:8.3f}")
    return "\n".join(lines), dist


def all_poses_problem(problem: Problem) -> Problem:
    """Every position as a pose: path points get angles interpolated between the poses (Fig. 6).

    This is what a pure motion synthesis would ask a designer to supply. The
    angle at a path point is interpolated linearly, in path order, between the
    neighbouring given pose angles (unwrapped), constant beyond the first and
    last pose.

    Parameters
    ----------
    problem : Problem
        With at least one pose.

    Returns
    -------
    Problem
        Every position a pose, without the MIC and MOC.

    Examples
    --------
    >>> from linkage_lab import load_problem
    >>> p = all_poses_problem(load_problem("data/examples/example2.json"))
    >>> p.m, p.n, round(p.positions[2].angle, 3)
    (8, 0, -0.102)
    """
    mask = problem.pose_mask
    idx = np.flatnonzero(mask)
    if idx.size == 0:
        raise ValueError("no poses to interpolate from")
    angles = np.unwrap(problem.angles[idx])
    full = np.interp(np.arange(len(mask)), idx, angles)
    positions = tuple(replace(p, angle=float(p.angle if p.is_pose else full[i])) for i, p in enumerate(problem.positions))
    return replace(problem, positions=positions, mixed_constraints=MixedConstraints(), motion_constraints=(),
                   name=f"{problem.name}, all positions as poses")


def paper_linkage(paper: dict, angle0: float = 0.0) -> FourBar:
    """The four-bar the paper shows for an example: its two ``shown`` dyads of Tables 4, 6, 8, 10.

    The tables give fixed and moving pivots with the coupler point at position 1;
    ``angle0`` is the moving frame's angle there (the pose angle of position 1,
    or the orientation given to it).

    Parameters
    ----------
    paper : dict
        One example of ``data/examples/paper_tables.json``: ``dyads``, ``shown``, ``coupler_point``.
    angle0 : float
        The moving frame's angle at position 1, radians.

    Returns
    -------
    FourBar

    Examples
    --------
    Fig. 5's linkage of Example 2 (Table 6's dyads 1 and 2):

    >>> import json
    >>> tables = json.load(open("data/examples/paper_tables.json"))
    >>> fb = paper_linkage(tables["example2"], 0.161)
    >>> fb.grashof(), round(fb.input.length, 3)
    ('crank-rocker', 4.863)
    """
    (f1, m1), (f2, m2) = (paper["dyads"][k - 1] for k in paper["shown"])
    return fourbar_from_points(f1, m1, f2, m2, paper["coupler_point"], angle0)
