"""The studio's constraint edits: the MIC of Sec. 3 and the MOC, set, drawn as tools, listed and removed.

:class:`ConstraintEdits` is the part of :class:`~.model.StudioModel` that
edits the problem's constraints: the fixed pivot, crank and coupler MIC
(Eqs. 13-15), each also from the points the designer clicks, and the motion
constraints (a fixed or moving pivot at a point or on a line, for the input,
the output or both dyads). Each edit is one undo step and re-synthesizes.

Examples
--------
>>> from linkage_lab.studio.model import StudioModel
>>> m = StudioModel()
>>> m.set_fixed_pivot(0.5, 3.0); m.add_line_constraint(0j, 1j, applies_to="output")
>>> [text for _, text in m.constraints()]
['MIC fixed pivot at (0.500, 3.000)', 'MOC 1: fixed pivot on the line through (0.000, 0.000), (0.000, 1.000), output dyad']
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..errors import ProblemError
from ..io import load_problem
from ..problem import Coupler, Crank, MixedConstraints, MotionConstraint

__all__ = ["APPLIES_TO", "ConstraintEdits", "supports_applies_to"]

#: What ``applies_to`` of a motion constraint may say: the dyads it restricts.
APPLIES_TO = ("both", "input", "output")

_MIC_LABELS = {"fixed_pivot": "fixed pivot", "crank": "crank", "coupler": "coupler"}


def supports_applies_to() -> bool:
    """Whether the problem format of this version has the MOC key ``applies_to``.

    Returns
    -------
    bool

    Examples
    --------
    >>> supports_applies_to()
    True
    """
    return "applies_to" in MotionConstraint.__dataclass_fields__


class ConstraintEdits:
    """The constraint edits of a :class:`~.model.StudioModel` (which mixes them in).

    They act on the model's ``mixed`` (:class:`~linkage_lab.problem.MixedConstraints`)
    and ``motion`` (a list of :class:`~linkage_lab.problem.MotionConstraint`),
    each after ``record()`` (an undo step) and followed by ``update()``.

    Examples
    --------
    >>> from linkage_lab.studio.model import StudioModel
    >>> [c.__name__ for c in StudioModel.__mro__[:2]]
    ['StudioModel', 'ConstraintEdits']
    """

    def set_fixed_pivot(self, x: float | None, y: float | None = None) -> None:
        """Set the input link's fixed pivot z2 = -(x + j y) (MIC); ``None`` clears it.

        Parameters
        ----------
        x, y : float or None
            The fixed pivot; ``x=None`` clears the constraint.

        Examples
        --------
        >>> from linkage_lab.studio import StudioModel
        >>> m = StudioModel()   # the paper's Example 1
        >>> m.set_fixed_pivot(0.5, 3.0); m.linkage.fourbar.input.fixed_pivot   # the input dyad carries it
        (0.5+3j)
        >>> m.set_fixed_pivot(None); m.mixed.fixed_pivot is None
        True
        """
        self.record()
        self.mixed = replace(self.mixed, fixed_pivot=None if x is None else (float(x), float(y)))
        self.update()

    def set_crank(self, length: float | None, direction: float = 0.0) -> None:
        """Set the crank MIC: input link length l2 and its direction θ1 + φ0 at position 1 (Eq. 15).

        ``None`` clears it. The direction is kept as ``theta1`` (with ``phi0`` 0),
        so z3 = -l2 e^{j θ1}.

        Parameters
        ----------
        length : float or None
            The input link's length l2; None clears the constraint.
        direction : float
            Its direction at position 1 (radians from the x axis).

        Examples
        --------
        >>> from linkage_lab.studio import StudioModel
        >>> m = StudioModel()   # the paper's Example 1
        >>> m.set_crank(1.2, 0.5); m.mixed.crank
        Crank(length=1.2, theta1=0.5, phi0=0.0)
        >>> round(m.linkage.fourbar.link_lengths()["input"], 12)   # the input link is that long
        1.2
        """
        self.record()
        crank = None if length is None else Crank(float(length), float(direction), 0.0)
        self.mixed = replace(self.mixed, crank=crank)
        self.update()

    def set_crank_by_points(self, a0: complex, a: complex) -> None:
        """The crank MIC drawn as the input link from fixed pivot ``a0`` to moving pivot ``a`` at position 1.

        Parameters
        ----------
        a0, a : complex
            Where the designer clicked: the input fixed pivot, then its moving pivot.

        Raises
        ------
        ProblemError
            For two equal points (a link of zero length).

        Examples
        --------
        >>> from linkage_lab.studio import StudioModel
        >>> m = StudioModel()   # the paper's Example 1
        >>> m.set_crank_by_points(0j, 1 + 1j); m.mixed.crank.length == abs(1 + 1j), m.mixed.crank.theta1
        (True, 0.7853981633974483)
        """
        d = complex(a) - complex(a0)
        if abs(d) == 0:
            raise ProblemError("the crank", "has zero length", "click two different points")
        self.set_crank(abs(d), float(np.angle(d)))

    def set_coupler(self, r: float | None, alpha: float = 0.0, delta: float = 0.0) -> None:
        """Set the coupler MIC: r, α, δ with z1 = e^{j(δ-α)}/r (Eq. 13); ``None`` clears it.

        Parameters
        ----------
        r : float or None
            |P - A|, the coupler point's distance from the input moving pivot;
            None clears the constraint.
        alpha, delta : float
            The angles of Eq. 13 (radians).

        Examples
        --------
        >>> from linkage_lab.studio import StudioModel
        >>> m = StudioModel()   # the paper's Example 1
        >>> m.set_coupler(1.1, 0.4); m.mixed.coupler
        Coupler(r=1.1, alpha=0.4, delta=0.0)
        """
        self.record()
        coupler = None if r is None else Coupler(float(r), float(alpha), float(delta))
        self.mixed = replace(self.mixed, coupler=coupler)
        self.update()

    def set_coupler_by_point(self, a: complex) -> None:
        """The coupler MIC from the input moving pivot ``a`` at position 1.

        By Eq. 16 read geometrically, |P - A| = r = 1/|z1| and
        arg z1 = ζ1 - arg(P1 - A), ζ1 the orientation of position 1
        (:meth:`position_one_angle`); it is stored as α = arg(P1 - A) - ζ1, δ = 0.

        Parameters
        ----------
        a : complex
            Where the designer clicked: the input moving pivot at position 1.

        Raises
        ------
        ProblemError
            For a click on position 1 itself (r = 0).

        Examples
        --------
        >>> from linkage_lab.studio import StudioModel
        >>> m = StudioModel()   # the paper's Example 1
        >>> m.turn_pose(0, 0.2)   # position 1 a pose: its orientation ζ1 is given, not the linkage's
        >>> m.set_coupler_by_point(0.35 - 2.16j); bool(abs(m.coupler_pivot() - (0.35 - 2.16j)) < 1e-12)
        True
        """
        p1 = complex(self.positions[0][0], self.positions[0][1])
        d = p1 - complex(a)
        if abs(d) == 0:
            raise ProblemError("the coupler", "has r = 0", "click away from position 1")
        alpha = float(np.angle(d)) - self.position_one_angle()
        self.set_coupler(abs(d), float(math.remainder(alpha, 2 * math.pi)), 0.0)

    def coupler_pivot(self) -> complex | None:
        """The input moving pivot at position 1 that the coupler MIC implies (inverse of set_coupler_by_point).

        Returns
        -------
        complex or None
            A1 = P1 - r e^{j(α - δ + ζ1)}; None without a coupler MIC.

        Examples
        --------
        >>> from linkage_lab.studio import StudioModel
        >>> m = StudioModel()   # the paper's Example 1
        >>> m.coupler_pivot() is None
        True
        >>> m.set_coupler(1.0, 0.0); m.turn_pose(0, 0.0); complex(m.coupler_pivot())   # r = 1 along -x from P1
        (-0.65-1.16j)
        """
        c = self.mixed.coupler
        if c is None or not self.positions:
            return None
        p1 = complex(self.positions[0][0], self.positions[0][1])
        return p1 - c.r * np.exp(1j * (c.alpha - c.delta + self.position_one_angle()))

    def clear_mixed_constraints(self) -> None:
        """Drop every MIC; one undo step, re-synthesized.

        Examples
        --------
        >>> from linkage_lab.studio import StudioModel
        >>> m = StudioModel()   # the paper's Example 1
        >>> m.set_fixed_pivot(0.5, 3.0); m.set_crank(1.0); m.clear_mixed_constraints(); m.mixed.count
        0
        """
        self.record()
        self.mixed = MixedConstraints()
        self.update()

    def add_motion_constraint(self, kind: str, points, applies_to: str = "both") -> None:
        """Add a MOC of ``kind`` (a key of the README's motion constraints) through fixed-frame ``points``.

        ``points`` are one point (``*_at``) or two of a line (``*_on_line``), as
        (x, y) or complex, where the designer clicked. For a moving-pivot
        constraint they are taken into the moving frame of position 1
        (coupler point P1 turned by ζ1, :meth:`position_one_angle`).
        ``applies_to`` restricts the input dyad, the output dyad or both.

        Parameters
        ----------
        kind : str
            ``fixed_pivot_at``, ``fixed_pivot_on_line``, ``moving_pivot_at`` or
            ``moving_pivot_on_line``.
        points : sequence of complex or (float, float)
            One point, or two points of the line, in the fixed frame.
        applies_to : str
            One of :data:`APPLIES_TO`: the dyads the constraint restricts.

        Raises
        ------
        ProblemError
            For an unknown ``applies_to`` or ``kind`` (the loader's message).

        Examples
        --------
        >>> from linkage_lab.studio import StudioModel
        >>> m = StudioModel()   # the paper's Example 1
        >>> m.add_motion_constraint("fixed_pivot_on_line", [(0, 0), (1, 0)], "input")
        >>> c = m.problem.motion_constraints[0]; c.type, c.through, c.applies_to
        ('fixed_pivot_on_line', ((0.0, 0.0), (1.0, 0.0)), 'input')
        """
        pts = [complex(*p) if not isinstance(p, complex) else p for p in points]
        if kind.startswith("moving"):
            p1 = complex(self.positions[0][0], self.positions[0][1])
            turn = np.exp(-1j * self.position_one_angle())
            pts = [(w - p1) * turn for w in pts]
        data = {"type": kind}
        if kind.endswith("_at"):
            data["point"] = [pts[0].real, pts[0].imag]
        else:
            data["through"] = [[w.real, w.imag] for w in pts[:2]]
        if kind.startswith("moving"):
            data["frame"] = "moving"
        if applies_to not in APPLIES_TO:
            raise ProblemError("applies_to", f"is {applies_to!r}", f"use one of {', '.join(APPLIES_TO)}")
        if applies_to != "both":
            data["applies_to"] = applies_to
        constraint = load_problem({"positions": [{"x": 0, "y": 0}],
                                   "motion_constraints": [data]}).motion_constraints[0]
        self.record()
        self.motion.append(constraint)
        self.update()

    def add_line_constraint(self, a, b, kind: str = "fixed_pivot_on_line", applies_to: str = "both") -> None:
        """Add a line MOC through fixed-frame points ``a`` and ``b`` (see :meth:`add_motion_constraint`).

        Parameters
        ----------
        a, b : complex or (float, float)
            Two points of the line, in the fixed frame.
        kind : str
            ``fixed_pivot_on_line`` or ``moving_pivot_on_line``.
        applies_to : str
            One of :data:`APPLIES_TO`.

        Examples
        --------
        >>> from linkage_lab.studio import StudioModel
        >>> m = StudioModel()   # the paper's Example 1
        >>> m.add_line_constraint(0j, 1j); m.problem.motion_constraints[0].through
        ((0.0, 0.0), (0.0, 1.0))
        """
        self.add_motion_constraint(kind, [a, b], applies_to)

    def clear_motion_constraints(self) -> None:
        """Drop every MOC; one undo step, re-synthesized.

        Examples
        --------
        >>> from linkage_lab.studio import StudioModel
        >>> m = StudioModel()   # the paper's Example 1
        >>> m.add_line_constraint(0j, 1j); m.clear_motion_constraints(); m.motion
        []
        """
        self.record()
        self.motion = []
        self.update()

    def constraints(self) -> list[tuple[tuple, str]]:
        """The constraints in force, each as (key for :meth:`remove_constraint`, description).

        Lengths as given, angles in degrees, positions counted from 1.

        Returns
        -------
        list of (tuple, str)
            ``(("mic", name), text)`` for each MIC (fixed pivot, crank,
            coupler), then ``(("moc", i), text)`` for each MOC in order.

        Examples
        --------
        >>> from linkage_lab.studio import StudioModel
        >>> m = StudioModel()   # the paper's Example 1
        >>> m.set_fixed_pivot(0.5, 3.0); m.add_line_constraint(0j, 1j)
        >>> [key for key, _ in m.constraints()]
        [('mic', 'fixed_pivot'), ('moc', 0)]
        >>> m.constraints()[1][1]
        'MOC 1: fixed pivot on the line through (0.000, 0.000), (0.000, 1.000), both dyads'
        """
        out = []
        mic = self.mixed
        if mic.fixed_pivot is not None:
            out.append((("mic", "fixed_pivot"), "MIC fixed pivot at ({:.3f}, {:.3f})".format(*mic.fixed_pivot)))
        if mic.crank is not None:
            out.append((("mic", "crank"), f"MIC crank: length {mic.crank.length:.3f}, "
                        f"direction {math.degrees(mic.crank.theta1 + mic.crank.phi0):.1f}° at position 1"))
        if mic.coupler is not None:
            out.append((("mic", "coupler"), f"MIC coupler: r {mic.coupler.r:.3f}, "
                        f"α {math.degrees(mic.coupler.alpha):.1f}°, δ {math.degrees(mic.coupler.delta):.1f}°"))
        for i, c in enumerate(self.motion):
            d = c.to_dict()
            where = ("at ({:.3f}, {:.3f})".format(*d["point"]) if "point" in d else
                     "on the line through ({:.3f}, {:.3f}), ({:.3f}, {:.3f})".format(*d["through"][0], *d["through"][1]))
            pivot = "moving pivot (moving frame)" if c.type.startswith("moving") else "fixed pivot"
            dyads = {"both": "both dyads", "input": "input dyad", "output": "output dyad"}[d.get("applies_to", "both")]
            out.append((("moc", i), f"MOC {i + 1}: {pivot} {where}, {dyads}"))
        return out

    def remove_constraint(self, key: tuple) -> None:
        """Remove one constraint, named by its key in :meth:`constraints`; one undo step.

        Parameters
        ----------
        key : tuple
            ``("mic", "fixed_pivot" | "crank" | "coupler")`` or ``("moc", i)``.

        Raises
        ------
        KeyError
            For a MIC name that is none of the three.

        Examples
        --------
        >>> from linkage_lab.studio import StudioModel
        >>> m = StudioModel()   # the paper's Example 1
        >>> m.set_fixed_pivot(0.5, 3.0); m.add_line_constraint(0j, 1j)
        >>> m.remove_constraint(("mic", "fixed_pivot")); [key for key, _ in m.constraints()]
        [('moc', 0)]
        """
        kind, which = key
        self.record()
        if kind == "mic":
            if which not in _MIC_LABELS:
                raise KeyError(f"no mixed constraint {which!r}: use one of {', '.join(_MIC_LABELS)}")
            self.mixed = replace(self.mixed, **{which: None})
        else:
            del self.motion[which]
        self.update()
