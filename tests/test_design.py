"""Results keep the designer's word: the MIC in the input dyad, constraints on the dyad they name, and a
ranking by design quality. Truth is a simulated mechanism each time (or the paper's Example 3)."""

import json
import math
import os
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

from linkage_lab import load_problem
from linkage_lab.defects import linkage_defects
from linkage_lab.dyads import Dyad
from linkage_lab.errors import ProblemError
from linkage_lab.fourbar import FourBar
from linkage_lab.mechanisms import random_grashof_fourbar, random_problems, sample_problem
from linkage_lab.metrics import circuit_errors_many
from linkage_lab.problem import Coupler, Crank, MixedConstraints, MotionConstraint
from linkage_lab.quality import linkage_size, shortest_link, task_extent, worst_transmission
from linkage_lab.synthesis import synthesize

sys.path.insert(0, os.path.dirname(__file__))
from mic_checks import check_crank  # noqa: E402

PAPER_EXAMPLE3 = (0.0948, 0.0389)  # mean path error, max angle error (paper, Sec. 6)


# -- 1. the MIC is kept in the returned linkage ------------------------------------------------
@pytest.mark.parametrize("m, n", [(2, 4), (2, 3), (2, 6), (1, 5), (3, 3), (5, 0)])
def test_a_fixed_pivot_mic_is_the_input_pivot_of_every_linkage(m, n):
    """Random mechanisms (either crank sense), the MIC their true input pivot: every linkage, the best first,
    drives from exactly there, and says so."""
    hits = 0
    for fb, p in random_problems(m, n, 12, np.random.default_rng(100 + 10 * m + n), fixed_pivot_mic=True):
        if m == 1:  # Table 1 asks for a second MIC: the true crank
            p = replace(p, mixed_constraints=replace(p.mixed_constraints, crank=_true_crank(fb, p)))
        result = synthesize(p)
        assert result.linkages, result.notes
        A0 = fb.input.fixed_pivot
        for link in result.linkages:
            assert abs(link.fourbar.input.fixed_pivot - A0) < 1e-9 * max(1.0, abs(A0))
            assert "fixed_pivot" in link.mic
            assert result.dyad_roles[link.dyads[0]] == "mic"
        hits += result.best.mean_path_error < 0.05 * task_extent(p.z)
    assert hits >= 10  # the MIC costs accuracy (the input link is no longer free), but not the task


def _true_crank(fb, p) -> Crank:
    """The source's crank as a MIC: its length and its direction at the configuration of position 1."""
    c = fb.circuits()[0]
    phi, _ = c.parameters(c.nearest(np.array([p.positions[0].z])))
    return Crank(fb.input.length, 0.0, float(phi[0]))


def test_example3_drives_from_the_motor_at_1_3_with_the_papers_figures_or_better(examples_dir):
    result = synthesize(load_problem(examples_dir / "example3.json"))
    best = result.best
    assert best.fourbar.input.fixed_pivot == pytest.approx(1 + 3j, abs=1e-12)
    assert best.configuration["fixed"][0] == pytest.approx(1 + 3j, abs=1e-12)
    assert best.mic == ("fixed_pivot",) and best.defects.defect_free
    assert best.mean_path_error <= PAPER_EXAMPLE3[0] and best.max_angle_error <= PAPER_EXAMPLE3[1]
    data = result.to_dict()
    assert data["linkages"][0]["mic"] == ["fixed_pivot"]
    assert data["dyads"][best.dyads[0]]["role"] == "mic"
    assert data["dyads"][best.dyads[0]]["fixed_pivot"] == pytest.approx([1.0, 3.0], abs=1e-12)
    # the best's orientations are those at which its input dyad reaches every path point
    reached = data["orientation_sets"][best.orientation_set]["reached_by"]
    modulus = np.array(data["orientation_sets"][best.orientation_set]["modulus"])
    assert reached == best.dyads[0] and modulus[~result.problem.pose_mask] == pytest.approx(1, abs=1e-12)


def test_crank_and_coupler_mics_fix_the_input_dyad():
    """The crank MIC fixes the input link's length in every linkage, and its direction at position 1 in every
    linkage that says it carries it (the others cannot reach that direction: :func:`mic_checks.check_crank`);
    the coupler MIC its moving pivot -1/z1 in the moving frame (r and delta - alpha), exactly, in every
    linkage."""
    carried = 0
    for fb, p in random_problems(2, 4, 6, np.random.default_rng(21)):
        a = fb.input.moving_pivot  # the coupler point's frame: a = -1/z1 = -r exp(-j(delta - alpha))
        coupler = Coupler(abs(a), 0.0, float(np.angle(-1 / a)))
        for mic in (MixedConstraints(crank=_true_crank(fb, p)), MixedConstraints(coupler=coupler)):
            q = replace(p, mixed_constraints=mic)
            result = synthesize(q)
            for link in result.linkages:
                if mic.crank is not None:
                    assert link.mic in ((), ("crank",))
                    assert abs(link.fourbar.input.length - fb.input.length) < 1e-12 * fb.input.length
                    carried += check_crank(link, q, mic.crank.length, mic.crank.phi0, 1e-9)
                else:
                    assert link.mic == ("coupler",)
                    assert abs(link.fourbar.input.moving_pivot - a) < 1e-12 * abs(a)
    assert carried >= 100


# -- 2. constraints bind the dyad they name ---------------------------------------------------
def _poses(fb, m, seed, sense=1):
    rng = np.random.default_rng(seed)
    return sample_problem(fb, m, 0, rng, sense=sense, span=0.7)


@pytest.mark.parametrize("seed", range(6))
def test_a_point_and_a_line_bind_one_dyad_each(seed):
    """Four exact poses of a mechanism: its output pivot as a point constraint on the output, a line through its
    input pivot (random direction) on the input. The constrained dyads meet them, the motion is reproduced."""
    rng = np.random.default_rng(seed)
    fb = random_grashof_fourbar(rng)
    p = _poses(fb, 4, seed, sense=1 if seed % 2 else -1)
    A0, B0 = fb.input.fixed_pivot, fb.output.fixed_pivot
    d = np.exp(1j * rng.uniform(0, np.pi))
    line = MotionConstraint("fixed_pivot_on_line", through=((A0.real, A0.imag), ((A0 + d).real, (A0 + d).imag)),
                            applies_to="input")
    point = MotionConstraint("fixed_pivot_at", point=(B0.real, B0.imag), applies_to="output")
    result = synthesize(replace(p, motion_constraints=(line, point)))
    L = line.line()
    assert result.linkages
    for link in result.linkages:
        inp, out = link.fourbar.input, link.fourbar.output
        assert abs(L[0] * inp.fixed_pivot.real + L[1] * inp.fixed_pivot.imag + L[2]) < 1e-9
        assert abs(out.fixed_pivot - B0) < 1e-9
    best = result.best
    assert best.mean_path_error < 1e-8 and best.max_angle_error < 1e-8
    # the source is among the linkages: on the line the input meets the poses in a few places, one of them its own
    assert _source_linkage(result, fb) is not None
    # the input dyads are free to move along the line; the output ones are not free at all
    roles = set(result.dyad_roles)
    assert roles == {"input", "output"}


@pytest.mark.parametrize("seed", range(4))
def test_a_moving_pivot_constraint_binds_the_input_only(seed):
    """Five exact poses: the input's moving pivot (moving frame) given; the other dyad comes free."""
    rng = np.random.default_rng(40 + seed)
    fb = random_grashof_fourbar(rng)
    p = _poses(fb, 5, seed)
    a = fb.input.moving_pivot
    c = MotionConstraint("moving_pivot_at", point=(a.real, a.imag), frame="moving", applies_to="input")
    result = synthesize(replace(p, motion_constraints=(c,)))
    for link in result.linkages:
        assert abs(link.fourbar.input.moving_pivot - a) < 1e-9
    best = result.best
    assert best.mean_path_error < 1e-8 and best.max_angle_error < 1e-8
    assert _source_linkage(result, fb) is not None  # the free output: one of the Burmester dyads is the source's


def test_a_point_constraint_on_both_dyads_is_refused_naming_applies_to():
    doc = {"positions": [{"x": 0, "y": 0, "angle": 0}, {"x": 1, "y": 0, "angle": 0.2}, {"x": 1, "y": 1, "angle": 0.4}],
           "motion_constraints": [{"type": "fixed_pivot_at", "point": [0.5, 2]}]}
    with pytest.raises(ProblemError, match='applies_to is "both" \\(the default\\) for fixed_pivot_at: give '
                                           '"applies_to": "input" or "output"'):
        load_problem(doc)
    with pytest.raises(ProblemError, match="applies_to is 'left'"):
        load_problem(dict(doc, motion_constraints=[{"type": "fixed_pivot_on_line", "through": [[0, 0], [1, 1]],
                                                    "applies_to": "left"}]))
    ok = load_problem(dict(doc, motion_constraints=[dict(doc["motion_constraints"][0], applies_to="output")]))
    assert ok.motion_constraints[0].applies_to == "output" and ok.to_dict()["motion_constraints"][0]["applies_to"] == "output"


def test_a_constraint_on_one_dyad_leaves_the_other_short_of_conditions():
    """Three poses need two conditions on each dyad: one on the output alone is refused, naming the input."""
    fb = random_grashof_fourbar(np.random.default_rng(5))
    p = _poses(fb, 3, 5)
    B0 = fb.output.fixed_pivot
    c = MotionConstraint("fixed_pivot_at", point=(B0.real, B0.imag), applies_to="output")
    from linkage_lab.errors import UnderconstrainedError
    with pytest.raises(UnderconstrainedError, match="add 2 motion constraints binding the input dyad"):
        synthesize(replace(p, motion_constraints=(c,)))


def test_shared_pivots_make_no_linkage(examples_dir):
    """Example 3 with a fixed-pivot point on the output: no linkage of zero ground link (the issue's 8.5e-15);
    two fixed-pivot lines on both dyads: no linkage of two dyads pivoting at the lines' intersection."""
    p = load_problem(examples_dir / "example3.json")
    q = replace(p, motion_constraints=(MotionConstraint("fixed_pivot_at", point=(0.5, 2.0), applies_to="output"),))
    result = synthesize(q)
    extent = task_extent(p.z)
    assert result.linkages
    for link in result.linkages:
        assert link.fourbar.output.fixed_pivot == pytest.approx(0.5 + 2j, abs=1e-9)
        assert link.fourbar.input.fixed_pivot == pytest.approx(1 + 3j, abs=1e-12)
        assert shortest_link(link.fourbar) >= 1e-6 * extent
    rng = np.random.default_rng(4)
    poses = sample_problem(random_grashof_fourbar(rng), 3, 3, rng)  # two senses: a dyad of each at the crossing
    lines = (MotionConstraint("fixed_pivot_on_line", through=((0.0, 0.0), (1.0, 1.0))),
             MotionConstraint("fixed_pivot_on_line", through=((0.0, 2.0), (2.0, 0.0))))
    result = synthesize(replace(poses, motion_constraints=lines))
    for d in result.dyads:
        assert d.fixed_pivot == pytest.approx(1 + 1j, abs=1e-9)  # every dyad pivots at the intersection
    assert not result.linkages and any("share a pivot" in n for n in result.notes)


# -- 3. ranking by design quality ----------------------------------------------------------------
def _source_linkage(result, fb):
    for link in result.linkages:
        got = sorted([link.fourbar.input.fixed_pivot, link.fourbar.output.fixed_pivot], key=lambda w: (w.real, w.imag))
        want = sorted([fb.input.fixed_pivot, fb.output.fixed_pivot], key=lambda w: (w.real, w.imag))
        if all(abs(a - b) < 1e-7 for a, b in zip(got, want)) and link.defects.defect_free:
            return link
    return None


def _compact_problems(count, seed):
    """Five exact poses from compact (source no larger than 2.5 task extents), well transmitting (mu_min >= 35
    degrees over the motion) random crank-rockers, either crank sense, spans of 0.4-0.9 of a turn."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        fb = random_grashof_fourbar(rng)
        p = sample_problem(fb, 5, 0, rng, sense=1 if len(out) % 2 == 0 else -1, span=rng.uniform(0.4, 0.9))
        c = fb.circuits()[0]
        errs = circuit_errors_many(fb.circuits(), p.z, p.angles)
        d = linkage_defects(fb, 0, errs, 1.0)
        mu = worst_transmission(d.transmission_angle)
        size = linkage_size(fb) / task_extent(p.z)
        if c is not None and d.defect_free and mu >= math.radians(35) and size <= 2.5:
            out.append((fb, p, mu, size))
    return out


def test_five_exact_poses_give_back_a_compact_well_transmitting_linkage():
    """Every Burmester pair meets the poses exactly: the ranking must prefer the compact, well transmitting
    ones. The best is within 1.5 times the source's size and 5 degrees of its worst transmission angle, and
    nothing ranked above the source is oversized or nearer a dead centre than that."""
    worse_by_error = 0
    for fb, p, mu, size in _compact_problems(24, seed=2026):
        result = synthesize(p)
        best = result.best
        assert best.mean_path_error < 1e-8 and best.defects.defect_free
        assert best.quality.size_ratio <= 1.5 * size
        assert best.quality.transmission_min >= mu - math.radians(5)
        source = _source_linkage(result, fb)
        assert source is not None
        for link in result.linkages[:result.linkages.index(source)]:
            assert link.quality.size_ratio <= 1.5 * size and link.quality.transmission_min >= mu - math.radians(5)
        by_error = synthesize(p, rank_by="error").best
        worse_by_error += (by_error.quality.size_ratio > 3 * size
                           or by_error.quality.transmission_min < mu - math.radians(15))
    assert worse_by_error >= 3  # the set is hard: ranked by error alone, some best linkages are bad designs


def test_rank_by_error_is_the_papers_ranking_and_quality_the_default():
    fb = random_grashof_fourbar(np.random.default_rng(8))
    p = sample_problem(fb, 3, 5, np.random.default_rng(8))
    q, e = synthesize(p), synthesize(p, rank_by="error")
    assert q.rank_by == "quality" and e.rank_by == "error"
    free = [l for l in e.linkages if l.defects.defect_free]
    assert [l.score for l in free] == sorted(l.score for l in free)
    freeq = [l for l in q.linkages if l.defects.defect_free]
    assert [l.quality.score for l in freeq] == sorted(l.quality.score for l in freeq)
    assert sorted(l.score for l in q.linkages) == sorted(l.score for l in e.linkages)  # the same linkages
    for l in q.linkages:  # the score's terms, as the docstring of linkage_lab.quality states them
        t = l.quality
        assert t.error == l.score and t.size_ratio == pytest.approx(linkage_size(l.fourbar) / task_extent(p.z))
        assert t.score == pytest.approx(t.error + t.transmission_term + t.size_term, abs=1e-15)
    with pytest.raises(ProblemError, match="rank_by"):
        synthesize(p, rank_by="speed")


def test_cli_rank_by_and_the_json_keep_every_linkage_with_its_terms(tmp_path, examples_dir):
    def run(*args):
        return subprocess.run([sys.executable, "-m", "linkage_lab", "solve", *args], capture_output=True, text=True)

    f = str(examples_dir / "example1.json")
    quality = json.loads(run(f, "--json").stdout)
    error = json.loads(run(f, "--json", "--rank-by", "error").stdout)
    assert quality["rank_by"] == "quality" and error["rank_by"] == "error"
    assert len(quality["linkages"]) == len(error["linkages"]) == len(synthesize(load_problem(f)).linkages)
    for item in quality["linkages"]:
        assert set(item["quality"]) == {"score", "error", "transmission_min", "size_ratio", "transmission_term",
                                        "size_term"}
    text = run(f).stdout
    assert "score" in text and "μ min" in text and "design score" in text
    assert run(f, "--rank-by", "speed").returncode == 2


def test_dyad_types_and_max_size_bound_the_search():
    """A slider-crank's five exact poses give its PR dyad, unless dyad_types says RR only; max_size drops
    every linkage larger than it, with a note."""
    rng = np.random.default_rng(12)
    crank = Dyad("RR", None, 0j, 0.4 + 0.3j, 0.5)
    slider = Dyad("PR", None, moving_pivot=-1.2 + 0.4j, line=(0.0, 1.0, 0.2))
    fb = FourBar(crank, slider)
    p = sample_problem(fb, 5, 0, rng, span=0.6)
    types = {d.type for d in synthesize(p).dyads}
    assert "PR" in types
    rr = synthesize(replace(p, dyad_types=("RR",)))
    assert {d.type for d in rr.dyads} == {"RR"} and any("dyad_types" in n for n in rr.notes)
    q = sample_problem(random_grashof_fourbar(rng), 5, 0, rng)
    sizes = sorted(l.quality.size_ratio for l in synthesize(q).linkages)
    limit = sizes[len(sizes) // 2]
    bounded = synthesize(replace(q, max_size=limit))
    assert bounded.linkages and all(l.quality.size_ratio <= limit for l in bounded.linkages)
    assert any("max_size" in n for n in bounded.notes)
    for bad, words in [({"dyad_types": ["XX"]}, "dyad_types[0] is 'XX'"), ({"dyad_types": ["PR"]}, "no RR dyad"),
                       ({"max_size": 0}, "max_size is 0.0"), ({"max_size": "big"}, "'max_size' is 'big'")]:
        with pytest.raises(ProblemError, match=words.replace("[", "\\[").replace("]", "\\]")):
            load_problem(dict(p.to_dict(), **bad))


def test_task_extent_is_the_largest_distance_between_two_positions():
    rng = np.random.default_rng(0)
    for k in range(100):
        n = int(rng.integers(2, 80))
        z = rng.normal(size=n) + 1j * rng.normal(size=n) * rng.uniform(0.01, 3)
        if k % 3 == 0:  # points on a circle: every one a hull vertex
            z = np.exp(1j * rng.uniform(0, 6, n)) * rng.uniform(1, 1.001, n)
        if k % 5 == 0:  # collinear: no hull
            z = (1 + 2j) + (0.3 - 0.4j) * rng.uniform(-1, 1, n)
        brute = float(np.abs(z[:, None] - z[None, :]).max())
        assert task_extent(z) == pytest.approx(brute, rel=1e-12)


# -- the input dyad of the MIC against a simulated mechanism ----------------------------------------
@pytest.mark.parametrize("kinds", [("fixed_pivot",), ("crank",), ("coupler",), ("fixed_pivot", "crank"),
                                   ("fixed_pivot", "coupler"), ("crank", "coupler"),
                                   ("fixed_pivot", "crank", "coupler")])
def test_the_dyad_held_to_the_mic_is_the_source_input_at_its_true_orientations(kinds):
    """Given a mechanism's true orientations at every position, the dyad fitted with any combination of its
    true MIC held is its input dyad, to rounding; its reach gives back those orientations; and the MSP made of
    that dyad (Eqs. 13-15) is that dyad again."""
    from linkage_lab.input_link import held_dyad, msp_dyad
    from linkage_lab.reach import reaching_orientations
    from linkage_lab.orientation import MSP

    for seed in range(5):
        rng = np.random.default_rng(60 + seed)
        fb = random_grashof_fourbar(rng)
        phi = rng.uniform(0, 2 * np.pi) + np.sort(rng.uniform(0, 5, 7))
        z, zeta = fb.coupler_pose(phi, fb.circuits()[0].sign)
        A0, a, l = fb.input.fixed_pivot, fb.input.moving_pivot, fb.input.length
        direction = np.angle(z[0] + np.exp(1j * zeta[0]) * a - A0)  # the crank at position 1
        given = {"fixed_pivot": (A0.real, A0.imag), "crank": Crank(l, 0.0, float(direction)),
                 "coupler": Coupler(abs(a), 0.0, float(np.angle(-1 / a)))}
        mic = MixedConstraints(**{k: given[k] for k in kinds})
        pose = np.zeros(len(z), dtype=bool)
        pose[[0, 3]] = True
        for mask in (None, pose):
            d = held_dyad(mic, z, zeta, mask)
            assert abs(d.fixed_pivot - A0) < 1e-9 and abs(d.moving_pivot - a) < 1e-9 and abs(d.length - l) < 1e-9
        back, modulus = reaching_orientations(d, z, zeta + 0.01 * rng.normal(size=len(z)), pose)
        np.testing.assert_allclose(np.angle(np.exp(1j * (back - zeta)))[~pose], 0, atol=1e-9)
        np.testing.assert_allclose(modulus[~pose], 1, atol=1e-9)
        u = np.exp(1j * direction)
        msp = MSP(z1=-1 / a, z2=-A0, z3=-l * u, case="fully constrained")
        m = msp_dyad(msp)
        assert abs(m.fixed_pivot - A0) < 1e-12 and abs(m.moving_pivot - a) < 1e-12 and abs(m.length - l) < 1e-12


def test_the_ranking_and_the_mic_dyad_do_not_depend_on_where_the_problem_sits(examples_dir):
    """Example 3 moved, turned and scaled: the same best linkage, moved likewise (its input pivot at the moved
    MIC), the same score terms (all dimensionless)."""
    from linkage_lab.problem import transform_problem

    p = load_problem(examples_dir / "example3.json")
    a = synthesize(p).best
    scale, turn, shift = 3.7, 1.1, 20 - 7j
    b = synthesize(transform_problem(p, scale, turn, shift)).best
    w = scale * np.exp(1j * turn)
    assert b.fourbar.input.fixed_pivot == pytest.approx(w * (1 + 3j) + shift, abs=1e-9)
    assert b.mean_path_error == pytest.approx(scale * a.mean_path_error, rel=1e-6)
    for key in ("error", "transmission_min", "size_ratio", "score"):
        assert getattr(b.quality, key) == pytest.approx(getattr(a.quality, key), rel=1e-6)


def test_a_constraint_on_the_input_is_held_by_the_dyad_that_carries_the_mic():
    """With a MIC, a motion constraint on the input binds the MIC's dyad: a line through the source's input
    moving pivot (with its fixed-pivot MIC), or through its input fixed pivot (with its coupler or crank MIC),
    is met by every linkage's input, to 1e-9; the output is fitted free."""
    for fb, p in random_problems(2, 4, 6, np.random.default_rng(77)):
        rng = np.random.default_rng(int(abs(p.z[0]) * 1e6))
        A0, a = fb.input.fixed_pivot, fb.input.moving_pivot
        d = np.exp(1j * rng.uniform(0, np.pi))
        moving_line = MotionConstraint("moving_pivot_on_line", through=((a.real, a.imag), ((a + d).real, (a + d).imag)),
                                       frame="moving", applies_to="input")
        fixed_line = MotionConstraint("fixed_pivot_on_line", through=((A0.real, A0.imag), ((A0 + d).real, (A0 + d).imag)),
                                      applies_to="input")
        coupler = Coupler(abs(a), 0.0, float(np.angle(-1 / a)))
        for mic, moc in [(MixedConstraints(fixed_pivot=(A0.real, A0.imag)), moving_line),
                         (MixedConstraints(coupler=coupler), fixed_line),
                         (MixedConstraints(crank=_true_crank(fb, p)), fixed_line)]:
            result = synthesize(replace(p, mixed_constraints=mic, motion_constraints=(moc,)))
            assert result.linkages, result.notes
            L = moc.line()
            for link in result.linkages:
                w = link.fourbar.input.moving_pivot if moc.type.startswith("moving") else link.fourbar.input.fixed_pivot
                assert abs(L[0] * w.real + L[1] * w.imag + L[2]) < 1e-9
                if mic.crank is None:
                    assert link.mic
                else:  # the crank's direction at position 1 is carried where the linkage can reach it
                    check_crank(link, result.problem, mic.crank.length, mic.crank.phi0, 1e-9)
