"""Defects and transmission angle, checked against simulated mechanisms and classical formulas."""

import json

import numpy as np
import pytest

from linkage_lab import load_problem
from linkage_lab.defects import linkage_defects, linkage_defects_many, loop_order, transmission_angles
from linkage_lab.dyads import Dyad
from linkage_lab.fourbar import CircuitBatch, FourBar
from linkage_lab.mechanisms import example1_mechanism, fourbar_from_points
from linkage_lab.metrics import circuit_errors
from linkage_lab.synthesis import synthesize


def defects_of(fb, z, angles, circuit=0):
    errs = [circuit_errors(c, z, angles) for c in fb.circuits()]
    return linkage_defects(fb, circuit, errs, 1.0)


def crank_positions(fb, phi, sign=1, poses=(0, 2)):
    point, zeta = fb.coupler_pose(np.asarray(phi, dtype=float), sign)
    angles = np.full(len(point), np.nan)
    angles[list(poses)] = zeta[list(poses)]
    return point, angles


def test_positions_in_order_on_one_circuit_are_defect_free():
    fb = example1_mechanism()  # a crank-rocker: the crank turns fully on both circuits
    for sign, circuit in ((1, 0), (-1, 1)):
        assert fb.circuits()[circuit].sign == sign
        point, angles = crank_positions(fb, [0.3, 1.0, 1.9, 2.5, 3.4], sign)
        d = defects_of(fb, point, angles, circuit)
        assert d.defect_free and d.position_circuits == (circuit,) * 5
        assert d.travel == pytest.approx((3.4 - 0.3) / (2 * np.pi), abs=1e-6)
        # the crank turns backwards through the same positions: still in order, the other way
        back = defects_of(fb, point[::-1], angles[::-1], circuit)
        assert back.in_order and back.direction == -d.direction


def test_shuffled_positions_have_an_order_defect():
    fb = example1_mechanism()
    point, angles = crank_positions(fb, [0.3, 1.9, 1.0, 2.5, 3.4])
    d = defects_of(fb, point, angles)
    assert not d.in_order and d.direction == 0 and d.one_circuit and not d.defect_free


def test_positions_on_both_circuits_are_a_circuit_defect():
    fb = example1_mechanism()
    p1, _ = fb.coupler_pose(np.array([0.3, 1.0, 1.9]), 1)
    p2, _ = fb.coupler_pose(np.array([2.5, 3.4]), -1)
    z = np.concatenate([p1, p2])
    d = defects_of(fb, z, np.full(5, np.nan), 0)
    assert not d.one_circuit and d.position_circuits == (0, 0, 0, 1, 1)


def test_rocking_input_through_its_dead_centre_is_a_branch_defect():
    # a triple-rocker: the input swings over an arc, turning back at its ends (one circuit)
    fb = fourbar_from_points((0, 0), (0, 1.2), (1, 0), (1.0, 1.4), (0.5, 2.0))
    (circuit,) = fb.circuits()
    assert fb.grashof() == "triple-rocker" and circuit.arc is not None
    # up the arc on one branch, back on the other: passes the end of the arc (s = 1/2)
    s = np.array([0.1, 0.3, 0.45, 0.6, 0.8])
    point, zeta = circuit.at(s)
    d = defects_of(fb, point, np.where(np.arange(5) % 2 == 0, zeta, np.nan))
    assert d.in_order and d.one_circuit and d.branch_defect and not d.defect_free
    # the same branch only: no dead centre between positions
    point, zeta = circuit.at(np.array([0.1, 0.2, 0.3, 0.4]))
    assert not defects_of(fb, point, np.full(4, np.nan)).branch_defect


def test_transmission_angle_range_matches_the_classical_formula():
    fb = example1_mechanism()
    L = fb.link_lengths()
    a, b, c, d = L["input"], L["coupler"], L["output"], L["ground"]
    # over a full turn of the crank, cos μ = (b² + c² - a² - d² + 2 a d cos θ) / (2 b c) has its
    # extremes at θ = 0 and π (crank along the ground line)
    mu_extremes = sorted(np.arccos((b * b + c * c - (d - a * k) ** 2) / (2 * b * c)) for k in (1, -1))
    for circuit in fb.circuits():
        mu = transmission_angles(fb, circuit, np.linspace(0, 1, 20000, endpoint=False))
        assert mu.min() == pytest.approx(mu_extremes[0], abs=1e-6)
        assert mu.max() == pytest.approx(mu_extremes[1], abs=1e-6)
    # and the range reported over the motion from the first position to the last lies inside it
    point, angles = crank_positions(fb, np.linspace(0.1, 5.9, 12))
    lo, hi = defects_of(fb, point, angles).transmission_angle
    assert mu_extremes[0] - 1e-9 <= lo < hi <= mu_extremes[1] + 1e-9


def test_loop_order_counts_one_turn_at_most():
    assert loop_order([0.0, 0.4, 0.8, 0.1])[0] is False  # a second lap
    assert loop_order([0.2, 0.2, 0.5]) == (True, 1, 0.3)  # a repeated position is no step back


@pytest.mark.parametrize("example", ["example1", "example2", "example3", "example4"])
def test_defect_free_linkages_rank_first_and_are_reported(examples_dir, example):
    result = synthesize(load_problem(examples_dir / f"{example}.json"))
    free = [l.defects.defect_free for l in result.linkages]
    assert free[0] and free == sorted(free, reverse=True)
    data = result.to_dict()
    for item, l in zip(data["linkages"], result.linkages):
        d = item["defects"]
        assert d["circuit"] == item["circuit"] and d["defect_free"] == l.defects.defect_free
        assert d["defect_free"] == (d["one_circuit"] and d["in_order"] and not d["branch_defect"])
        assert len(d["position_circuits"]) == len(result.problem.positions)
    json.dumps(data)


def test_a_linkage_whose_input_passes_a_dead_centre_may_be_driven_by_its_output(examples_dir):
    """Example 4's exact triple-rocker: its input turns back between positions 2 and 3, its output does not."""
    from linkage_lab.fourbar import FourBar

    p = load_problem(examples_dir / "example4.json")
    link = min(synthesize(p).linkages, key=lambda l: l.score)
    assert link.mean_path_error < 1e-9
    d = link.defects
    phi, _ = link.fourbar.circuits()[link.circuit].parameters(link.errors.parameters)
    assert d.driver == "output" and not d.branch_defect and d.defect_free
    assert not np.all(np.diff(np.unwrap(phi)) > 0) and not np.all(np.diff(np.unwrap(phi)) < 0)
    # the same linkage built with the output as its input: no dead centre between the positions
    swapped = FourBar(link.fourbar.output, link.fourbar.input)
    errs = [circuit_errors(c, p.z, p.angles) for c in swapped.circuits()]
    k = int(np.argmin([e.mean_path_error for e in errs]))
    assert errs[k].mean_path_error < 1e-9
    again = linkage_defects(swapped, k, errs, 1.0)
    assert again.driver == "input" and again.defect_free
    assert again.transmission_angle == pytest.approx(d.transmission_angle, abs=1e-3)  # sampled motion


def inverted_slider_crank():
    """An RR crank with an RP output: the coupler's line through a fixed point."""
    return FourBar(Dyad("RR", None, 0j, 0.5 - 0.2j, 1.0), Dyad("RP", None, fixed_pivot=2.5 + 0.3j, line=(0.6, 0.8, -0.4)))


def test_stacked_moving_pivots_are_those_of_fourbar_pivots_to_the_last_bit():
    rr = example1_mechanism()
    B = rr.pivots(np.array([0.0]), 1)["moving"][1][0]  # a slider through the rocker's pin
    pr = FourBar(rr.input, Dyad("PR", None, moving_pivot=rr.output.moving_pivot, line=(0.6, 0.8, -0.6 * B.real - 0.8 * B.imag)))
    rocker = fourbar_from_points((0, 0), (0, 1.2), (1, 0), (1.0, 1.4), (0.5, 2.0))
    fourbars = [rr, pr, inverted_slider_crank(), rocker]
    circuits = [c for fb in fourbars for c in fb.circuits()]
    assert {c.linkage.output.type for c in circuits} == {"RR", "PR", "RP"} and any(c.arc for c in circuits)
    s = np.random.default_rng(3).uniform(-0.5, 1.5, (len(circuits), 40))
    A, B = CircuitBatch(circuits).moving_pivots(s)
    for i, c in enumerate(circuits):
        a, b = c.linkage.pivots(*c.parameters(s[i]))["moving"]
        assert np.array_equal(A[i], a)
        assert np.isnan(B[i]).all() if b is None else np.array_equal(B[i], b)


def test_stacked_defects_equal_one_linkage_at_a_time(examples_dir):
    """One stack over linkages of several problems (different numbers of positions, output types)."""
    items = []
    problems = [load_problem(examples_dir / f"example{k}.json") for k in (1, 4)]
    fb = inverted_slider_crank()
    point, zeta = fb.circuits()[0].at(np.array([0.1, 0.25, 0.4, 0.6, 0.9]))
    for fourbars, z, angles in [([l.fourbar for l in synthesize(p).linkages], p.z, p.angles) for p in problems] + [
            ([fb], point, zeta)]:
        for f in {id(f): f for f in fourbars}.values():
            errs = [circuit_errors(c, z, angles) for c in f.circuits()]
            items += [(f, k, errs) for k in range(len(errs))]
    assert len({len(e[0].parameters) for _, _, e in items}) == 3
    stacked = linkage_defects_many(items, 1.0)
    assert stacked == [linkage_defects(f, k, errs, 1.0) for f, k, errs in items]
    rp = [d for (f, _, _), d in zip(items, stacked) if f is fb]
    assert rp and all(d.transmission_angle is None and d.defect_free for d in rp[:1])


def test_transmission_angle_ranges_are_those_from_the_pivots():
    """The stacked defects take μ's range by the law of cosines from the input angle alone, and from
    the pivots (as transmission_angles does) only near 0 or π or past a dead centre: the same ranges."""
    from linkage_lab.defects import _motion, _loop_orders

    rng = np.random.default_rng(11)
    fourbars = [example1_mechanism(), fourbar_from_points((0, 0), (0, 1.2), (1, 0), (1.0, 1.4), (0.5, 2.0))]
    rr = fourbars[0]
    B = rr.pivots(np.array([0.0]), 1)["moving"][1][0]
    fourbars.append(FourBar(rr.input, Dyad("PR", None, moving_pivot=rr.output.moving_pivot,
                                           line=(0.6, 0.8, -0.6 * B.real - 0.8 * B.imag))))
    items = []
    for fb in fourbars:
        for k, c in enumerate(fb.circuits()):
            for _ in range(4):
                point, zeta = c.at(np.sort(rng.uniform(0, 1, 6)))
                errs = [circuit_errors(q, point, zeta) for q in fb.circuits()]
                items.append((fb, k, errs))
    for (fb, k, errs), d in zip(items, linkage_defects_many(items, 1.0)):
        s = errs[k].parameters[None, :]
        in_order, direction, _ = _loop_orders(s)
        steps = _motion(s, in_order, direction).reshape(-1)
        mu = transmission_angles(fb, fb.circuits()[k], steps, d.driver or "input")
        assert d.transmission_angle == pytest.approx((mu.min(), mu.max()), abs=1e-10)


def test_unwrap_is_numpys_to_the_last_bit():
    from linkage_lab.defects import _unwrap

    rng = np.random.default_rng(0)
    for k in range(50):
        p = np.angle(np.exp(1j * np.cumsum(rng.normal(0, [0.1, 1, 3, 5][k % 4], (6, 40)), axis=1)))
        p[1, 3] = np.nan if k % 7 == 0 else p[1, 3]
        p[2, 4] = p[2, 3] + np.pi if k % 5 == 0 else p[2, 4]
        assert np.array_equal(np.diff(_unwrap(p), axis=1), np.diff(np.unwrap(p, axis=1), axis=1), equal_nan=True)


def test_near_pairs_met_the_other_way_round_are_no_order_defect():
    """Independent truth: a mechanism's own coupler points, in order, with one pair swapped. A pair closer
    than ORDER_SPACING of the median step met backwards is in order (and named in reversed_pairs); a pair a
    whole step apart swapped is an order defect; so is a near pair met across most of the loop."""
    from linkage_lab.defects import ORDER_SPACING

    fb = example1_mechanism()
    c = fb.circuits()[0]
    for sense in (1, -1):
        s = 0.1 + sense * np.linspace(0, 0.7, 15)
        for near, expected in ((0.2 * ORDER_SPACING, True), (0.9 * ORDER_SPACING, None), (1.5, False)):
            t = s.copy()
            t[8] = t[7] - sense * near * 0.05  # 0.05: the step between samples; met backwards by `near` steps
            point, zeta = c.at(t % 1)
            errs = [circuit_errors(k, point, zeta) for k in fb.circuits()]
            d = linkage_defects(fb, 0, errs, 1.0)
            gap = np.abs(np.diff(point))
            close = gap[7] < ORDER_SPACING * np.median(gap)
            assert d.in_order == close, (sense, near)  # the truth: closer than the tolerance, in space
            assert expected is None or close == expected
            if d.in_order:
                assert d.reversed_pairs == (7,) and d.defect_free
                assert d.direction == sense
    # strict order without the tolerance (loop_order alone) still calls the swapped pair out of order
    assert not loop_order([0.1, 0.2, 0.19, 0.3])[0]
    assert loop_order([0.1, 0.2, 0.19, 0.3], near=[False, True, False])[0]
