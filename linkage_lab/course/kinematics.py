"""Chapter 1, four-bar kinematics: Example 1's circuit, dead centres, transmission angles, Fig. 2.

Also the map from a four-bar's design to its MSP (Eqs. 13-15) that chapters 2, 3
and 6 check Eq. 16 and Table 1 against.
"""

from __future__ import annotations

import numpy as np

from ..fourbar import FourBar
from ..mechanisms import example1_circuit, example1_mechanism

__all__ = ["example1_index", "paper_default", "toggle_positions", "transmission_extremes", "design_msp",
           "plot_design_parameters"]


def example1_index() -> int:
    """Index in ``example1_mechanism().circuits()`` of the paper's circuit (:func:`~linkage_lab.mechanisms.example1_circuit`).

    Returns
    -------
    int

    Examples
    --------
    >>> example1_index()
    1
    """
    sign = example1_circuit().sign
    return [c.sign for c in example1_mechanism().circuits()].index(sign)


def paper_default(fourbar: FourBar | None, circuit: int | None) -> tuple[FourBar, int]:
    """(linkage, circuit index): Example 1's mechanism on the paper's circuit by default, else circuit 0.

    The default every experiment of the course shares.

    Parameters
    ----------
    fourbar : FourBar, optional
        The linkage; Example 1's mechanism (on the paper's circuit) by default.
    circuit : int, optional
        Index in ``fourbar.circuits()``; the paper's circuit for Example 1, else 0.

    Returns
    -------
    fourbar : FourBar
    circuit : int

    Examples
    --------
    >>> fb, circuit = paper_default(None, None)
    >>> complex(fb.input.fixed_pivot), circuit == example1_index()
    ((-3+0j), True)
    >>> paper_default(fb, None)[1], paper_default(fb, 0)[1]
    (0, 0)
    """
    if fourbar is None:
        return example1_mechanism(), example1_index() if circuit is None else circuit
    return fourbar, 0 if circuit is None else circuit


def _rr_lengths(fourbar: FourBar) -> tuple[float, float, float, float, float]:
    """Ground g, input l2, coupler l3, output l4 and the ground line's angle θ1 of an RR-RR four-bar."""
    L = fourbar.link_lengths()
    if not L:
        raise ValueError("this needs an RR-RR four-bar (the output is prismatic)")
    theta1 = float(np.angle(fourbar.output.fixed_pivot - fourbar.input.fixed_pivot))
    return L["ground"], L["input"], L["coupler"], L["output"], theta1


def toggle_positions(fourbar: FourBar | None = None, circuit: int | None = None) -> dict:
    """The two dead-centre (toggle) positions of a crank-rocker's output, by the cosine law.

    The output rocker stops and turns back where the crank and the coupler are
    collinear: extended (|A0 B| = l2 + l3) or folded (|A0 B| = l3 - l2). In
    triangle A0 B0 B the cosine law gives the angle β at A0,
    cos β = (g² + d² - l4²) / (2 g d), so B lies at θ1 ± β from A0; the sign is
    the one on ``circuit``. The crank turns from one toggle to the other in the
    two strokes; their ratio is the time ratio Q ≥ 1 (quick return).

    Parameters
    ----------
    fourbar : FourBar, optional
        The linkage; Example 1's mechanism (on the paper's circuit) by default.
    circuit : int, optional
        Index in ``fourbar.circuits()``; the paper's circuit for Example 1, else 0.

    Returns
    -------
    dict
        ``phi`` (extended, folded) crank angles, ``psi`` output link angles there,
        ``swing`` the rocker's swing angle, ``strokes`` the crank's turn from
        extended to folded and back (counter-clockwise), ``time_ratio``.

    Examples
    --------
    Example 1's mechanism has g² + l2² = l3² + l4² (26 + 2 = 10 + 18): its toggles
    are half a turn apart, no quick return:

    >>> t = toggle_positions()
    >>> round(t["swing"], 4), round(t["time_ratio"], 9)
    (0.6797, 1.0)
    """
    fb, circuit = paper_default(fourbar, circuit)
    if fb.grashof() != "crank-rocker":
        raise ValueError(f"toggle positions of the output need a crank-rocker, this is a {fb.grashof()}")
    g, l2, l3, l4, theta1 = _rr_lengths(fb)
    c = fb.circuits()[circuit]
    A0, B0 = fb.input.fixed_pivot, fb.output.fixed_pivot
    phis, psis = [], []
    for d, flip in ((l2 + l3, 0.0), (l3 - l2, np.pi)):  # folded: A lies beyond B seen from A0
        beta = np.arccos(np.clip((g**2 + d**2 - l4**2) / (2 * g * d), -1, 1))
        best = None
        for side in (1, -1):
            phi = theta1 + side * beta + flip
            B = A0 + d * np.exp(1j * (theta1 + side * beta))
            on = fb.pivots(np.array([phi]), np.array([c.sign]))["moving"][1][0]
            gap = abs(on - B)
            if best is None or gap < best[0]:
                best = (gap, phi, B)
        phis.append(float(np.mod(best[1], 2 * np.pi)))
        psis.append(float(np.angle(best[2] - B0)))
    swing = float(abs(np.angle(np.exp(1j * (psis[0] - psis[1])))))
    forward = float(np.mod(phis[1] - phis[0], 2 * np.pi))
    strokes = (forward, 2 * np.pi - forward)
    return {"phi": tuple(phis), "psi": tuple(psis), "swing": swing, "strokes": strokes,
            "time_ratio": max(strokes) / min(strokes)}


def transmission_extremes(fourbar: FourBar | None = None) -> tuple[float, float]:
    """Smallest and largest transmission angle μ of a four-bar whose input turns fully (cosine law).

    μ is the angle at B between the coupler and the output link. In triangle
    A B B0, cos μ = (l3² + l4² - D²) / (2 l3 l4) with D = |A - B0|, which is
    extreme where the crank lies on the ground line: D = g - l2 and g + l2.
    The same on both circuits.

    Parameters
    ----------
    fourbar : FourBar, optional
        A four-bar whose input turns fully; Example 1's mechanism by default.

    Returns
    -------
    (float, float)
        The smallest and the largest μ, radians.

    Examples
    --------
    >>> [round(float(np.degrees(m)), 1) for m in transmission_extremes()]
    [57.5, 122.5]
    """
    fb = example1_mechanism() if fourbar is None else fourbar
    if not fb.input_turns_fully():
        raise ValueError(f"the input of this {fb.grashof()} does not turn fully: μ is extreme at its dead centres")
    g, l2, l3, l4, _ = _rr_lengths(fb)
    mu = [float(np.arccos(np.clip((l3**2 + l4**2 - D**2) / (2 * l3 * l4), -1, 1))) for D in (g - l2, g + l2)]
    return min(mu), max(mu)


def design_msp(fourbar: FourBar, phi_start: float, sign: int) -> tuple[complex, complex, complex]:
    """The MSP z1, z2, z3 of a four-bar from its design (Eqs. 13-15).

    With the crank at ``phi_start`` at t = 0: z2 = -A0 (Eq. 14),
    z3 = -l2 exp(j φ(0)) (Eq. 15, θ1 + φ0 = φ(0)), and z1 = exp(j(δ - α)) / r
    (Eq. 13) is -1 / w for the input moving pivot w in the coupler frame,
    since P - A = -w exp(jζ).

    Parameters
    ----------
    fourbar : FourBar
    phi_start : float
        The crank's angle at t = 0, radians.
    sign : int
        The assembly sign (the MSP do not depend on it).

    Returns
    -------
    (complex, complex, complex)
        z1, z2, z3.

    Examples
    --------
    >>> z1, z2, z3 = design_msp(example1_mechanism(), 0.0, 1)
    >>> complex(z2), round(abs(z3), 4), round(1 / abs(z1), 4)
    ((3-0j), 1.4142, 3.6056)
    """
    d = fourbar.input
    return complex(-1 / d.moving_pivot), complex(-d.fixed_pivot), complex(-d.length * np.exp(1j * phi_start))


def plot_design_parameters(fourbar: FourBar | None = None, phi: float | None = None, circuit: int | None = None,
                           ax=None):
    """Fig. 2 redrawn: a four-bar with x0, y0, l1..l4, θ1, φ, λ, r, α, δ and ζ marked.

    By default Example 1's mechanism in Table 2's configuration (crank angle
    π/4 on the paper's circuit, coupler point (1, -1)). Angles are drawn as
    arcs: θ1 (ground line from the x axis), φ (crank from the ground line), λ
    (coupler line AB from the ground line), α (A -> P from AB), δ (the moving
    frame's x axis from AB) and ζ = δ + λ + θ1 (Eq. 7, the frame from the x axis).

    Parameters
    ----------
    fourbar : FourBar, optional
        The linkage; Example 1's mechanism in Table 2's configuration by default.
    phi : float, optional
        The crank's angle from the x axis (0 for another linkage by default).
    circuit : int, optional
        As :func:`paper_default`.
    ax : matplotlib Axes, optional

    Returns
    -------
    dict
        The angles drawn (``theta1``, ``phi`` from the ground line, ``lambda``,
        ``alpha``, ``delta``, ``zeta``), ``r``, the coupler ``point`` and ``ax``.

    Examples
    --------
    Table 2: θ1 = atan(1/5), the crank at 45° from the x axis, so
    φ = π/4 - θ1 from the ground line; r = √13:

    >>> import matplotlib; matplotlib.use("Agg")
    >>> d = plot_design_parameters()
    >>> round(d["theta1"], 4), round(d["phi"] + d["theta1"] - np.pi / 4, 9), round(d["r"] ** 2, 9)
    (0.1974, 0.0, 13.0)
    """
    import matplotlib.pyplot as plt

    from ..plotting import draw_frame, draw_linkage

    if fourbar is None and phi is None:
        fb, circuit = example1_mechanism(), example1_index()
        A_table2 = (1 - 1j) + fb.input.moving_pivot  # Table 2: coupler point (1, -1), frame angle 0
        phi = float(np.angle(A_table2 - fb.input.fixed_pivot))
    else:
        fb, circuit = paper_default(fourbar, circuit)
        phi = 0.0 if phi is None else phi
    if ax is None:
        _, ax = plt.subplots(figsize=(6.4, 5.6))
    c = fb.circuits()[circuit]
    sign = c.sign if c.arc is None else 1
    conf = fb.pivots(np.array([phi]), np.array([sign]))
    A0, B0 = conf["fixed"]
    A, B = conf["moving"][0][0], conf["moving"][1][0]
    P, zeta = conf["point"][0], float(conf["angle"][0])
    theta1 = float(np.angle(B0 - A0))
    lam = float(np.angle((B - A) / np.exp(1j * theta1)))
    alpha = float(np.angle((P - A) / (B - A)))
    delta = float(np.angle(np.exp(1j * (zeta - theta1 - lam))))
    crank = float(np.angle((A - A0) / np.exp(1j * theta1)))
    size = abs(B - A)
    draw_linkage(fb, phi, sign, ax)
    ax.plot([A.real, P.real], [A.imag, P.imag], "-", color="C1", lw=1.2)
    line = lambda a, b, **kw: ax.plot([a.real, b.real], [a.imag, b.imag], **kw)
    line(A0, A0 + 1.25 * (B0 - A0), ls=":", color="k", lw=1)  # the ground line
    line(A0, A0 + 0.5 * size, ls=":", color="0.5", lw=1)  # x axis at A0
    u = np.exp(1j * theta1)
    line(A, A + 0.6 * size * u, ls=":", color="0.5", lw=1)  # ground direction at A
    line(A, A + 1.3 * (B - A), ls=":", color="0.5", lw=1)  # AB extended
    line(P, P + 0.5 * size * (B - A) / abs(B - A), ls=":", color="0.5", lw=1)  # AB direction at P

    def arc(centre, radius, start, turn, label, color):
        a = centre + radius * np.exp(1j * (start + np.linspace(0, turn, 30)))
        ax.plot(a.real, a.imag, "-", color=color, lw=1.5)
        m = a[15] + 0.12 * radius * np.exp(1j * (start + turn / 2))
        ax.annotate(label, (m.real, m.imag), color=color, fontsize=11, ha="center", va="center")

    arc(A0, 0.45 * size, 0.0, theta1, "θ1", "C2")
    arc(A0, 0.3 * size, theta1, crank, "φ", "C0")
    arc(A, 0.35 * size, theta1, lam, "λ", "C4")
    arc(A, 0.22 * size, theta1 + lam, alpha, "α", "C1")
    arc(P, 0.3 * size, theta1 + lam, delta, "δ", "C3")
    if abs(zeta) > 1e-6:
        arc(P, 0.45 * size, 0.0, zeta, "ζ", "C5")
    for name, p, off in (("A0 = x0 + j y0", A0, (-40, -16)), ("B0", B0, (6, -12)), ("A", A, (-14, 6)),
                         ("B", B, (6, 6)), ("P", P, (8, -14))):
        ax.annotate(name, (p.real, p.imag), textcoords="offset points", xytext=off, fontsize=10)
    for name, a, b in (("l1", A0, B0), ("l2", A0, A), ("l3", A, B), ("l4", B0, B), ("r", A, P)):
        m = (a + b) / 2
        ax.annotate(name, (m.real, m.imag), textcoords="offset points", xytext=(5, 5), fontsize=10, color="C1")
    draw_frame(ax, P, zeta, 0.3 * size, label=f"moving frame at P, ζ = {zeta:.3f}")
    ax.set_aspect("equal")
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(f"Fig. 2: θ1 = {theta1:.3f}, φ = {crank:.3f}, λ = {lam:.3f}, α = {alpha:.3f}, δ = {delta:.3f}")
    return {"theta1": theta1, "phi": crank, "lambda": lam, "alpha": alpha, "delta": delta, "zeta": zeta,
            "r": float(abs(P - A)), "point": complex(P), "ax": ax}
