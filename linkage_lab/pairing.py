"""Pairing dyads into four-bars (Algorithm 1, step 5): the rule :func:`~linkage_lab.synthesis.synthesize` and
:meth:`~linkage_lab.batch.BatchResult.evaluate` share.

Two dyads of one orientation set were fitted to the same poses and make a
four-bar; with m >= 1 given poses the moving frame is the same for every set,
so dyads of different senses may be paired too, except a dyad that carries the
MIC (it meets its own set's orientations only). A dyad's role says which dyads
it pairs with: "both" (the paper: any two), or an input ("mic", "input") with
an "output". Two free dyads that are the same root twice (|q_a · q_b| = 1) make
no linkage; a free pair is driven by a crank where one of them is one
(:func:`~linkage_lab.fourbar.crank_driven`); pairs sharing a pivot or with a
link shorter than :data:`~linkage_lab.quality.SHORT_LINK` of the task's extent
(:func:`~linkage_lab.quality.is_degenerate`), and linkages larger than
``max_size`` times the extent, are dropped.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np

from .fourbar import FourBar, crank_driven
from .quality import is_degenerate, linkage_size

__all__ = ["Pairs", "pair_dyads"]


@dataclass
class Pairs:
    """The four-bars of a set of dyads, and what was dropped.

    Attributes
    ----------
    pairs : list of ((int, int), FourBar)
        (input dyad, output dyad) indices and the four-bar.
    prismatic : list of (int, int, bool)
        Pairs with no crank-driven four-bar: (a, b, free), free when both dyads
        are prismatic, else ``a`` binds the input but is prismatic.
    degenerate, oversized : int
        Pairs dropped as degenerate, linkages dropped as larger than ``max_size``.

    Examples
    --------
    >>> Pairs().pairs, Pairs().degenerate
    ([], 0)
    """

    pairs: list = field(default_factory=list)
    prismatic: list = field(default_factory=list)
    degenerate: int = 0
    oversized: int = 0


def pair_dyads(dyads, sets, roles, unit_q, m: int, extent: float, max_size: float | None = None) -> Pairs:
    """The four-bars of every two dyads that may be paired, by the rule of the module docstring.

    Parameters
    ----------
    dyads : sequence of Dyad
    sets : sequence of int
        Each dyad's orientation set.
    roles : sequence of str
        Each dyad's role: "both", "mic", "input" or "output".
    unit_q : array (D, 8)
        The dyads' unit G-manifold coefficients, for the repeated-root test.
    m : int
        Poses given (0: only dyads of one set pair).
    extent : float
        The task's extent (:func:`~linkage_lab.quality.task_extent`).
    max_size : float, optional
        Largest linkage, in extents (:func:`~linkage_lab.quality.linkage_size`).

    Returns
    -------
    Pairs

    Examples
    --------
    The two dyads of the paper's Example 1 mechanism make one crank-rocker:

    >>> from linkage_lab.dyads import q_from_dyad
    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> fb = example1_mechanism()
    >>> ds = [fb.output, fb.input]
    >>> q = np.array([q_from_dyad(d) / np.linalg.norm(q_from_dyad(d)) for d in ds])
    >>> found = pair_dyads(ds, [0, 0], ["both", "both"], q, 5, 10.0)
    >>> [(ab, f.grashof()) for ab, f in found.pairs]
    [((1, 0), 'crank-rocker')]
    """
    out = Pairs()
    Q = np.asarray(unit_q, dtype=float).reshape(len(dyads), 8)
    gram = np.abs(Q @ Q.T).tolist()  # |q_a . q_b| of every two dyads
    inputs = [a for a, r in enumerate(roles) if r in ("mic", "input")]
    outputs = [b for b, r in enumerate(roles) if r == "output"]
    both = [a for a, r in enumerate(roles) if r == "both"]
    candidates = [(a, b, False) for a in inputs for b in outputs] + \
        [(a, b, True) for a, b in itertools.combinations(both, 2)]
    for a, b, free in candidates:
        if sets[a] != sets[b] and (m == 0 or roles[a] == "mic"):
            continue  # a MIC dyad meets its own set's orientations only
        if free and abs(gram[a][b] - 1) < 1e-6:
            continue  # a repeated root: the same dyad twice
        fb = crank_driven(dyads[a], dyads[b]) if free else (FourBar(dyads[a], dyads[b]) if dyads[a].type == "RR" else None)
        if fb is None:
            out.prismatic.append((a, b, free))
            continue
        if is_degenerate(fb, extent):
            out.degenerate += 1
            continue
        if max_size is not None and linkage_size(fb) > max_size * extent:
            out.oversized += 1
            continue
        out.pairs.append(((a, b) if fb.input is dyads[a] else (b, a), fb))
    return out
