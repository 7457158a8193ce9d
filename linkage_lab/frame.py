"""The computation's coordinates: the similarity that centres a problem's positions and scales them to unit RMS radius.

The synthesis runs in these coordinates, so that its answer does not depend on
where the problem sits, how it is turned or how large it is; :class:`Frame`
moves problems in and points and dyads back out. One frame may hold a stack of
problems' frames (arrays of centres and scales, leading batch axes): the batch
driver (:mod:`linkage_lab.batch`) moves its stacks with the same methods that
:func:`~linkage_lab.synthesis.synthesize` uses for one problem.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .dyads import Dyad, q_pr_values, q_rp_values, q_rr, q_rr_values
from .problem import MixedConstraints, Position, Problem

__all__ = ["Frame"]


@dataclass(frozen=True)
class Frame:
    """The similarity x -> (x - center) / scale into the computation's coordinates.

    The synthesis runs on positions centred on their mean and scaled to unit RMS
    radius, so that its answer does not depend on where the problem sits.

    Attributes
    ----------
    center : complex, or ndarray of complex (...)
        The positions' mean; an array for a stack of problems.
    scale : float, or ndarray (...)
        Their RMS radius about it (1 for positions all at one point).

    Examples
    --------
    >>> f = Frame.of(np.array([1 + 1j, 3 + 1j]))
    >>> f.center, f.scale, f.point_in(3 + 1j), f.point_out(-1.0)
    ((2+1j), 1.0, (1+0j), (1+1j))

    Two problems' frames at once: points with the stack's leading axis move each by its own frame.

    >>> g = Frame.of(np.array([[1 + 1j, 3 + 1j], [0j, 4j]]))
    >>> g.center.tolist(), g.scale.tolist(), g.point_out(np.array([[1.0], [1.0]])).tolist()
    ([(2+1j), 2j], [1.0, 2.0], [[(3+1j)], [(2+2j)]])
    """

    center: complex | np.ndarray
    scale: float | np.ndarray

    @classmethod
    def of(cls, z: np.ndarray) -> "Frame":
        """The frame of positions z (complex): their mean and RMS radius.

        Parameters
        ----------
        z : array_like of complex (..., N)
            The positions; leading axes: a stack of problems, one frame each.

        Returns
        -------
        Frame
            Scale 1 for positions all at one point. For one problem (z of one
            axis) the centre and scale are a Python complex and float.

        Examples
        --------
        Example 2's eight positions: centre (-1.543, 1.115), RMS radius 2.371:

        >>> from linkage_lab import load_problem
        >>> f = Frame.of(load_problem("data/examples/example2.json").z)
        >>> complex(round(f.center.real, 3), round(f.center.imag, 3)), round(f.scale, 3)
        ((-1.543+1.115j), 2.371)
        """
        z = np.asarray(z, dtype=complex)
        center = z.mean(axis=-1)
        d = z - center[..., None]
        scale = np.sqrt(np.mean(d.real ** 2 + d.imag ** 2, axis=-1))  # the RMS radius
        scale = np.where(scale > 0, scale, 1.0)
        if z.ndim == 1:
            return cls(complex(center), float(scale))
        return cls(center, scale)

    def _along(self, p) -> tuple:
        """Centre and scale shaped to broadcast against ``p``, whose leading axes are the frame's."""
        if np.ndim(self.scale) == 0:  # one problem's frame
            return self.center, self.scale
        if np.shape(p)[:np.ndim(self.scale)] != np.shape(self.scale):
            raise ValueError(f"points of shape {np.shape(p)} for frames of shape {np.shape(self.scale)}: "
                             "give the points with the frames' shape as their leading axes")
        tail = (1,) * (np.ndim(p) - np.ndim(self.scale))
        return np.reshape(self.center, np.shape(self.center) + tail), np.reshape(self.scale, np.shape(self.scale) + tail)

    def point_in(self, p):
        """A fixed-frame point (complex, or an array) in the computation's coordinates.

        Parameters
        ----------
        p : complex or ndarray of complex
            For a stack of frames, an array whose leading axes are the stack's.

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
        center, scale = self._along(p)
        return (p - center) / scale

    def point_out(self, p):
        """A point of the computation's coordinates back in the problem's.

        Parameters
        ----------
        p : complex or ndarray of complex
            For a stack of frames, an array whose leading axes are the stack's.

        Returns
        -------
        complex or ndarray of complex

        Examples
        --------
        >>> f = Frame(1 + 1j, 2.0)
        >>> f.point_out(f.point_in(3 - 2j))
        (3-2j)
        """
        center, scale = self._along(p)
        return p * scale + center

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

    def rr_out(self, fixed_pivot, moving_pivot, length) -> tuple:
        """RR dyads of the computation's coordinates in the problem's: the stacked read-out.

        The fixed pivot moves back (:meth:`point_out`), the moving pivot (in the
        moving frame) and the length scale; q is formed anew (Eq. 30's RR
        coefficients, :func:`~linkage_lab.dyads.q_rr`) and normalized. For one
        dyad of any type, :meth:`dyad_out` is the same read-out.

        Parameters
        ----------
        fixed_pivot, moving_pivot : ndarray of complex (..., K)
            Leading axes the frame's (none for one problem's frame).
        length : ndarray (..., K)

        Returns
        -------
        fixed_pivot, moving_pivot : ndarray of complex (..., K)
        length : ndarray (..., K)
        q : ndarray (..., K, 8)
            Unit G-manifold coefficients, q1 > 0.

        Examples
        --------
        Two problems' frames, one dyad each:

        >>> f = Frame(np.array([0j, 1 + 0j]), np.array([1.0, 2.0]))
        >>> fixed, moving, length, q = f.rr_out(np.array([[1j], [1j]]), np.array([[1 + 0j], [1 + 0j]]),
        ...                                     np.array([[1.0], [1.0]]))
        >>> fixed.tolist(), moving.tolist(), length.tolist(), np.linalg.norm(q, axis=-1).round(12).tolist()
        ([[1j], [(1+2j)]], [[(1+0j)], [(2+0j)]], [[1.0], [2.0]], [[1.0], [1.0]])
        """
        _, scale = self._along(moving_pivot)
        fixed, moving, length = self.point_out(fixed_pivot), moving_pivot * scale, length * scale
        q = q_rr(fixed, moving, length)
        return fixed, moving, length, q / np.linalg.norm(q, axis=-1, keepdims=True)

    def dyad_out(self, d: Dyad) -> Dyad:
        """A dyad of the computation's coordinates in the problem's, its q renormalized.

        One dyad of a one-problem frame, in plain floats; for RR dyads it is the
        fast form of :meth:`rr_out` (tests/test_stages.py compares them).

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
