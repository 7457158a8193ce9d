"""A linkage says which MIC it carries (``Linkage.mic``, the report's and the JSON's "mic"): it carries them.

Problems from random Grashof four-bars over 0.4-0.95 of a turn, the crank turning
either way (every second problem clockwise), with a pose at position 1 or not, the
MIC taken from the source mechanism: its input's fixed pivot, its crank (length and
direction at position 1, split at random between θ1 and φ0) and its coupler (r and
δ - α, α at random). Every linkage that says it carries a MIC is checked against the
four-bar itself (:mod:`mic_checks`): the fixed pivot where the MIC puts it, the
coupler point r from the input's moving pivot in the direction δ - α, and the
crank's length and direction in the configuration it reports for position 1 and by
simulating it there (to 1e-9; 1e-6 for refined linkages). A linkage that does not
claim the crank MIC cannot be assembled with its crank at that direction on its
circuit.
"""

import os
import sys
from dataclasses import replace

import numpy as np
import pytest

from linkage_lab.problem import MixedConstraints
from linkage_lab.synthesis import synthesize

sys.path.insert(0, os.path.dirname(__file__))
from mic_checks import check_claims, problems, source_mic  # noqa: E402

def test_every_linkage_that_says_it_carries_the_crank_mic_does():
    """120 problems, (2, 4) and (3, 5), three seeds, with and without a pose at position 1. Measured: every
    problem has linkages that carry the crank MIC; the best carries it in all 120 (ranked before those that miss
    it, results.rank_key; 118 of 120 when the ranking did not look at the MIC, 115 at c55b727); before position 1
    was read at the crank's direction, every best linkage claimed it, up to 3.1 rad off there."""
    total = best = 0
    rng = np.random.default_rng(0)
    for m, n in ((2, 4), (3, 5)):
        for first_pose in (False, True):
            for seed in (1, 2, 3):
                group = 0
                for fb, p, direction in problems(m, n, 10, seed, first_pose):
                    mic = source_mic(fb, direction, ("crank",), rng)
                    carried, best_carries = check_claims(synthesize(replace(p, mixed_constraints=mic)), fb,
                                                         direction, mic)
                    assert carried >= 1
                    group += best_carries
                    total += 1
                best += group
    assert total == 120 and best == 120


@pytest.mark.parametrize("first_pose", [False, True])
@pytest.mark.parametrize("m, n", [(2, 4), (3, 5)])
def test_refined_linkages_that_say_they_carry_the_crank_mic_do(m, n, first_pose):
    """refine=True: refined and algebraic linkages alike (1e-6 refined); the best carries the crank MIC in every
    one of these problems (measured: 48 of 48 over three seeds, four problems each)."""
    rng = np.random.default_rng(1)
    for fb, p, direction in problems(m, n, 3, 5, first_pose):
        mic = source_mic(fb, direction, ("crank",), rng)
        carried, best_carries = check_claims(synthesize(replace(p, mixed_constraints=mic), refine=True), fb,
                                             direction, mic)
        assert carried >= 1 and best_carries


@pytest.mark.parametrize("kind", ["fixed_pivot", "coupler"])
@pytest.mark.parametrize("first_pose", [False, True])
def test_every_linkage_carries_the_fixed_pivot_or_coupler_mic_of_a_known_mechanism(kind, first_pose):
    """(2, 4) and (3, 5), the source's fixed pivot (to 1e-9 of its distance from the origin) or coupler (r and
    δ - α to 1e-9): every linkage says it carries it, and does."""
    rng = np.random.default_rng(2)
    count = 0
    for m, n in ((2, 4), (3, 5)):
        for fb, p, direction in problems(m, n, 6, 7, first_pose):
            mic = source_mic(fb, direction, (kind,), rng)
            result = synthesize(replace(p, mixed_constraints=mic))
            assert result.linkages
            check_claims(result, fb, direction, mic)
            count += len(result.linkages)
    assert count >= 100


@pytest.mark.parametrize("kinds", [("fixed_pivot", "crank"), ("crank", "coupler"), ("fixed_pivot", "coupler")])
def test_two_mic_claims_hold_on_one_pose_and_four_points(kinds):
    """Cell (1, 4) (two MIC), the pose at position 1 or not: each claim of every linkage holds; with the crank MIC,
    the linkages that do not claim it cannot reach its direction on their circuit."""
    rng = np.random.default_rng(3)
    for first_pose in (False, True):
        for fb, p, direction in problems(1, 4, 4, 11, first_pose):
            mic = source_mic(fb, direction, kinds, rng)
            result = synthesize(replace(p, mixed_constraints=mic))
            assert result.linkages
            check_claims(result, fb, direction, mic)


def test_the_stacked_reading_at_the_crank_is_read_at_crank():
    """score_circuits reads position 1 at the crank's direction inside its one stacked pass
    (circuit_errors_many); read_at_crank does it to errors already measured: the same errors, to 1e-12, on
    every circuit of every linkage of crank-MIC problems (full-turn and rocking circuits, poses at position 1
    or not)."""
    from linkage_lab.fourbar import trace_circuits
    from linkage_lab.metrics import circuit_errors_many, read_at_crank, score_circuits

    rng = np.random.default_rng(4)
    rocking = 0
    for first_pose in (False, True):
        for fb, p, direction in problems(2, 4, 4, 13, first_pose):
            mic = source_mic(fb, direction, ("crank",), rng)
            result = synthesize(replace(p, mixed_constraints=mic))
            fourbars = list({id(link.fourbar): link.fourbar for link in result.linkages}.values())
            stacked = [e for errs in score_circuits(fourbars, p.z, p.angles, direction) for e in errs]
            circuits = [c for cs in trace_circuits(fourbars) for c in cs]
            again = read_at_crank(circuits, circuit_errors_many(circuits, p.z, p.angles), p.z, p.angles, direction)
            assert len(stacked) == len(again) == len(circuits)
            for e, f in zip(stacked, again):
                np.testing.assert_allclose(e.path_errors, f.path_errors, rtol=0, atol=1e-12)
                np.testing.assert_allclose(np.exp(2j * np.pi * e.parameters), np.exp(2j * np.pi * f.parameters),
                                           rtol=0, atol=1e-12)
                np.testing.assert_allclose(e.angle_errors, f.angle_errors, rtol=0, atol=1e-12)
                assert e.mean_path_error == pytest.approx(f.mean_path_error, abs=1e-12)
            rocking += sum(c.arc is not None for c in circuits)
    assert rocking >= 20


def test_the_report_says_where_a_crank_mic_linkage_is_assembled():
    """The text report names the configuration it prints: with the crank MIC carried, the one with the crank at
    the MIC's direction at position 1 (its input moving pivot printed there); without a crank MIC, nearest."""
    from linkage_lab.report import format_report

    rng = np.random.default_rng(5)
    fb, p, direction = next(problems(2, 4, 1, 3, False))
    mic = source_mic(fb, direction, ("crank",), rng)
    result = synthesize(replace(p, mixed_constraints=mic))
    assert "crank" in result.best.mic
    text = format_report(result)
    assert "Best linkage, assembled at position 1 with its crank at the MIC's direction:" in text
    best = result.best
    pin = best.fourbar.input.fixed_pivot + mic.crank.length * np.exp(1j * direction)
    assert abs(best.configuration["moving"][0] - pin) < 1e-9
    assert f"{best.configuration['moving'][0].real:.3f}" in text
    fixed = MixedConstraints(fixed_pivot=(fb.input.fixed_pivot.real, fb.input.fixed_pivot.imag))
    assert "Best linkage, assembled nearest to position 1:" in format_report(
        synthesize(replace(p, mixed_constraints=fixed)))
