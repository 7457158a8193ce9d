"""Shared checks of the robustness and property tests."""

import numpy as np

MOVES = [(1.0, 0.0, 100 + 50j), (1.0, 0.7, 0j), (1e3, 0.0, 0j), (1e-3, 2.0, -3 + 7j), (1e4, -1.0, 1e5 - 2e5j)]


def assert_same_linkages(r0, r1, scale, rotation, shift, tol=1e-6, geometry_tol=None, top=None):
    """r1 is r0 moved by the similarity: same ranking, geometry and errors (scaled).

    ``geometry_tol`` (default ``tol``) bounds pivot differences relative to the problem's
    size plus the pivot's distance from it: pure path synthesis ends in flat least-squares
    minima, whose far pivots rounding moves by 1e-5 of their distance while every error
    still agrees to 1e-7.
    """
    geometry_tol = tol if geometry_tol is None else geometry_tol
    # ``top``: compare only the best ``top`` linkages (pure path synthesis: an ill-determined far
    # pivot may give a linkage that assembles over less than one step of the circuit grid, or not)
    turn = scale * np.exp(1j * rotation)
    z = r0.problem.z
    size = np.sqrt(np.mean(np.abs(z - z.mean()) ** 2))
    if top is None:
        assert len(r1.linkages) == len(r0.linkages)
    assert len(r1.dyads) == len(r0.dyads)
    for d0, d1 in zip(r0.dyads, r1.dyads):
        assert d0.type == d1.type
        if d0.type == "RR":
            reach = size + abs(d0.fixed_pivot - z.mean()) + abs(d0.moving_pivot) + d0.length
            assert abs(turn * d0.fixed_pivot + shift - d1.fixed_pivot) <= geometry_tol * scale * reach
            assert abs(scale * d0.moving_pivot - d1.moving_pivot) <= geometry_tol * scale * reach
            assert abs(scale * d0.length - d1.length) <= geometry_tol * scale * reach
    worst = 0.0
    for a, b in list(zip(r0.linkages, r1.linkages))[:top]:
        assert a.dyads == b.dyads and a.grashof == b.grashof
        floor = 1e-9 * size  # exact syntheses: errors of 1e-15 are rounding, compared absolutely
        assert abs(b.mean_path_error - scale * a.mean_path_error) <= scale * (tol * a.mean_path_error + floor)
        worst = max(worst, abs(b.mean_path_error - scale * a.mean_path_error) / (scale * max(a.mean_path_error, floor)))
        if a.max_angle_error is not None:
            assert abs(b.max_angle_error - a.max_angle_error) <= tol * a.max_angle_error + 1e-9
        for key in ("fixed", "moving"):
            for p0, p1 in zip(a.configuration[key], b.configuration[key]):
                if p0 is not None:
                    assert abs(turn * p0 + shift - p1) <= geometry_tol * scale * (size + abs(p0 - z.mean()))
    return worst
