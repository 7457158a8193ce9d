"""--refine keeps the MIC exactly: the refinement holds the MIC-carrying input dyad's constrained entries fixed.

Problems from random crank-rockers (either sense, cell (2, 4): one MIC), the MIC
taken from the source mechanism: its input fixed pivot, its crank (length and
direction at position 1), or its coupler (the input moving pivot in the moving
frame). Every linkage of ``synthesize(..., refine=True)``, refined or not,
carries that MIC on its input dyad to rounding.
"""

from dataclasses import replace

import numpy as np
import pytest

from linkage_lab.mechanisms import random_problems
from linkage_lab.problem import Coupler, Crank, MixedConstraints
from linkage_lab.synthesis import synthesize


def crank_direction_at_position_1(fourbar, circuit, position):
    """The input link's direction at the configuration of ``circuit`` nearest to ``position``."""
    c = fourbar.circuits()[circuit]
    phi, _ = c.parameters(c.nearest(np.array([position])))
    return float(phi[0])


@pytest.mark.parametrize("kind", ["fixed_pivot", "crank", "coupler"])
def test_refined_linkages_keep_the_mic_of_a_known_mechanism(kind):
    refined = 0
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
            assert kind in link.mic
            if kind == "fixed_pivot":
                assert abs(d.fixed_pivot - A0) < 1e-9 * max(1.0, abs(A0))
            elif kind == "crank":
                assert abs(d.length - l) < 1e-9 * l
                if link.refined:  # the direction at position 1: the refinement's first input angle is held
                    got = crank_direction_at_position_1(link.fourbar, link.circuit, p.positions[0].z)
                    assert abs(np.angle(np.exp(1j * (got - direction)))) < 1e-6
            else:
                assert abs(d.moving_pivot - a) < 1e-9 * abs(a)
            refined += link.refined
    assert refined >= 3  # the refinement ran and returned linkages (the assertions above are about them)


@pytest.mark.xfail(strict=True, reason="a crank MIC's direction is the MSP's at the task curve's t = 0; an algebraic "
                   "linkage meets position 1 on the circuit that fits all positions best, in another assembly or at "
                   "a crank angle its input cannot reach at the MIC's direction (POSE notes, session 5)")
def test_every_linkage_carrying_a_crank_mic_has_its_direction_at_position_1():
    """Exact (2, 4) problems (either crank sense) with the source's crank length and its direction at position 1:
    every linkage said to carry the crank MIC, simulated at position 1 (its configuration nearest to it on its
    circuit), has its crank there at the MIC's direction. Refined linkages do (the test above); today up to
    1.8 rad off among the algebraic ones of 8 problems."""
    worst = 0.0
    for fb, p in random_problems(2, 4, 8, np.random.default_rng(31)):
        direction = crank_direction_at_position_1(fb, 0, p.positions[0].z)
        q = replace(p, mixed_constraints=MixedConstraints(crank=Crank(fb.input.length, 0.0, direction)))
        for link in synthesize(q).linkages:
            if "crank" in link.mic:
                got = crank_direction_at_position_1(link.fourbar, link.circuit, p.positions[0].z)
                worst = max(worst, abs(np.angle(np.exp(1j * (got - direction)))))
    assert worst < 1e-6
