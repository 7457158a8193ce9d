"""Four-bar linkages from two dyads: position analysis, circuits, Grashof type.

The input is an RR dyad turning about its fixed pivot A0 at angle φ, so its
moving pivot is A(φ) = A0 + l exp(jφ). The coupler can only turn about A by an
angle ζ (its orientation), and the second dyad then reads

    E(φ) cos ζ + F(φ) sin ζ = G(φ)

for each dyad type (RR: |B - B0| = l_B; PR: B on a fixed line; RP: the moving
line through a fixed point). Its two solutions ζ = atan2(F, E) ± acos(G / √(E²+F²))
are the two assembly modes; they exist where the discriminant E²+F²-G² >= 0.

A *circuit* is a connected piece of the configuration curve. Where the input
turns fully, each sign is one circuit; where it rocks over an arc [φa, φb], the
two signs meet at the arc's ends and form one closed circuit.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from .dyads import Dyad

TWO_PI = 2 * np.pi


@dataclass(frozen=True)
class Circuit:
    """One closed circuit of a four-bar, parametrized by s in [0, 1).

    For a full-turn input s maps to φ = 2π s on one assembly sign; for a rocking
    input the first half runs the arc on one sign (cosine-spaced, so the dead
    centres at the ends are well sampled), the second half returns on the other.
    """

    linkage: "FourBar"
    arc: tuple[float, float] | None  # None: the input turns fully
    sign: int = 1  # assembly sign for a full-turn circuit

    def parameters(self, s):
        """Input angle φ and assembly sign at loop parameter s (array)."""
        s = np.mod(np.asarray(s, dtype=float), 1.0)
        if self.arc is None:
            return TWO_PI * s, np.full(s.shape, self.sign)
        a, b = self.arc
        u = np.where(s < 0.5, 2 * s, 2 - 2 * s)
        return a + (b - a) * (1 - np.cos(np.pi * u)) / 2, np.where(s < 0.5, 1, -1)

    def at(self, s):
        """Coupler point (complex) and coupler angle ζ at loop parameter s."""
        phi, sign = self.parameters(s)
        return self.linkage.coupler_pose(phi, sign)

    def sample(self, count: int = 720):
        """Loop parameters, coupler points and angles at ``count`` even steps of s."""
        s = np.arange(count) / count
        point, angle = self.at(s)
        return s, point, angle

    def nearest(self, z, count: int = 720, newton_steps: int = 6):
        """Loop parameter of the coupler point nearest to each of the points ``z``.

        Dense sampling finds the nearest sample; Newton's method on |P(s) - z|²
        with finite differences then converges onto the curve.
        """
        z = np.atleast_1d(np.asarray(z, dtype=complex))
        s, point, _ = self.sample(count)
        k = np.argmin(np.abs(point[None, :] - z[:, None]), axis=1)
        si = s[k]
        h = 0.05 / count
        lo, hi = si - 1.0 / count, si + 1.0 / count
        for _ in range(newton_steps):
            p0, _ = self.at(si)
            pp, _ = self.at(si + h)
            pm, _ = self.at(si - h)
            d1 = (pp - pm) / (2 * h)
            d2 = (pp - 2 * p0 + pm) / h**2
            g = np.real(np.conj(p0 - z) * d1)
            H = np.abs(d1) ** 2 + np.real(np.conj(p0 - z) * d2)
            step = np.where(H > 0, -g / np.where(H > 0, H, 1), 0.0)
            si = np.clip(si + step, lo, hi)
        return np.mod(si, 1.0)


@dataclass(frozen=True)
class FourBar:
    """A four-bar made of an RR input dyad and a second dyad of any type.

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
    _cache: dict = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self):
        if self.input.type != "RR":
            raise ValueError("the input dyad of a FourBar must be RR")

    # -- position analysis ---------------------------------------------------
    def input_pivot(self, phi) -> np.ndarray:
        """Moving pivot A(φ) of the input link in the fixed frame."""
        return self.input.fixed_pivot + self.input.length * np.exp(1j * np.asarray(phi, dtype=float))

    def _coefficients(self, phi):
        A = self.input_pivot(phi)
        a_m = self.input.moving_pivot
        out = self.output
        if out.type == "RR":
            c = out.moving_pivot - a_m
            w = A - out.fixed_pivot
            K = np.conj(w) * c
            G = out.length**2 - np.abs(w) ** 2 - abs(c) ** 2
            return A, 2 * K.real, -2 * K.imag, G
        if out.type == "PR":
            L1, L2, L3 = out.line
            c = out.moving_pivot - a_m
            K = complex(L1, -L2) * c
            return A, K.real * np.ones_like(A.real), -K.imag * np.ones_like(A.real), -(L1 * A.real + L2 * A.imag + L3)
        M1, M2, M3 = out.line  # RP
        v = out.fixed_pivot - A
        K = np.conj(v) * complex(M1, M2)
        G = -(M1 * a_m.real + M2 * a_m.imag + M3)
        return A, K.real, -K.imag, G * np.ones_like(A.real)

    def discriminant(self, phi) -> np.ndarray:
        """E² + F² - G²: non-negative where the linkage can be assembled at φ."""
        _, E, F, G = self._coefficients(phi)
        return E**2 + F**2 - G**2

    def coupler_pose(self, phi, sign):
        """Coupler point and angle ζ at input angle φ on assembly sign ±1."""
        A, E, F, G = self._coefficients(phi)
        R = np.hypot(E, F)
        zeta = np.arctan2(F, E) + sign * np.arccos(np.clip(G / np.where(R > 0, R, 1), -1, 1))
        return A - self.input.moving_pivot * np.exp(1j * zeta), zeta

    def pivots(self, phi, sign):
        """Fixed pivots, moving pivots (fixed frame), coupler point and angle at (φ, sign)."""
        point, zeta = self.coupler_pose(phi, sign)
        rot = np.exp(1j * zeta)
        out = self.output
        moving_out = point + rot * out.moving_pivot if out.moving_pivot is not None else None
        return {"fixed": (self.input.fixed_pivot, out.fixed_pivot),
                "moving": (point + rot * self.input.moving_pivot, moving_out),
                "point": point, "angle": zeta}

    def circuits(self, grid: int = 720) -> list[Circuit]:
        """The circuits of the linkage (empty if it cannot be assembled)."""
        if "circuits" in self._cache:
            return self._cache["circuits"]
        phi = np.arange(grid) * TWO_PI / grid
        ok = self.discriminant(phi) >= 0
        if ok.all():
            result = [Circuit(self, None, 1), Circuit(self, None, -1)]
        elif not ok.any():
            result = []
        else:
            result = []
            start = int(np.flatnonzero(~ok)[0])  # walk once around from outside an arc, back to it
            idx = (start + np.arange(grid + 1)) % grid
            okr = ok[idx]
            edges = np.flatnonzero(np.diff(okr.astype(int)))
            for i_on, i_off in zip(edges[::2], edges[1::2]):
                a = self._edge(phi[idx[i_on]], phi[idx[i_on]] + TWO_PI / grid)
                b = self._edge(phi[idx[i_off]], phi[idx[i_off]] + TWO_PI / grid)
                if b <= a:
                    b += TWO_PI
                result.append(Circuit(self, (a, b)))
        self._cache["circuits"] = result
        return result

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
        """Ground, input, coupler and output lengths (RR-RR only)."""
        out = self.output
        if out.type != "RR":
            return {}
        return {"ground": abs(out.fixed_pivot - self.input.fixed_pivot), "input": self.input.length,
                "coupler": abs(out.moving_pivot - self.input.moving_pivot), "output": out.length}

    def input_turns_fully(self) -> bool:
        circuits = self.circuits()
        return bool(circuits) and circuits[0].arc is None

    def grashof(self, tol: float = 1e-9) -> str:
        """Grashof type named from the input link (or the slider type).

        RR-RR: "crank-rocker", "double-crank", "double-rocker", "rocker-crank",
        "change-point" (s + l = p + q) or "triple-rocker" (non-Grashof).
        With a prismatic output: "slider-crank" / "slider-rocker" (PR) or
        "inverted slider-crank" / "inverted slider-rocker" (RP).
        """
        if self.output.type != "RR":
            base = "slider" if self.output.type == "PR" else "inverted slider"
            return f"{base}-{'crank' if self.input_turns_fully() else 'rocker'}"
        L = self.link_lengths()
        lengths = np.array(list(L.values()))
        s, l = lengths.min(), lengths.max()
        excess = s + l - (lengths.sum() - s - l)
        if abs(excess) <= tol * lengths.sum():
            return "change-point"
        if excess > 0:
            return "triple-rocker"
        shortest = list(L)[int(np.argmin(lengths))]
        return {"ground": "double-crank", "input": "crank-rocker",
                "coupler": "double-rocker", "output": "rocker-crank"}[shortest]
