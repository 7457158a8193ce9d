"""Known four-bars to synthesize from: the paper's Example 1 mechanism and random ones.

A synthesis method is tested best against a mechanism whose answer is known:
sample positions exactly along its motion, synthesize, compare. These helpers
build such mechanisms and problems.
"""

from __future__ import annotations

import numpy as np

from .dyads import Dyad
from .fourbar import FourBar
from .problem import Position, Problem

__all__ = ["fourbar_from_points", "example1_mechanism", "example1_circuit", "random_grashof_fourbar",
           "sample_problem", "random_problems"]


def fourbar_from_points(input_fixed, input_moving, output_fixed, output_moving, coupler_point,
                        coupler_angle: float = 0.0) -> FourBar:
    """A four-bar given by its pivots and coupler point in one configuration (fixed frame).

    Parameters
    ----------
    input_fixed, input_moving, output_fixed, output_moving : (float, float)
        The input dyad's fixed and moving pivot, then the output dyad's.
    coupler_point : (float, float)
        The coupler point P in that configuration: the origin of the moving frame.
    coupler_angle : float
        The moving frame's angle there, radians.

    Returns
    -------
    FourBar
        RR-RR, its moving pivots stored in the moving frame.

    Examples
    --------
    Table 2's configuration of Example 1's mechanism: link lengths, and the
    moving pivots seen from the coupler point (1, -1):

    >>> fb = fourbar_from_points((-3, 0), (-2, 1), (2, 1), (-1, 4), (1, -1))
    >>> {k: round(float(v), 4) for k, v in fb.link_lengths().items()}
    {'ground': 5.099, 'input': 1.4142, 'coupler': 3.1623, 'output': 4.2426}
    >>> complex(fb.input.moving_pivot), complex(fb.output.moving_pivot)
    ((-3+2j), (-2+5j))
    """
    P, rot = complex(*coupler_point), np.exp(-1j * coupler_angle)
    f1, m1, f2, m2 = (complex(*p) for p in (input_fixed, input_moving, output_fixed, output_moving))
    return FourBar(Dyad("RR", None, f1, (m1 - P) * rot, abs(m1 - f1)),
                   Dyad("RR", None, f2, (m2 - P) * rot, abs(m2 - f2)))


def example1_mechanism() -> FourBar:
    """The paper's Example 1 source mechanism (Table 2), coupler angle 0 at its coupler point.

    Returns
    -------
    FourBar
        Fixed pivots (-3, 0) and (2, 1), moving pivots (-2, 1) and (-1, 4) with the
        coupler point at (1, -1).

    Examples
    --------
    >>> fb = example1_mechanism()
    >>> fb.grashof(), fb.input.fixed_pivot, round(fb.input.length, 4)
    ('crank-rocker', (-3+0j), 1.4142)
    """
    return fourbar_from_points((-3.0, 0.0), (-2.0, 1.0), (2.0, 1.0), (-1.0, 4.0), (1.0, -1.0), 0.0)


def example1_circuit():
    """The circuit of Example 1's mechanism drawn in Table 2, on which Table 3's positions lie.

    The mechanism has two circuits (assembly signs). Table 2 gives it with the
    crank at 45 degrees and the coupler point at (1, -1), coupler angle 0; the
    circuit through that configuration is the one the paper samples (the other
    circuit passes 2-7 units from Table 3's points).

    Returns
    -------
    Circuit
        One of ``example1_mechanism().circuits()``.

    Examples
    --------
    >>> c = example1_circuit()
    >>> point, zeta = c.linkage.coupler_pose(np.array([np.pi / 4]), c.sign)
    >>> complex(np.round(point[0], 12)), round(float(zeta[0]), 12), c.sign
    ((1-1j), 0.0, -1)
    """
    fb = example1_mechanism()
    crank = fb.input.fixed_pivot  # Table 2: input pivots (-3, 0) and (-2, 1), crank angle pi/4
    phi = np.array([np.angle(complex(-2.0, 1.0) - crank)])
    return min(fb.circuits(), key=lambda c: abs(fb.coupler_pose(phi, c.sign)[0][0] - (1 - 1j)))


def random_grashof_fourbar(rng: np.random.Generator, max_tries: int = 1000) -> FourBar:
    """A random crank-rocker of size about 1-3 with a random coupler point and frame.

    Parameters
    ----------
    rng : numpy.random.Generator
    max_tries : int
        Draws of four lengths before giving up (about one in three is a crank-rocker).

    Returns
    -------
    FourBar
        A crank-rocker with two circuits: the input (the shortest link) turns fully.

    Examples
    --------
    >>> fb = random_grashof_fourbar(np.random.default_rng(0))
    >>> lengths = fb.link_lengths()
    >>> fb.grashof(), min(lengths, key=lengths.get), fb.input_turns_fully()
    ('crank-rocker', 'input', True)
    """
    for _ in range(max_tries):
        ground, crank, coupler, rocker = rng.uniform(0.3, 1.0), *rng.uniform(1.0, 3.0, 3)
        crank = rng.uniform(0.3, 0.9) * min(ground, coupler, rocker) if rng.random() < 0.5 else crank
        lengths = np.array([ground, crank, coupler, rocker])
        if lengths.argmin() != 1:
            ground, crank = max(ground, crank), min(ground, crank)
            lengths = np.array([ground, crank, coupler, rocker])
        if lengths.argmin() != 1 or lengths.min() + lengths.max() >= lengths.sum() - lengths.min() - lengths.max():
            continue
        A0 = complex(*rng.uniform(-1, 1, 2))
        B0 = A0 + ground * np.exp(1j * rng.uniform(0, 2 * np.pi))
        a_m = complex(*rng.uniform(-2, 2, 2))
        b_m = a_m + coupler * np.exp(1j * rng.uniform(0, 2 * np.pi))
        fb = FourBar(Dyad("RR", None, A0, a_m, crank), Dyad("RR", None, B0, b_m, rocker))
        if fb.grashof() == "crank-rocker" and len(fb.circuits()) == 2:
            return fb
    raise RuntimeError("no Grashof four-bar found")  # pragma: no cover


def sample_problem(fourbar: FourBar, m: int, n: int, rng: np.random.Generator, sense: int = 1,
                   span: float = 0.8, circuit: int = 0, pose_indices=None, name: str = "") -> Problem:
    """m poses and n path points taken exactly from a four-bar's motion.

    The crank turns over ``span`` of a full turn from a random start, in the
    ``sense`` ±1; m + n crank angles are drawn (sorted along the motion) and m
    of them, at random unless ``pose_indices`` says which, carry their
    coupler angle.

    Parameters
    ----------
    fourbar : FourBar
    m, n : int
        Number of poses and of path points.
    rng : numpy.random.Generator
    sense : int
        +1: the crank turns counter-clockwise along the positions; -1 clockwise.
    span : float
        The part of a full turn between the first and the last position.
    circuit : int
        Index in ``fourbar.circuits()``.
    pose_indices : iterable of int, optional
        Which positions (in motion order) are poses.
    name : str
        The problem's name.

    Returns
    -------
    Problem

    Examples
    --------
    Every position lies on the four-bar's coupler curve (sampled densely here):

    >>> rng = np.random.default_rng(1)
    >>> fb = random_grashof_fourbar(rng)
    >>> p = sample_problem(fb, 2, 4, rng)
    >>> p.m, p.n
    (2, 4)
    >>> _, curve, _ = fb.circuits()[0].sample(20000)
    >>> bool(max(np.abs(curve - q.z).min() for q in p.positions) < 1e-4)
    True
    """
    count = m + n
    if count == 0:
        return Problem((), name)
    start = rng.uniform(0, 2 * np.pi)
    fractions = np.sort(rng.uniform(0, 1, count))
    fractions = (fractions - fractions[0]) / max(fractions[-1] - fractions[0], 1e-12)
    phi = start + sense * 2 * np.pi * span * fractions
    c = fourbar.circuits()[circuit]
    point, zeta = fourbar.coupler_pose(phi, c.sign)
    poses = set(rng.choice(count, size=m, replace=False).tolist()) if pose_indices is None else set(pose_indices)
    positions = tuple(Position(float(p.real), float(p.imag), float(zeta[i]) if i in poses else None)
                      for i, p in enumerate(point))
    return Problem(positions, name)


def random_problems(m: int, n: int, count: int, rng: np.random.Generator, *, alternate_sense: bool = True,
                    pose_indices=None, noise: float = 0.0, fixed_pivot_mic: bool = False, span=None):
    """Seeded exact problems from random Grashof four-bars: yields ``(fourbar, problem)``.

    The harness of the tests, benchmarks and figures: each problem samples a new
    :func:`random_grashof_fourbar` with :func:`sample_problem`; the crank turns
    forward and backward in turn (``alternate_sense``). ``noise`` adds Gaussian
    noise of that standard deviation to every coordinate; ``fixed_pivot_mic``
    gives the true input fixed pivot as the fixed-pivot MIC. ``span`` is the
    part of a turn the crank travels over the positions: 0.8 by default, or
    (low, high) for a span drawn uniformly from that range for each problem.

    Parameters
    ----------
    m, n : int
        Poses and path points of each problem.
    count : int
        How many problems.
    rng : numpy.random.Generator
    alternate_sense : bool
        Every second problem's crank turns clockwise.
    pose_indices : iterable of int, optional
        Which positions are poses (random by default).
    noise : float
        Standard deviation of the noise on every coordinate.
    fixed_pivot_mic : bool
        Give the true input fixed pivot as the fixed-pivot MIC.
    span : float or (float, float), optional
        The crank's travel over the positions, a fraction of a turn.

    Yields
    ------
    fourbar : FourBar
        The source four-bar.
    problem : Problem
        Positions sampled from it.

    Examples
    --------
    >>> pairs = list(random_problems(2, 4, 3, np.random.default_rng(0), fixed_pivot_mic=True))
    >>> [(p.m, p.n, p.mixed_constraints.count) for _, p in pairs]
    [(2, 4, 1), (2, 4, 1), (2, 4, 1)]
    """
    from dataclasses import replace

    from .problem import MixedConstraints

    for i in range(count):
        fb = random_grashof_fourbar(rng)
        sense = -1 if alternate_sense and i % 2 else 1
        turn = 0.8 if span is None else (span if np.ndim(span) == 0 else rng.uniform(*span))
        p = sample_problem(fb, m, n, rng, sense=sense, span=turn, pose_indices=pose_indices)
        if noise:
            p = replace(p, positions=tuple(replace(q, x=q.x + rng.normal(0, noise), y=q.y + rng.normal(0, noise))
                                           for q in p.positions))
        if fixed_pivot_mic:
            A0 = fb.input.fixed_pivot
            p = replace(p, mixed_constraints=MixedConstraints(fixed_pivot=(A0.real, A0.imag)))
        yield fb, p
