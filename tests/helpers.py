"""Shared checks of the robustness and property tests."""

import numpy as np

MOVES = [(1.0, 0.0, 100 + 50j), (1.0, 0.7, 0j), (1e3, 0.0, 0j), (1e-3, 2.0, -3 + 7j), (1e4, -1.0, 1e5 - 2e5j)]


def assert_same_linkages(r0, r1, scale, rotation, shift, tol=1e-6):
    """r1 is r0 moved by the similarity: same ranking, geometry and errors (scaled)."""
    turn = scale * np.exp(1j * rotation)
    z = r0.problem.z
    size = np.sqrt(np.mean(np.abs(z - z.mean()) ** 2))
    assert len(r1.linkages) == len(r0.linkages)
    assert len(r1.dyads) == len(r0.dyads)
    for d0, d1 in zip(r0.dyads, r1.dyads):
        assert d0.type == d1.type
        if d0.type == "RR":
            assert abs(turn * d0.fixed_pivot + shift - d1.fixed_pivot) <= tol * scale * size
            assert abs(scale * d0.moving_pivot - d1.moving_pivot) <= tol * scale * size
            assert abs(scale * d0.length - d1.length) <= tol * scale * max(size, d0.length)
    worst = 0.0
    for a, b in zip(r0.linkages, r1.linkages):
        assert a.dyads == b.dyads and a.grashof == b.grashof
        floor = 1e-9 * size  # exact syntheses: errors of 1e-15 are rounding, compared absolutely
        assert abs(b.mean_path_error - scale * a.mean_path_error) <= scale * (tol * a.mean_path_error + floor)
        worst = max(worst, abs(b.mean_path_error - scale * a.mean_path_error) / (scale * max(a.mean_path_error, floor)))
        if a.max_angle_error is not None:
            assert abs(b.max_angle_error - a.max_angle_error) <= tol * a.max_angle_error + 1e-9
        for key in ("fixed", "moving"):
            for p0, p1 in zip(a.configuration[key], b.configuration[key]):
                if p0 is not None:
                    assert abs(turn * p0 + shift - p1) <= tol * scale * size
    return worst
