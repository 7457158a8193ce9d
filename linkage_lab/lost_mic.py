"""The note on a MIC the best linkage does not keep: which, and why.

The ranking (:func:`linkage_lab.results.rank_key`) puts defect-free linkages
first, then those that keep every MIC the problem gives. Where the best does not
keep one, :func:`lost_mic_note` says which and why, and :func:`note_lost_mic`
puts that note among a result's notes (``synthesize`` does, so the JSON's
``notes`` and the text report carry it).
"""

from __future__ import annotations

import math

from .input_link import given_mic
from .problem import Problem
from .results import Linkage, SynthesisResult, has_defect, keeps_mic, plural

__all__ = ["lost_mic_note", "note_lost_mic"]

_MIC_NAMES = {"fixed_pivot": "fixed pivot", "crank": "crank", "coupler": "coupler"}
_LOST = "the best linkage does not keep the "  # how every note of lost_mic_note begins


def _never_points(linkage: Linkage, direction: float) -> bool:
    """Its circuit rocks over an arc that leaves the crank MIC's direction out."""
    arc = linkage.fourbar.circuits()[linkage.circuit].arc
    return arc is not None and (direction - arc[0]) % (2 * math.pi) > arc[1] - arc[0]


def lost_mic_note(linkages: list[Linkage], problem: Problem) -> str | None:
    """Where the best of ``linkages`` (ranked) misses a MIC the problem gives: which, and why.

    Why: the linkages that keep every given MIC have defects while the best has
    none (:func:`rank_key`: defect-free linkages rank first), or (pure path
    synthesis refined) are not sane (:func:`linkage_lab.refine.ranking.ranking`),
    or none of them keeps it (with a crank MIC, where it is so: the circuit of
    every one that misses it rocks over an arc that leaves the crank's
    direction at position 1 out).

    Parameters
    ----------
    linkages : list of Linkage
        Best first.
    problem : Problem

    Returns
    -------
    str or None
        None where the best keeps every given MIC, without a MIC or without a linkage.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> from linkage_lab.problem import Crank, MixedConstraints
    >>> problem = SimpleNamespace(m=2, mixed_constraints=MixedConstraints(crank=Crank(1.0, 0.0, 0.5)))
    >>> free = SimpleNamespace(defects=None, mic=())
    >>> flawed = SimpleNamespace(defects=SimpleNamespace(defect_free=False), mic=("crank",))
    >>> print(lost_mic_note([free, flawed, flawed], problem))
    the best linkage does not keep the crank MIC: all 2 linkages that keep every given MIC have defects (the best of them ranks 2; defect-free linkages rank first)
    >>> lost_mic_note([flawed, free], problem) is None
    True

    No linkage keeps it: here one whose input rocks over [1, 2] rad, never at the MIC's 0.5:

    >>> rocker = SimpleNamespace(defects=None, mic=(), circuit=0,
    ...                          fourbar=SimpleNamespace(circuits=lambda: [SimpleNamespace(arc=(1.0, 2.0))]))
    >>> print(lost_mic_note([rocker], problem))
    the best linkage does not keep the crank MIC: no returned linkage keeps every given MIC (the circuit of each that misses the crank MIC rocks over an arc that leaves its direction at position 1 out)
    """
    given = given_mic(problem.mixed_constraints)
    if not linkages or keeps_mic(linkages[0], given):
        return None
    best = linkages[0]
    head = _LOST + " and ".join(_MIC_NAMES[k] for k in given if k not in best.mic) + " MIC: "
    keeping = [r for r, l in enumerate(linkages) if keeps_mic(l, given)]
    if keeping:
        r, one = keeping[0], len(keeping) == 1
        who = "the one linkage that keeps" if one else f"all {len(keeping)} linkages that keep"
        if has_defect(linkages[r].defects) and not has_defect(best.defects):
            flaw, why = "has defects" if one else "have defects", "defect-free linkages rank first"
        elif problem.m == 0:  # the refinement of pure path synthesis ranks sane linkages first
            flaw, why = "is not sane" if one else "are not sane", "sane linkages rank first"
        else:
            return head + f"the best linkage that keeps every given MIC ranks {r + 1}"
        rank = f"it ranks {r + 1}" if one else f"the best of them ranks {r + 1}"
        return head + f"{who} every given MIC {flaw} ({rank}; {why})"
    crank = problem.mixed_constraints.crank
    text = head + "no returned linkage keeps every given MIC"
    direction = None if crank is None else crank.theta1 + crank.phi0
    if crank is not None and all(_never_points(l, direction) for l in linkages if "crank" not in l.mic):
        text += " (the circuit of each that misses the crank MIC rocks over an arc that leaves its direction at "
        text += "position 1 out)"
    return text


def note_lost_mic(result: SynthesisResult) -> SynthesisResult:
    """The result with its note of :func:`lost_mic_note` (one, for its linkages as ranked now).

    A note of an earlier ranking is replaced.

    Parameters
    ----------
    result : SynthesisResult
        Changed in place.

    Returns
    -------
    SynthesisResult
        The same result.

    Examples
    --------
    >>> from linkage_lab import load_problem, synthesize
    >>> result = synthesize(load_problem("data/examples/example3.json"))   # a fixed-pivot MIC, kept
    >>> [n for n in note_lost_mic(result).notes if n.startswith(_LOST)]
    []
    """
    note = lost_mic_note(result.linkages, result.problem)
    result.notes = [n for n in result.notes if not n.startswith(_LOST)] + ([note] if note else [])
    return result
