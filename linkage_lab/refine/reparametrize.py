"""Re-parametrization: the positions' parameters t_i from a linkage's crank angles.

The paper's method gives each position a parameter t_i by a rule (chord
length) and fits the task curve at those t_i (Eq. 19). For a four-bar that
meets the positions exactly, t_i is the input crank's angle at position i as a
fraction of a turn, φ_i = φ_1 + ω t_i; chord length can be far from it (up to
0.08 of a turn on Example 1). :func:`reparametrize` reads t_i off the best
linkage's crank angles and solves again while the best linkage improves.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..parameters import crank_angle_parameters
from ..problem import Problem
from .budget import EXACT, TWO_PI  # noqa: F401 (TWO_PI: the doctest)
from .ranking import resorted, ranking

__all__ = ["crank_parameters", "reparametrize"]


def crank_parameters(linkage) -> tuple[str, np.ndarray] | None:
    """The sense and parameters t_i of the positions from a linkage's input crank angles.

    The input angle at the configuration nearest to each position, unwrapped along
    the input order, as a fraction of a turn from position 1. None when the angles
    are not monotone within one turn (a rocking input, or an order defect).

    Parameters
    ----------
    linkage : Linkage
        Its ``fourbar``, ``circuit`` and ``errors.parameters`` (the configurations nearest the positions).

    Returns
    -------
    (str, ndarray) or None
        The sense ("ccw" or "cw") and t_i, t_1 = 0.

    Examples
    --------
    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> from linkage_lab.metrics import circuit_errors
    >>> from types import SimpleNamespace
    >>> fb = example1_mechanism()
    >>> point, zeta = fb.coupler_pose(np.array([3.0, 2.5, 1.0]), 1)
    >>> link = SimpleNamespace(fourbar=fb, circuit=0, errors=circuit_errors(fb.circuits()[0], point, zeta))
    >>> sense, t = crank_parameters(link)
    >>> sense, (t * TWO_PI).round(6).tolist()
    ('cw', [0.0, 0.5, 2.0])
    """
    circuit = linkage.fourbar.circuits()[linkage.circuit]
    phi, _ = circuit.parameters(linkage.errors.parameters)
    return crank_angle_parameters(phi)


def reparametrize(problem: Problem, result, solve, rounds: int = 4):
    """Solve again with t_i from the best linkage's crank angles while the best linkage improves.

    Parameters
    ----------
    problem : Problem
    result : SynthesisResult
        The algebraic solve to start from.
    solve : callable
        ``solve(problem, senses, parameters)`` returning a SynthesisResult
        (:func:`linkage_lab.synthesis.synthesize` without refinement).
    rounds : int
        At most this many re-solves.

    Returns
    -------
    SynthesisResult
        The best of the solves (by :func:`ranking`).

    Examples
    --------
    Example 1 (5 poses and 7 path points on the paper's coupler curve): the best
    linkage's error score falls from 0.086 with chord-length t_i to 0.022 with
    the t_i of its own crank angles:

    >>> from linkage_lab import load_problem, synthesize
    >>> problem = load_problem("data/examples/example1.json")
    >>> solve = lambda p, senses, t: synthesize(p, senses=senses, parameters=t, rank_by="error")
    >>> first = solve(problem, ("ccw", "cw"), None)
    >>> again = reparametrize(problem, first, solve)
    >>> round(first.best.score, 3), round(again.best.score, 3), again.notes[-1].split(":")[0]
    (0.086, 0.022, 're-parametrized')
    """
    if problem.n == 0:
        return result  # poses only: no task curve, nothing to re-parametrize
    key = ranking(problem)
    best = result = resorted(result)
    current = result
    declined = None
    for _ in range(rounds):
        start = next((p for p in (crank_parameters(l) for l in current.linkages) if p is not None), None)
        if start is None:
            break
        sense, t = start
        try:
            new = resorted(solve(problem, (sense,), {sense: t}))
        except Exception:  # a solve that cannot be done at these parameters: keep what we have
            break
        if not new.linkages or key(new.best) >= key(best.best):
            declined = (sense, t, new)  # not refined here: refine_problem may take it up
            break
        best = current = new
        if best.best.score < EXACT:
            break
    if best is not result:
        best.notes.append("re-parametrized: the positions' parameters t_i were taken from the crank angles "
                          "of the best linkage and the problem solved again")
    best.refinement = replace(best.refinement, declined=declined)
    return best


