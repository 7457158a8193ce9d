"""--refine keeps the MIC exactly: the refinement holds the MIC-carrying input dyad's constrained entries fixed.

Problems from random crank-rockers (either sense, cell (2, 4): one MIC), the MIC
taken from the source mechanism: its input fixed pivot, its crank (length and
direction at position 1), or its coupler (the input moving pivot in the moving
frame). Every linkage of ``synthesize(..., refine=True)``, refined or not,
carries the fixed-pivot or coupler MIC on its input dyad to rounding; the crank
MIC, which also fixes the configuration at position 1, every linkage that says
it carries it, and a linkage that does not say so cannot be assembled with its
crank at that direction on its circuit (:func:`check_crank`).
"""

import os
import sys
from dataclasses import replace

import numpy as np
import pytest

from linkage_lab.mechanisms import random_problems
from linkage_lab.problem import Coupler, Crank, MixedConstraints
from linkage_lab.synthesis import synthesize

sys.path.insert(0, os.path.dirname(__file__))
from mic_checks import check_crank, position_1_direction as crank_direction_at_position_1  # noqa: E402


@pytest.mark.parametrize("kind", ["fixed_pivot", "crank", "coupler"])
def test_refined_linkages_keep_the_mic_of_a_known_mechanism(kind):
    refined = carried = best_carries = 0
    for fb, p in random_problems(2, 4, 6, np.random.default_rng(31)):
        A0, a, l = fb.input.fixed_pivot, fb.input.moving_pivot, fb.input.length
        direction = crank_direction_at_position_1(fb, 0, p.positions[0].z)
        mic = {"fixed_pivot": MixedConstraints(fixed_pivot=(A0.real, A0.imag)),
               "crank": MixedConstraints(crank=Crank(l, 0.0, direction)),
               "coupler": MixedConstraints(coupler=Coupler(abs(a), 0.0, float(np.angle(-1 / a))))}[kind]
        result = synthesize(replace(p, mixed_constraints=mic), refine=True)
        assert result.linkages
        for link in result.linkages:
            d = link.fourbar.input
            if kind == "fixed_pivot":
                assert link.mic == ("fixed_pivot",)
                assert abs(d.fixed_pivot - A0) < 1e-9 * max(1.0, abs(A0))
            elif kind == "crank":  # the direction at position 1: the refinement's first input angle is held
                carried += check_crank(link, p, l, direction, 1e-6 if link.refined else 1e-9)
            else:
                assert link.mic == ("coupler",)
                assert abs(d.moving_pivot - a) < 1e-9 * abs(a)
            refined += link.refined
        if kind == "crank":
            best_carries += "crank" in result.best.mic
    assert refined >= 3  # the refinement ran and returned linkages (the assertions above are about them)
    if kind == "crank":
        assert carried >= 6 and best_carries >= 5


def test_every_linkage_carrying_a_crank_mic_has_its_direction_at_position_1():
    """Exact (2, 4) problems (either crank sense) with the source's crank length and its direction at position 1:
    every linkage said to carry the crank MIC has its crank there at the MIC's direction, in the configuration
    it reports for position 1 and by simulation (:func:`check_crank`, to 1e-9); before the linkages were read at
    position 1 where the crank points so, their configurations nearest to position 1 were up to 3.1 rad off."""
    carried = best_carries = 0
    for fb, p in random_problems(2, 4, 8, np.random.default_rng(31)):
        direction = crank_direction_at_position_1(fb, 0, p.positions[0].z)
        q = replace(p, mixed_constraints=MixedConstraints(crank=Crank(fb.input.length, 0.0, direction)))
        result = synthesize(q)
        for link in result.linkages:
            carried += check_crank(link, q, fb.input.length, direction, 1e-9)
        best_carries += "crank" in result.best.mic
    assert carried >= 100 and best_carries >= 7
