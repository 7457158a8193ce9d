"""Checks that a linkage carries the MIC it says it carries, against the geometry of the four-bar itself."""

import numpy as np

from linkage_lab.mechanisms import random_problems
from linkage_lab.problem import Coupler, Crank, MixedConstraints


def wrap(a):
    """An angle wrapped to (-π, π]."""
    return float(np.angle(np.exp(1j * a)))


def position_1_direction(fourbar, circuit, position):
    """The input link's direction at the configuration of ``circuit`` nearest to ``position`` (a source mechanism
    meets its own positions exactly: its crank angle there)."""
    c = fourbar.circuits()[circuit]
    phi, _ = c.parameters(c.nearest(np.array([position])))
    return float(phi[0])


def check_crank(link, problem, length, direction, tol):
    """A linkage whose input was built to carry the crank MIC (``length``, ``direction`` at position 1).

    If it says it carries it: its input link has the length, its configuration at position 1 has the input's
    moving pivot at A0 + length exp(j direction), and the four-bar assembled (FourBar.coupler_pose) at input
    angle ``direction`` on the assembly sign of its circuit there puts the coupler where the linkage says it is
    at position 1, with the path and angle errors of position 1 measured there. If it does not say so, its
    circuit does not reach the direction: a rocking circuit whose arc leaves it out. Returns whether it carries
    it.
    """
    fb, z1 = link.fourbar, problem.z[0]
    scale = np.sqrt(np.mean(np.abs(problem.z - problem.z.mean()) ** 2))
    circuit = fb.circuits()[link.circuit]
    if "crank" not in link.mic:
        assert circuit.arc is not None
        a, b = circuit.arc
        assert (direction - a) % (2 * np.pi) > b - a
        return False
    assert abs(fb.input.length - length) <= tol * length
    pin = link.configuration["moving"][0]
    assert abs(pin - fb.input.fixed_pivot - length * np.exp(1j * direction)) <= tol * length
    phi, sign = circuit.parameters(link.errors.parameters[:1])
    assert abs(wrap(phi[0] - direction)) <= tol
    point, zeta = fb.coupler_pose(direction, sign[0])
    # two evaluations of one configuration agree to rounding of the linkage's own size (far pivots: 1e-8 seen)
    conf = link.configuration
    reach = scale + max(abs(q - z1) for q in (*conf["fixed"], *conf["moving"]) if q is not None)
    assert abs(point - conf["point"]) <= tol * reach
    assert abs(link.errors.path_errors[0] - abs(point - z1)) <= tol * reach
    if problem.positions[0].is_pose:
        assert abs(abs(link.errors.angle_errors[0]) - abs(wrap(problem.angles[0] - zeta))) <= tol * reach / scale
    return True


def check_fixed_pivot(link, pivot, tol):
    """A linkage that says it carries the fixed-pivot MIC has its input's fixed pivot there (``tol`` relative)."""
    assert "fixed_pivot" in link.mic
    assert abs(link.fourbar.input.fixed_pivot - pivot) <= tol * max(1.0, abs(pivot))


def check_coupler(link, coupler, tol):
    """A linkage that says it carries the coupler MIC: its coupler point is r from the input's moving pivot, in the
    direction δ - α of the moving frame as Eq. 13 reads it (the moving pivot at -1/z1 = -r exp(-j(δ - α)))."""
    assert "coupler" in link.mic
    a = link.fourbar.input.moving_pivot  # the input moving pivot, moving frame, from the coupler point
    assert abs(abs(a) - coupler.r) <= tol * coupler.r
    assert abs(wrap(np.angle(-1 / a) - (coupler.delta - coupler.alpha))) <= tol


SPAN = (0.4, 0.95)


def problems(m, n, count, seed, first_pose):
    """(source, problem, its crank direction at position 1): poses at positions 1.. m, or 2.. m + 1."""
    poses = list(range(m)) if first_pose else list(range(1, m + 1))
    for fb, p in random_problems(m, n, count, np.random.default_rng(seed), span=SPAN, pose_indices=poses):
        assert p.positions[0].is_pose == first_pose
        yield fb, p, position_1_direction(fb, 0, p.positions[0].z)


def source_mic(fb, direction, kinds, rng):
    """The MIC ``kinds`` of the source mechanism ``fb``."""
    A0, a = fb.input.fixed_pivot, fb.input.moving_pivot
    split, alpha = rng.uniform(-np.pi, np.pi, 2)
    return MixedConstraints(
        fixed_pivot=(A0.real, A0.imag) if "fixed_pivot" in kinds else None,
        crank=Crank(fb.input.length, split, direction - split) if "crank" in kinds else None,
        coupler=Coupler(abs(a), alpha, alpha + float(np.angle(-1 / a))) if "coupler" in kinds else None)


def check_claims(result, fb, direction, mic):
    """Every linkage's claims checked; returns how many carry the crank MIC and whether the best does."""
    carried = 0
    for link in result.linkages:
        tol = 1e-6 if link.refined else 1e-9
        assert set(link.mic) <= {k for k in ("fixed_pivot", "crank", "coupler") if getattr(mic, k) is not None}
        if mic.fixed_pivot is not None:
            check_fixed_pivot(link, complex(*mic.fixed_pivot), tol)
        if mic.coupler is not None:
            check_coupler(link, mic.coupler, tol)
        if mic.crank is not None:
            carried += check_crank(link, result.problem, mic.crank.length, direction, tol)
    return carried, bool(result.linkages) and (mic.crank is None or "crank" in result.best.mic)
