"""Four-bar linkages from two dyads: position analysis, circuits, Grashof type.

The input is an RR dyad turning about its fixed pivot A0 at angle φ, so its
moving pivot is A(φ) = A0 + l exp(jφ). The coupler can only turn about A by an
angle ζ (its orientation), and the second dyad then reads

    E(φ) cos ζ + F(φ) sin ζ = G(φ)

for each dyad type (RR: |B - B0| = l_B; PR: B on a fixed line; RP: the moving
line through a fixed point), in one form for every type (:mod:`linkage_lab.closure`). Its two solutions ζ = atan2(F, E) ± acos(G / √(E²+F²))
are the two assembly modes; they exist where the discriminant E²+F²-G² >= 0.

A *circuit* is a connected piece of the configuration curve. Where the input
turns fully, each sign is one circuit; where it rocks over an arc [φa, φb], the
two signs meet at the arc's ends and form one closed circuit.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from .circuits import TWO_PI, Circuit, CircuitBatch, frac, trace_circuits
from .closure import Closure, closure, closure_constants, coupler_angle
from .dyads import Dyad

__all__ = ["FourBar", "crank_driven", "Circuit", "CircuitBatch", "trace_circuits", "TWO_PI", "frac"]


@dataclass(frozen=True)
class FourBar:
    """A four-bar made of an RR input dyad and a second dyad of any type.

    Attributes
    ----------
    input : Dyad
        RR: the driven link, turning about its fixed pivot at angle φ.
    output : Dyad
        RR, PR or RP.

    Examples
    --------
    The paper's Example 1 mechanism (Table 2) as a crank-rocker:

    >>> from linkage_lab.dyads import Dyad
    >>> P0 = 1 - 1j  # coupler point, frame angle 0 at this configuration
    >>> crank = Dyad("RR", None, -3 + 0j, (-2 + 1j) - P0, abs((-2 + 1j) - (-3)))
    >>> rocker = Dyad("RR", None, 2 + 1j, (-1 + 4j) - P0, abs((-1 + 4j) - (2 + 1j)))
    >>> fb = FourBar(crank, rocker)
    >>> fb.grashof(), len(fb.circuits())
    ('crank-rocker', 2)
    """

    input: Dyad
    output: Dyad
    _cache: dict = field(default_factory=dict, init=False, compare=False, repr=False)

    def __post_init__(self):
        if self.input.type != "RR":
            raise ValueError("the input dyad of a FourBar must be RR")

    # -- position analysis ---------------------------------------------------
    def input_pivot(self, phi) -> np.ndarray:
        """Moving pivot A(φ) of the input link in the fixed frame.

        Parameters
        ----------
        phi : float or array
            Input angle.

        Returns
        -------
        complex ndarray

        Examples
        --------
        >>> from linkage_lab.dyads import Dyad
        >>> P0 = 1 - 1j  # the class's example: Example 1's mechanism (Table 2)
        >>> crank = Dyad("RR", None, -3 + 0j, (-2 + 1j) - P0, 2 ** 0.5)
        >>> fb = FourBar(crank, Dyad("RR", None, 2 + 1j, (-1 + 4j) - P0, 18 ** 0.5))
        >>> complex(np.round(fb.input_pivot(np.pi / 4), 12))  # A at position 1
        (-2+1j)
        """
        return self.input.fixed_pivot + self.input.length * np.exp(1j * np.asarray(phi, dtype=float))

    def _coefficients(self, phi):
        A = self.input_pivot(phi)
        return (A, *closure(self.coefficients(), A))

    def discriminant(self, phi) -> np.ndarray:
        """E² + F² - G²: non-negative where the linkage can be assembled at φ.

        Parameters
        ----------
        phi : float or array

        Returns
        -------
        ndarray

        Examples
        --------
        >>> from linkage_lab.dyads import Dyad
        >>> P0 = 1 - 1j  # the class's example: Example 1's mechanism (Table 2)
        >>> crank = Dyad("RR", None, -3 + 0j, (-2 + 1j) - P0, 2 ** 0.5)
        >>> fb = FourBar(crank, Dyad("RR", None, 2 + 1j, (-1 + 4j) - P0, 18 ** 0.5))
        >>> fb.discriminant(np.array([0, np.pi / 4, np.pi])).tolist()  # a crank: it assembles at every angle
        [520.0, 576.0, 520.0]
        """
        _, E, F, G = self._coefficients(phi)
        return E**2 + F**2 - G**2

    def coupler_pose(self, phi, sign):
        """Coupler point and angle ζ at input angle φ on assembly sign ±1 (:func:`~linkage_lab.closure.coupler_angle`).

        Parameters
        ----------
        phi : float or array
        sign : int or array of ±1

        Returns
        -------
        point : complex ndarray
        zeta : ndarray

        Examples
        --------
        >>> from linkage_lab.dyads import Dyad
        >>> P0 = 1 - 1j  # the class's example: Example 1's mechanism (Table 2)
        >>> crank = Dyad("RR", None, -3 + 0j, (-2 + 1j) - P0, 2 ** 0.5)
        >>> fb = FourBar(crank, Dyad("RR", None, 2 + 1j, (-1 + 4j) - P0, 18 ** 0.5))
        >>> point, zeta = fb.coupler_pose(np.pi / 4, -1)  # position 1's assembly
        >>> complex(np.round(point, 12)), float(np.round(zeta, 12))
        ((1-1j), 0.0)
        """
        A, E, F, G = self._coefficients(phi)
        zeta = coupler_angle(E, F, G, sign)
        return A - self.input.moving_pivot * np.exp(1j * zeta), zeta

    def pivots(self, phi, sign):
        """Fixed pivots, moving pivots (fixed frame), coupler point and angle at (φ, sign).

        Parameters
        ----------
        phi : float or array
        sign : int or array of ±1

        Returns
        -------
        dict
            "fixed" and "moving" (input, output) pivots, "point", "angle".

        Examples
        --------
        >>> from linkage_lab.dyads import Dyad
        >>> P0 = 1 - 1j  # the class's example: Example 1's mechanism (Table 2)
        >>> crank = Dyad("RR", None, -3 + 0j, (-2 + 1j) - P0, 2 ** 0.5)
        >>> fb = FourBar(crank, Dyad("RR", None, 2 + 1j, (-1 + 4j) - P0, 18 ** 0.5))
        >>> p = fb.pivots(np.pi / 4, -1)
        >>> [complex(np.round(b, 12)) for b in p["moving"]], complex(np.round(p["point"], 12))
        ([(-2+1j), (-1+4j)], (1-1j))
        """
        point, zeta = self.coupler_pose(phi, sign)
        rot = np.exp(1j * zeta)
        out = self.output
        moving_out = point + rot * out.moving_pivot if out.moving_pivot is not None else None
        return {"fixed": (self.input.fixed_pivot, out.fixed_pivot),
                "moving": (point + rot * self.input.moving_pivot, moving_out),
                "point": point, "angle": zeta}

    def circuits(self, grid: int = 720) -> list[Circuit]:
        """The circuits of the linkage (empty if it cannot be assembled), traced once and kept.

        Parameters
        ----------
        grid : int
            Input angles sampled per turn to find where it assembles.

        Returns
        -------
        list of Circuit

        Examples
        --------
        >>> from linkage_lab.dyads import Dyad
        >>> P0 = 1 - 1j  # the class's example: Example 1's mechanism (Table 2)
        >>> crank = Dyad("RR", None, -3 + 0j, (-2 + 1j) - P0, 2 ** 0.5)
        >>> fb = FourBar(crank, Dyad("RR", None, 2 + 1j, (-1 + 4j) - P0, 18 ** 0.5))
        >>> [(c.arc, c.sign) for c in fb.circuits()]  # a crank: two full-turn circuits, one each assembly
        [(None, 1), (None, -1)]
        """
        if "circuits" not in self._cache:
            trace_circuits([self], grid)
        return self._cache["circuits"]

    def coefficients(self) -> Closure:
        """The constants of the closure equation E cos ζ + F sin ζ = G (:func:`~linkage_lab.closure.closure_constants`).

        Returns
        -------
        Closure
            (A0, l, a_m, wa, wb, g, g0, gw, h): w = wa A + wb, E + jF = w conj(g),
            G = g0 + gw |w|² + Re(conj(h) A).

        Examples
        --------
        >>> from linkage_lab.dyads import Dyad
        >>> P0 = 1 - 1j  # the class's example: Example 1's mechanism (Table 2)
        >>> crank = Dyad("RR", None, -3 + 0j, (-2 + 1j) - P0, 2 ** 0.5)
        >>> fb = FourBar(crank, Dyad("RR", None, 2 + 1j, (-1 + 4j) - P0, 18 ** 0.5))
        >>> k = fb.coefficients()
        >>> k.A0, round(k.l ** 2, 12)
        ((-3+0j), 2.0)
        """
        if "coefficients" not in self._cache:
            self._cache["coefficients"] = closure_constants(self.input, self.output)
        return self._cache["coefficients"]

    def _edge(self, lo: float, hi: float) -> float:
        f = self.discriminant
        flo, fhi = float(f(lo)), float(f(hi))
        if flo == 0:
            return lo
        if fhi == 0 or flo * fhi > 0:
            return hi
        return brentq(lambda x: float(f(x)), lo, hi, xtol=1e-14)

    # -- classification --------------------------------------------------------
    def link_lengths(self) -> dict:
        """Ground, input, coupler and output lengths (RR-RR only).

        Returns
        -------
        dict
            "ground", "input", "coupler", "output"; empty with a prismatic output.

        Examples
        --------
        >>> from linkage_lab.dyads import Dyad
        >>> P0 = 1 - 1j  # the class's example: Example 1's mechanism (Table 2)
        >>> crank = Dyad("RR", None, -3 + 0j, (-2 + 1j) - P0, 2 ** 0.5)
        >>> fb = FourBar(crank, Dyad("RR", None, 2 + 1j, (-1 + 4j) - P0, 18 ** 0.5))
        >>> {name: round(length, 4) for name, length in fb.link_lengths().items()}
        {'ground': 5.099, 'input': 1.4142, 'coupler': 3.1623, 'output': 4.2426}
        """
        out = self.output
        if out.type != "RR":
            return {}
        return {"ground": abs(out.fixed_pivot - self.input.fixed_pivot), "input": self.input.length,
                "coupler": abs(out.moving_pivot - self.input.moving_pivot), "output": out.length}

    def input_turns_fully(self) -> bool:
        """Whether the input turns fully (its first circuit is a full turn).

        Returns
        -------
        bool

        Examples
        --------
        >>> from linkage_lab.dyads import Dyad
        >>> P0 = 1 - 1j  # the class's example: Example 1's mechanism (Table 2)
        >>> crank = Dyad("RR", None, -3 + 0j, (-2 + 1j) - P0, 2 ** 0.5)
        >>> fb = FourBar(crank, Dyad("RR", None, 2 + 1j, (-1 + 4j) - P0, 18 ** 0.5))
        >>> fb.input_turns_fully()
        True
        """
        circuits = self.circuits()
        return bool(circuits) and circuits[0].arc is None

    def grashof(self, tol: float = 1e-9) -> str:
        """Grashof type named from the input link (or the slider type).

        RR-RR: "crank-rocker", "double-crank", "double-rocker", "rocker-crank",
        "change-point" (s + l = p + q) or "triple-rocker" (non-Grashof).
        With a prismatic output: "slider-crank" / "slider-rocker" (PR) or
        "inverted slider-crank" / "inverted slider-rocker" (RP).

        Parameters
        ----------
        tol : float
            Relative tolerance of a change point.

        Returns
        -------
        str

        Examples
        --------
        >>> from linkage_lab.dyads import Dyad
        >>> P0 = 1 - 1j  # the class's example: Example 1's mechanism (Table 2)
        >>> crank = Dyad("RR", None, -3 + 0j, (-2 + 1j) - P0, 2 ** 0.5)
        >>> fb = FourBar(crank, Dyad("RR", None, 2 + 1j, (-1 + 4j) - P0, 18 ** 0.5))
        >>> fb.grashof()  # the shortest link, the input, turns fully
        'crank-rocker'
        """
        key = ("grashof", tol)
        if key not in self._cache:
            self._cache[key] = self._grashof(tol)
        return self._cache[key]

    def _grashof(self, tol: float) -> str:
        if self.output.type != "RR":
            base = "slider" if self.output.type == "PR" else "inverted slider"
            return f"{base}-{'crank' if self.input_turns_fully() else 'rocker'}"
        inp, out = self.input, self.output  # the lengths of link_lengths(), in its order
        lengths = [abs(out.fixed_pivot - inp.fixed_pivot), inp.length, abs(out.moving_pivot - inp.moving_pivot),
                   out.length]
        s, l = min(lengths), max(lengths)
        total = sum(lengths)
        excess = s + l - (total - s - l)
        if abs(excess) <= tol * total:
            return "change-point"
        if excess > 0:
            return "triple-rocker"
        return ("double-crank", "crank-rocker", "double-rocker", "rocker-crank")[lengths.index(s)]


def crank_driven(a: Dyad, b: Dyad) -> FourBar | None:
    """The four-bar of two dyads with an RR input, driven by a crank where one of them is one.

    Parameters
    ----------
    a, b : Dyad
        In any order.

    Returns
    -------
    FourBar or None
        ``FourBar(a, b)`` unless ``a`` is prismatic, or both are RR and ``b``
        turns fully where ``a`` rocks (then ``FourBar(b, a)``); None when both
        are prismatic (no crank-driven four-bar).

    Examples
    --------
    >>> crank = Dyad("RR", None, -3 + 0j, -3 + 2j, 1.4142135623730951)
    >>> rocker = Dyad("RR", None, 2 + 1j, -2 + 5j, 4.242640687119285)
    >>> crank_driven(rocker, crank).input is crank
    True
    """
    if a.type != "RR" and b.type != "RR":
        return None
    if a.type != "RR":
        a, b = b, a
    fb = FourBar(a, b)
    if b.type == "RR" and fb.grashof() == "rocker-crank":
        fb = FourBar(b, a)
    return fb
