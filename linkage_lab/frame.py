"""The computation's coordinates: the similarity that centres a problem's positions and scales them to unit RMS radius.

The synthesis runs in these coordinates, so that its answer does not depend on
where the problem sits, how it is turned or how large it is; :class:`Frame`
moves problems in and points and dyads back out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .dyads import Dyad, q_pr_values, q_rp_values, q_rr_values
from .problem import MixedConstraints, Position, Problem

__all__ = ["Frame"]


@dataclass(frozen=True)
class Frame:
    """The similarity x -> (x - center) / scale into the computation's coordinates.

    The synthesis runs on positions centred on their mean and scaled to unit RMS
    radius, so that its answer does not depend on where the problem sits.

    Attributes
    ----------
    center : complex
        The positions' mean.
    scale : float
        Their RMS radius about it (1 for positions all at one point).

    Examples
    --------
    >>> f = Frame.of(np.array([1 + 1j, 3 + 1j]))
    >>> f.center, f.scale, f.point_in(3 + 1j), f.point_out(-1.0)
    ((2+1j), 1.0, (1+0j), (1+1j))
    """

    center: complex
    scale: float

    @classmethod
    def of(cls, z: np.ndarray) -> "Frame":
        """The frame of positions z (complex): their mean and RMS radius.

        Parameters
        ----------
        z : array_like of complex
            The positions.

        Returns
        -------
        Frame
            Scale 1 for positions all at one point.

        Examples
        --------
        Example 2's eight positions: centre (-1.543, 1.115), RMS radius 2.371:

        >>> from linkage_lab import load_problem
        >>> f = Frame.of(load_problem("data/examples/example2.json").z)
        >>> complex(round(f.center.real, 3), round(f.center.imag, 3)), round(f.scale, 3)
        ((-1.543+1.115j), 2.371)
        """
        z = np.asarray(z, dtype=complex)
        center = complex(z.sum()) / len(z)  # the mean
        d = z - center
        scale = math.sqrt(np.vdot(d, d).real / len(z))  # the RMS radius
        return cls(center, scale if scale > 0 else 1.0)

    def point_in(self, p):
        """A fixed-frame point (complex, or an array) in the computation's coordinates.

        Parameters
        ----------
        p : complex or ndarray of complex

        Returns
        -------
        complex or ndarray of complex

        Examples
        --------
        Example 2's positions come in centred, with unit RMS radius:

        >>> from linkage_lab import load_problem, synthesize
        >>> result = synthesize(load_problem("data/examples/example2.json"))
        >>> w = result.frame.point_in(result.problem.z)
        >>> round(float(abs(w.mean())), 12), round(float(np.sqrt(np.mean(np.abs(w) ** 2))), 12)
        (0.0, 1.0)
        """
        return (p - self.center) / self.scale

    def point_out(self, p):
        """A point of the computation's coordinates back in the problem's.

        Parameters
        ----------
        p : complex or ndarray of complex

        Returns
        -------
        complex or ndarray of complex

        Examples
        --------
        >>> f = Frame(1 + 1j, 2.0)
        >>> f.point_out(f.point_in(3 - 2j))
        (3-2j)
        """
        return p * self.scale + self.center

    def problem_in(self, problem: Problem) -> Problem:
        """The problem in the computation's coordinates: positions, MIC and MOC moved and scaled.

        Parameters
        ----------
        problem : Problem

        Returns
        -------
        Problem
            Its other fields kept.

        Examples
        --------
        >>> from linkage_lab import MixedConstraints, Position, Problem
        >>> p = Problem((Position(1.0, 1.0, 0.2), Position(3.0, 1.0)),
        ...             mixed_constraints=MixedConstraints(fixed_pivot=(2.0, 5.0)))
        >>> local = Frame.of(p.z).problem_in(p)
        >>> local.z.tolist(), local.mixed_constraints.fixed_pivot, local.positions[0].angle
        ([(-1+0j), (1+0j)], (0.0, 4.0), 0.2)
        """
        f = self.point_in
        z = (problem.z - self.center) / self.scale
        pos = tuple(Position(w.real, w.imag, p.angle) for p, w in zip(problem.positions, z.tolist()))
        mic = problem.mixed_constraints
        fixed = None if mic.fixed_pivot is None else (f(complex(*mic.fixed_pivot)).real, f(complex(*mic.fixed_pivot)).imag)
        crank = None if mic.crank is None else replace(mic.crank, length=mic.crank.length / self.scale)
        coupler = None if mic.coupler is None else replace(mic.coupler, r=mic.coupler.r / self.scale)
        mocs = []
        for c in problem.motion_constraints:
            g = f if c.type.startswith("fixed") else (lambda w: w / self.scale)
            conv = lambda pt: (g(complex(*pt)).real, g(complex(*pt)).imag)
            mocs.append(replace(c, through=None if c.through is None else tuple(conv(p) for p in c.through),
                                point=None if c.point is None else conv(c.point)))
        # every other field (name, design settings) as given
        return replace(problem, positions=pos, mixed_constraints=MixedConstraints(fixed, crank, coupler),
                       motion_constraints=tuple(mocs))

    def dyad_out(self, d: Dyad) -> Dyad:
        """A dyad of the computation's coordinates in the problem's, its q renormalized.

        Parameters
        ----------
        d : Dyad

        Returns
        -------
        Dyad

        Examples
        --------
        Scaled by 2 about 1: the fixed pivot moves, the moving pivot (in the moving frame) and the length scale:

        >>> from linkage_lab import Dyad
        >>> d = Frame(1 + 0j, 2.0).dyad_out(Dyad("RR", None, 1 + 0j, 0.5j, 1.0))
        >>> d.fixed_pivot, d.moving_pivot, d.length, round(float(np.linalg.norm(d.q)), 12)
        ((3+0j), 1j, 2.0, 1.0)
        """
        s = self.scale
        fixed = moving = length = line = None
        if d.type == "RR":
            fixed, moving, length = self.point_out(d.fixed_pivot), d.moving_pivot * s, d.length * s
            q = q_rr_values(fixed, moving, length)
        elif d.type == "PR":
            L1, L2, L3 = d.line
            moving, line = d.moving_pivot * s, (L1, L2, L3 * s - (L1 * self.center.real + L2 * self.center.imag))
            q = q_pr_values(line, moving)
        else:
            M1, M2, M3 = d.line
            fixed, line = self.point_out(d.fixed_pivot), (M1, M2, M3 * s)
            q = q_rp_values(fixed, line)
        norm = math.hypot(*q)
        return Dyad(d.type, np.array([v / norm for v in q]), fixed, moving, length, line)
