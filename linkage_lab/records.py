"""The parts of a synthesis problem: positions and poses, mixed constraints (MIC), motion constraints (MOC).

:class:`linkage_lab.problem.Problem` holds them; the problem file's format and
the checks of every value are in :mod:`linkage_lab.problem`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

__all__ = ["Position", "Crank", "Coupler", "MixedConstraints", "MotionConstraint"]


@dataclass(frozen=True)
class Position:
    """One position of the task: a path point (``angle is None``) or a pose.

    Attributes
    ----------
    x, y : float
        The coupler point, fixed frame.
    angle : float or None
        The moving frame's orientation (radians) at a pose; None at a path point.

    Examples
    --------
    >>> Position(1.0, 2.0, 0.5).is_pose, Position(1.0, 2.0).z
    (True, (1+2j))
    """

    x: float
    y: float
    angle: float | None = None

    @property
    def is_pose(self) -> bool:
        return self.angle is not None

    @property
    def z(self) -> complex:
        """The position as a complex number x + j y, as the paper writes it."""
        return complex(self.x, self.y)


@dataclass(frozen=True)
class Crank:
    """Crank MIC: input link length l2 and its direction θ1 + φ0 at position 1 (Eq. 15).

    Attributes
    ----------
    length : float
        l2 > 0.
    theta1, phi0 : float
        Radians; only their sum, the crank's direction at position 1, enters z3.

    Examples
    --------
    >>> Crank(2.0, 0.0, 0.0).z3   # z3 = -l2 exp(j(θ1 + φ0))
    (-2+0j)
    """

    length: float
    theta1: float = 0.0
    phi0: float = 0.0

    @property
    def z3(self) -> complex:
        return -self.length * complex(math.cos(self.theta1 + self.phi0), math.sin(self.theta1 + self.phi0))


@dataclass(frozen=True)
class Coupler:
    """Coupler MIC: coupler-point distance r from the input moving pivot, angles α, δ (Eq. 13).

    Attributes
    ----------
    r : float
        > 0.
    alpha, delta : float
        Radians; z1 = exp(j(δ - α)) / r.

    Examples
    --------
    >>> Coupler(2.0).z1
    (0.5+0j)
    """

    r: float
    alpha: float = 0.0
    delta: float = 0.0

    @property
    def z1(self) -> complex:
        return complex(math.cos(self.delta - self.alpha), math.sin(self.delta - self.alpha)) / self.r


@dataclass(frozen=True)
class MixedConstraints:
    """The MIC of Sec. 3; each given one fixes one of z1, z2, z3.

    Attributes
    ----------
    fixed_pivot : (float, float) or None
        The input link's fixed pivot: z2 = -(x0 + j y0).
    crank : Crank or None
        Fixes z3.
    coupler : Coupler or None
        Fixes z1.

    Examples
    --------
    >>> mic = MixedConstraints(fixed_pivot=(1.0, -2.0))
    >>> mic.count, mic.z2, mic.z1
    (1, (-1+2j), None)
    """

    fixed_pivot: tuple[float, float] | None = None
    crank: Crank | None = None
    coupler: Coupler | None = None

    @property
    def z1(self) -> complex | None:
        return None if self.coupler is None else self.coupler.z1

    @property
    def z2(self) -> complex | None:
        return None if self.fixed_pivot is None else -complex(*self.fixed_pivot)

    @property
    def z3(self) -> complex | None:
        return None if self.crank is None else self.crank.z3

    @property
    def count(self) -> int:
        return sum(c is not None for c in (self.fixed_pivot, self.crank, self.coupler))

    def to_dict(self) -> dict:
        """The MIC as a problem file writes them (only those given).

        Returns
        -------
        dict

        Examples
        --------
        >>> MixedConstraints(fixed_pivot=(-3.0, 0.0), crank=Crank(1.5)).to_dict()
        {'fixed_pivot': [-3.0, 0.0], 'crank': {'length': 1.5, 'theta1': 0.0, 'phi0': 0.0}}
        """
        out: dict[str, Any] = {}
        if self.fixed_pivot is not None:
            out["fixed_pivot"] = list(self.fixed_pivot)
        if self.crank is not None:
            out["crank"] = {"length": self.crank.length, "theta1": self.crank.theta1, "phi0": self.crank.phi0}
        if self.coupler is not None:
            out["coupler"] = {"r": self.coupler.r, "alpha": self.coupler.alpha, "delta": self.coupler.delta}
        return out


@dataclass(frozen=True)
class MotionConstraint:
    """One MOC. ``through`` holds two points of a line, ``point`` a single point.

    Attributes
    ----------
    type : str
        "fixed_pivot_on_line", "fixed_pivot_at", "moving_pivot_on_line" or "moving_pivot_at".
    through : ((float, float), (float, float)) or None
        Two points of the line (the ``_on_line`` types).
    point : (float, float) or None
        The point (the ``_at`` types).
    frame : str
        "fixed" or "moving": the frame of ``through`` / ``point``.
    applies_to : str
        The dyad it binds: "input", "output" or "both" (the paper's meaning).

    Examples
    --------
    >>> c = MotionConstraint("fixed_pivot_on_line", through=((0.0, 0.0), (1.0, 0.0)))
    >>> c.rows, [round(v, 12) + 0.0 for v in c.line()]
    (1, [0.0, -1.0, 0.0])
    """

    type: str
    through: tuple[tuple[float, float], tuple[float, float]] | None = None
    point: tuple[float, float] | None = None
    frame: str = "fixed"
    applies_to: str = "both"

    def binds(self, role: str) -> bool:
        """Whether this constraint binds the dyad of ``role`` ("input" or "output").

        Parameters
        ----------
        role : str

        Returns
        -------
        bool

        Examples
        --------
        >>> c = MotionConstraint("fixed_pivot_at", point=(0.0, 0.0), applies_to="input")
        >>> c.binds("input"), c.binds("output")
        (True, False)
        """
        return self.applies_to in (role, "both")

    @property
    def rows(self) -> int:
        """How many scalar conditions this constraint imposes."""
        return 2 if self.point is not None else 1

    def line(self) -> tuple[float, float, float]:
        """Coefficients (L1, L2, L3), unit normal, of the line L1 X + L2 Y + L3 = 0.

        Returns
        -------
        (float, float, float)

        Examples
        --------
        The line y = 1:

        >>> MotionConstraint("moving_pivot_on_line", through=((0.0, 1.0), (2.0, 1.0)), frame="moving").line()
        (0.0, -1.0, 1.0)
        """
        (x1, y1), (x2, y2) = self.through
        n1, n2 = y2 - y1, x1 - x2
        norm = math.hypot(n1, n2)
        n1, n2 = n1 / norm, n2 / norm
        return n1, n2, -(n1 * x1 + n2 * y1)

    def to_dict(self) -> dict:
        """The constraint as a problem file writes it.

        Returns
        -------
        dict

        Examples
        --------
        >>> MotionConstraint("moving_pivot_on_line", through=((0.0, 1.0), (2.0, 1.0)), frame="moving",
        ...                  applies_to="input").to_dict()
        {'type': 'moving_pivot_on_line', 'frame': 'moving', 'through': [[0.0, 1.0], [2.0, 1.0]], 'applies_to': 'input'}
        """
        out: dict[str, Any] = {"type": self.type}
        if self.type.startswith("moving"):
            out["frame"] = "moving"
        if self.through is not None:
            out["through"] = [list(p) for p in self.through]
        if self.point is not None:
            out["point"] = list(self.point)
        if self.applies_to != "both":
            out["applies_to"] = self.applies_to
        return out
