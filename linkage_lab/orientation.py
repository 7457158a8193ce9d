"""The path-orientation relation and the mixed synthesis parameters (Eqs. 10-17).

For a four-bar whose coupler point traces P(t) = sum_k P_k exp(j k ω t), the
orientation of the moving frame obeys (Eq. 16)

    exp(j ζ(t)) = z1 (z2 + z3 exp(j ω t) + P(t))

with the mixed synthesis parameters (MSP, Eqs. 13-15)

    z1 = exp(j(δ - α)) / r,   z2 = -(x0 + j y0),   z3 = -l2 exp(j(θ1 + φ0)).

Read geometrically (notes, sec. 3), z2 + z3 exp(jωt) + P(t) = P(t) - A(t) is
the vector from the input link's moving pivot A to the coupler point, of
constant length r = 1 / |z1|.

At the m poses, Eq. 17 is linear in (z1 z2, z1 z3, z1); each mixed constraint
(MIC) fixes one of z1, z2, z3. With more equations than unknowns it is solved in
the least-squares sense: complex least squares, equivalent to the real K1
formulation of Eqs. 24-25. With no poses (pure path synthesis) z2 and z3 are
chosen so that |P(t) + z2 + z3 exp(jωt)| is as constant as possible.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from .errors import UnderconstrainedError
from .fourier import TaskCurve
from .problem import MixedConstraints


@dataclass(frozen=True)
class MSP:
    """Mixed synthesis parameters z1, z2, z3 (Eqs. 13-15) and how they were found.

    Attributes
    ----------
    z1, z2, z3 : complex
        exp(j(δ-α))/r, minus the input fixed pivot, minus the crank vector at t = 0.
    case : str
        "over-constrained", "fully constrained" (Eq. 17 solved exactly) or
        "path" (pure path synthesis, no poses).
    residual : float
        RMS of |exp(jζ_i) - z1(z2 + z3 e_i + P_i)| over the poses; for pure path
        synthesis the RMS relative spread of |P(t) - A(t)| over the task curve.
    """

    z1: complex
    z2: complex
    z3: complex
    case: str
    residual: float = 0.0

    @property
    def fixed_pivot(self) -> complex:
        """The input link's fixed pivot A0 = -z2."""
        return -self.z2

    @property
    def r(self) -> float:
        """Distance from the input moving pivot to the coupler point, 1 / |z1|."""
        return 1.0 / abs(self.z1)

    def bracket(self, curve: TaskCurve, t) -> np.ndarray:
        """z2 + z3 exp(jωt) + P(t): the vector A(t) -> P(t) (Eq. 16)."""
        t = np.asarray(t, dtype=float)
        return self.z2 + self.z3 * np.exp(1j * curve.omega * t) + curve(t)

    def orientation(self, curve: TaskCurve, t) -> tuple[np.ndarray, np.ndarray]:
        """Orientation ζ(t) = arg of Eq. 16, and the modulus of its right-hand side.

        The modulus is 1 for data a four-bar can meet exactly; its spread is a
        measure of how compatible the data are with the relation.
        """
        rhs = self.z1 * self.bracket(curve, t)
        return np.angle(rhs), np.abs(rhs)


def solve_msp(curve: TaskCurve, pose_index, pose_angles, mic: MixedConstraints = MixedConstraints()) -> MSP:
    """MSP from the poses by Eq. 17, with the MIC substituted.

    Parameters
    ----------
    curve : TaskCurve
        Fitted task curve; its ``t`` gives each position's parameter.
    pose_index : array of int
        Which positions are poses.
    pose_angles : array
        Their orientations ζ (radians).
    mic : MixedConstraints
        Known z1, z2 and/or z3.

    Raises
    ------
    UnderconstrainedError
        When fewer poses are given than unknown MSP remain.

    Examples
    --------
    The relation is exact for a circle traced by a crank with the frame along it:

    >>> from linkage_lab.fourier import fit_task_curve
    >>> t = np.array([0, .15, .3, .45, .6, .75])
    >>> z = 1 + 2 * np.exp(2j * np.pi * t)
    >>> c = fit_task_curve(z, t=t, t_max=.75)
    >>> msp = solve_msp(c, [0, 2, 4], 2 * np.pi * t[[0, 2, 4]] + 0.3)
    >>> msp.case, round(msp.residual, 9)
    ('fully constrained', 0.0)
    """
    pose_index = np.asarray(pose_index, dtype=int)
    E = np.exp(1j * np.asarray(pose_angles, dtype=float))
    t = curve.t[pose_index]
    e = np.exp(1j * curve.omega * t)
    P = curve(t)
    z1, z2, z3 = mic.z1, mic.z2, mic.z3
    columns, names = [], []
    if z1 is not None:
        rhs = E - z1 * P
        if z2 is None:
            columns.append(np.ones_like(e)); names.append("w1")
        else:
            rhs = rhs - z1 * z2
        if z3 is None:
            columns.append(e); names.append("w2")
        else:
            rhs = rhs - z1 * z3 * e
    else:
        rhs = E
        c3 = P.copy()
        if z2 is None:
            columns.append(np.ones_like(e)); names.append("w1")
        else:
            c3 = c3 + z2
        if z3 is None:
            columns.append(e); names.append("w2")
        else:
            c3 = c3 + z3 * e
        columns.append(c3); names.append("w3")
    unknowns, m = len(columns), len(pose_index)
    if m < unknowns:
        raise UnderconstrainedError(
            f"{m} pose(s) leave {unknowns} unknown mixed synthesis parameter(s) of Eq. 17: "
            f"add {unknowns - m} mixed constraint(s) (fixed pivot, crank or coupler)",
            m=m, n=len(curve.t) - m, needs={"mixed": unknowns - m})
    w = {}
    if unknowns:
        M = np.stack(columns, axis=1)
        sol, *_ = np.linalg.lstsq(M, rhs, rcond=None)
        w = dict(zip(names, sol))
        residual = float(np.sqrt(np.mean(np.abs(M @ sol - rhs) ** 2)))
    else:
        residual = float(np.sqrt(np.mean(np.abs(E - z1 * (z2 + z3 * e + P)) ** 2)))
    if z1 is None:
        z1 = w["w3"]
        if abs(z1) < 1e-12:
            raise UnderconstrainedError("Eq. 17 gives z1 = 0 (coupler distance r infinite): the poses' orientations are "
                                        "incompatible with the path; check the angles or add a coupler constraint",
                                        m=m, n=len(curve.t) - m)
    if z2 is None:
        z2 = w["w1"] / z1
    if z3 is None:
        z3 = w["w2"] / z1
    case = "over-constrained" if m > unknowns else "fully constrained"
    return MSP(complex(z1), complex(z2), complex(z3), case, residual)


def path_msp(curve: TaskCurve, mic: MixedConstraints = MixedConstraints(), samples: int = 64,
             keep: int = 3) -> list[MSP]:
    """MSP for pure path synthesis: make |P(t) + z2 + z3 exp(jωt)| constant.

    The four real unknowns of z2 and z3 (fewer when a MIC fixes one) and the
    radius r are fitted by nonlinear least squares over ``samples`` points of
    the task curve, from an algebraic start (the squared relation made linear
    by treating z2 conj(z3) as an unknown) and a ring of starts around the
    curve. Distinct local minima are returned, best first, at most ``keep``:
    each is a different choice of input link. z1 = 1 / r; its phase is free and
    set to zero, so orientations are measured from the direction A -> P.

    Examples
    --------
    A point held at distance 2 from a turning crank gives back a constant radius:

    >>> from linkage_lab.fourier import fit_task_curve
    >>> t = np.linspace(0, 0.9, 10)
    >>> A = 1j + 0.5 * np.exp(2j * np.pi * t)
    >>> P = A + 2 * np.exp(0.3j * np.sin(2 * np.pi * t))
    >>> best = path_msp(fit_task_curve(P, t=t, t_max=0.9))[0]
    >>> best.residual < 1e-3
    True
    """
    t = np.linspace(0.0, curve.t_max, samples)
    P = curve(t)
    e = np.exp(1j * curve.omega * t)
    center = P.mean()
    size = np.sqrt(np.mean(np.abs(P - center) ** 2))
    z1_fixed, z2_fixed, z3_fixed = mic.z1, mic.z2, mic.z3
    r_fixed = None if z1_fixed is None else 1.0 / abs(z1_fixed)

    def unpack(x):
        i = 0
        if z2_fixed is None:
            z2 = complex(x[0], x[1]); i = 2
        else:
            z2 = z2_fixed
        if z3_fixed is None:
            z3 = complex(x[i], x[i + 1]); i += 2
        else:
            z3 = z3_fixed
        r = x[i] if r_fixed is None else r_fixed
        return z2, z3, r

    def pack(z2, z3, r):
        x = []
        if z2_fixed is None:
            x += [z2.real, z2.imag]
        if z3_fixed is None:
            x += [z3.real, z3.imag]
        if r_fixed is None:
            x.append(r)
        return np.array(x, dtype=float)

    def residuals(x):
        z2, z3, r = unpack(x)
        return (np.abs(P + z2 + z3 * e) - r) / size

    def jacobian(x):
        z2, z3, r = unpack(x)
        w = P + z2 + z3 * e
        u = np.conj(w) / np.maximum(np.abs(w), 1e-300)  # d|w| = Re(u dw)
        cols = []
        if z2_fixed is None:
            cols += [u.real, (1j * u).real]
        if z3_fixed is None:
            cols += [(u * e).real, (1j * u * e).real]
        if r_fixed is None:
            cols.append(-np.ones_like(t))
        return np.column_stack(cols) / size

    starts = []
    # Algebraic start: |P + z2 + z3 e|^2 = r^2 is linear in (z2, z3, K = z2 conj z3, c).
    a = np.column_stack([2 * P.real, 2 * P.imag,
                         2 * (P * np.conj(e)).real, 2 * (P * np.conj(e)).imag,
                         2 * np.conj(e).real, -2 * np.conj(e).imag, -np.ones_like(t)])
    sol, *_ = np.linalg.lstsq(a, -np.abs(P) ** 2, rcond=None)
    z2a, z3a = complex(sol[0], sol[1]), complex(sol[2], sol[3])
    ra = float(np.mean(np.abs(P + z2a + z3a * e)))
    starts.append((z2a, z3a, ra))
    P1 = curve.descriptor(1)
    # the ring turns with the task (its first point seen from the centre), so that the starts,
    # and the minima they reach, do not depend on how the problem is turned
    ref = P[0] - center
    ref = ref / abs(ref) if abs(ref) > 1e-12 * size else 1.0
    for ring in (1.0, 2.0):
        for k in range(6):
            A0 = center + ring * size * ref * np.exp(2j * np.pi * (k + 0.5 * (ring > 1)) / 6)
            for scale in (0.5, 1.0):
                z3 = -scale * P1 if abs(P1) > 1e-12 else -0.5 * size
                r0 = float(np.mean(np.abs(P - A0 + z3 * e)))
                starts.append((-A0, z3, r0))
    found: list[MSP] = []
    costs = []
    for z2s, z3s, r0 in starts:
        z2s = z2s if z2_fixed is None else z2_fixed
        z3s = z3s if z3_fixed is None else z3_fixed
        x0 = pack(z2s, z3s, r0 if r_fixed is None else r_fixed)
        if x0.size == 0:
            res = residuals(x0)
            cost, x = float(np.sqrt(np.mean(res**2))), x0
        else:
            out = least_squares(residuals, x0, jac=jacobian, method="lm", xtol=1e-12, ftol=1e-12, max_nfev=400)
            cost, x = float(np.sqrt(np.mean(out.fun ** 2))), out.x
        z2, z3, r = unpack(x)
        if not (np.isfinite(cost) and r > 0) or abs(z2 + center) > 50 * size or r > 50 * size:
            continue
        if any(abs(z2 - f.z2) < 1e-3 * size and abs(z3 - f.z3) < 1e-3 * size for f in found):
            continue
        phase = 1.0 if z1_fixed is None else z1_fixed / abs(z1_fixed)
        found.append(MSP(phase / r, complex(z2), complex(z3), "path", cost))
        costs.append(cost)
    if not found:
        raise UnderconstrainedError("pure path synthesis found no input link: the path is too far from any "
                                    "four-bar coupler curve (check the order of the points)", m=0, n=len(curve.t))
    order = np.argsort(costs)
    return [found[i] for i in order[:keep]]
