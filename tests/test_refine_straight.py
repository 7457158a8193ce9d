"""Straight lines: collinear points with revolute joints only give an RR-RR four-bar that meets them in order.

Independent truth: the segment itself. The coupler points of the best refined
linkage at the configurations nearest to the points lie within 1e-3 of the
segment's length of it, mean and largest distance to the points, and run along
it in the points' order.

Six points (the issue's case) give no real dyad at all: the refinement starts
from Hoekens' straight-line linkage placed on the segment
(:mod:`linkage_lab.straight_line`). A line meets a four-bar's coupler curve (a
sextic) in at most six points, so six is also the most that can be met exactly.
"""

import numpy as np
import pytest

from linkage_lab import load_problem
from linkage_lab.problem import Problem
from linkage_lab.refine.ranking import extent
from linkage_lab.straight_line import hoekens_linkage, placed_on_segment, straight_segment
from linkage_lab.synthesis import synthesize


def check_on_segment(result, z):
    best = result.best
    assert best is not None, result.notes
    fb = best.fourbar
    assert fb.input.type == "RR" and fb.output.type == "RR"
    assert best.defects.defect_free
    L = abs(z[-1] - z[0])
    u = (z[-1] - z[0]) / L
    met = best.errors.points  # the coupler points nearest to the positions
    assert np.mean(np.abs(met - z)) <= 1e-3 * L
    along = ((met - z[0]) * np.conj(u)).real
    across = ((met - z[0]) * np.conj(u)).imag
    assert np.max(np.abs(across)) <= 1e-3 * L  # on the segment's line
    assert np.all(np.diff(along) > 0)  # in the points' order along it
    return float(np.mean(np.abs(met - z)) / L)


def test_the_straight_line_example(examples_dir):
    p = load_problem(examples_dir / "straight_line.json")
    assert p.dyad_types == ("RR",) and p.m == 0
    check_on_segment(synthesize(p, refine=True, rank_by="error"), p.z)


@pytest.mark.parametrize("n", [7, 9, 10])
def test_collinear_points_anywhere_give_an_rr_rr_straight_line(n):
    rng = np.random.default_rng(n)
    a = complex(*rng.uniform(-5, 5, 2))
    b = a + rng.uniform(1, 6) * np.exp(1j * rng.uniform(0, 2 * np.pi))
    z = a + (b - a) * np.linspace(0, 1, n)
    p = Problem.from_dict({"positions": [{"x": w.real, "y": w.imag} for w in z], "dyad_types": ["RR"]})
    rel = check_on_segment(synthesize(p, refine=True, rank_by="error"), p.z)
    print(f"{n} collinear points: mean distance {rel:.1e} of the segment")


def random_segment(rng, n, uniform=True, backwards=False):
    """n points on a random segment anywhere (any direction, 0.1-60 long), evenly or unevenly spaced."""
    a = complex(*rng.uniform(-50, 50, 2))
    b = a + rng.uniform(0.1, 60) * np.exp(1j * rng.uniform(0, 2 * np.pi))
    t = np.linspace(0, 1, n) if uniform else np.sort(np.r_[0, rng.uniform(0.03, 0.97, n - 2), 1])
    z = a + (b - a) * t
    return z[::-1] if backwards else z


@pytest.mark.parametrize("seed", range(8))
def test_six_collinear_points_give_an_rr_rr_straight_line(seed):
    """The issue's case: six points on a segment anywhere, either way along it, even or uneven steps."""
    rng = np.random.default_rng(100 + seed)
    z = random_segment(rng, 6, uniform=seed % 2 == 0, backwards=seed % 4 >= 2)
    p = Problem.from_dict({"positions": [{"x": w.real, "y": w.imag} for w in z], "dyad_types": ["RR"]})
    algebra = synthesize(p)
    assert not algebra.linkages  # the algebra alone finds none, and says what does
    assert any("collinear" in n and "refine=True" in n for n in algebra.notes)
    result = synthesize(p, refine=True, rank_by="error")
    assert not any(n.startswith("no linkage") for n in result.notes)
    rel = check_on_segment(result, p.z)
    assert extent(result.best.fourbar) <= 3 * abs(z[-1] - z[0])  # compact, like Hoekens' own (1.25 lengths)
    assert rel < 1e-9  # six points on the sextic coupler curve: met exactly
    # the report and JSON know its dyads and orientation set
    data = result.to_dict()
    assert max(data["linkages"][0]["dyads"]) < len(data["dyads"])
    assert data["linkages"][0]["sense"] in ("ccw", "cw")


@pytest.mark.parametrize("n", [7, 8, 10])
def test_uneven_and_backwards_collinear_points_give_a_straight_line(n):
    rng = np.random.default_rng(200 + n)
    z = random_segment(rng, n, uniform=False, backwards=n % 2 == 0)
    p = Problem.from_dict({"positions": [{"x": w.real, "y": w.imag} for w in z], "dyad_types": ["RR"]})
    check_on_segment(synthesize(p, refine=True, rank_by="error"), p.z)


def test_hoekens_placed_on_a_segment_meets_it_in_order():
    """Independent of the refinement: every placement's coupler points at its crank angles lie on the segment
    (within the stroke's 2.5e-3) as far along it as the points, and the linkage is Hoekens' to scale."""
    fb0, _ = hoekens_linkage()
    L0 = fb0.link_lengths()
    rng = np.random.default_rng(7)
    for trial in range(6):
        z = random_segment(rng, 6 + trial, uniform=trial % 2 == 0, backwards=trial >= 3)
        L = abs(z[-1] - z[0])
        placements = placed_on_segment(z)
        assert len(placements) == 4
        sides = set()
        for fb, phi, sign in placements:
            point, _ = fb.coupler_pose(phi, sign)
            assert np.abs(point - z).max() <= 2.5e-3 * L
            assert np.all(np.diff(np.abs(point - z[0])) > 0)
            ratio = {k: v / L0[k] for k, v in fb.link_lengths().items()}
            assert max(ratio.values()) - min(ratio.values()) < 1e-9 * max(ratio.values())  # similar to Hoekens'
            u = (z[-1] - z[0]) / L
            sides.add(bool(((fb.input.fixed_pivot - z[0]) * np.conj(u)).imag > 0))
        assert sides == {True, False}  # pivots on either side of the line


def test_straight_segment_tells_lines_from_curves():
    rng = np.random.default_rng(3)
    z = random_segment(rng, 8)
    L = abs(z[-1] - z[0])
    normal = 1j * (z[-1] - z[0]) / L
    assert straight_segment(z) and straight_segment(z[::-1])
    assert straight_segment(z + normal * L * 0.004 * rng.uniform(-1, 1, 8))  # hand-drawn: within 1 %
    bent = z + normal * L * 0.1 * np.sin(np.pi * np.linspace(0, 1, 8))
    assert not straight_segment(bent)
    assert not straight_segment(z[[0, 2, 1, 3, 4, 5, 6, 7]])  # back and forth along the line
