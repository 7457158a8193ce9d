"""Circuit, branch and order defects of a synthesized four-bar, and its transmission angle.

A linkage that meets every position can still be useless (Balli and Chand's
classification of defects):

* **circuit defect** -- some positions are met on one circuit and others on
  another: no continuous motion reaches all of them without taking the
  linkage apart;
* **branch defect** -- the motion from one position to the next passes a dead
  centre of the driving link (for a rocking input, an end of its arc, where the
  coupler and output links are collinear): driven there, the linkage stalls or
  flips to the other assembly branch. A linkage whose input passes a dead
  centre may still be driven by its output link (an RR output whose angle
  runs one way over the whole motion); only when neither link can drive it is
  it a branch defect;
* **order defect** -- along the circuit the positions are not met in their
  input order.

The motion between positions is the circuit's loop parameter s (see
:class:`linkage_lab.fourbar.Circuit`) run from the first position to the last
in the direction that meets the positions in order (or, for a linkage with an
order defect, from each position to the next by the shorter way). The
transmission angle μ is the angle between the coupler link (input moving pivot
to output moving pivot) and the output link (output fixed pivot to its moving
pivot); with a slider (PR) output it is measured from the normal of the slider's
line. Its range is taken over the motion from the first position to the last.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .fourbar import Circuit, FourBar
from .metrics import CircuitErrors

ORDER_TOL = 1e-9  # loop-parameter slack when deciding order and dead-centre crossings


@dataclass(frozen=True)
class Defects:
    """Defects of one linkage on one circuit.

    Attributes
    ----------
    circuit : int
        The circuit the linkage is scored on.
    position_circuits : tuple of int
        For each position, the circuit nearest to it (path error relative to the
        positions' size plus angle error at poses).
    one_circuit : bool
        Every position is nearest to ``circuit`` (no circuit defect).
    branch_defect : bool
        The motion between consecutive positions passes a dead centre of every link
        that could drive it.
    driver : str or None
        "input", or "output" where only the output link drives the motion without
        a dead centre; None with a branch defect.
    in_order : bool
        The positions are met in input order along the circuit (no order defect).
    direction : int
        +1 or -1: the sense of the loop parameter that meets them in order (0 if none).
    travel : float
        Fraction of the circuit run from the first position to the last.
    transmission_angle : tuple of float or None
        (min, max) of μ in radians over that motion; None where it is not defined (RP output).
    """

    circuit: int
    position_circuits: tuple[int, ...]
    one_circuit: bool
    branch_defect: bool
    in_order: bool
    direction: int
    travel: float
    transmission_angle: tuple[float, float] | None
    driver: str | None = "input"

    @property
    def defect_free(self) -> bool:
        """No circuit, branch or order defect."""
        return self.one_circuit and not self.branch_defect and self.in_order

    @property
    def worst_transmission_deviation(self) -> float | None:
        """Largest |μ - π/2| over the motion (0 is ideal)."""
        if self.transmission_angle is None:
            return None
        return float(max(abs(a - np.pi / 2) for a in self.transmission_angle))

    def to_dict(self) -> dict:
        mu = self.transmission_angle
        return {"circuit": self.circuit, "position_circuits": list(self.position_circuits),
                "one_circuit": self.one_circuit, "branch_defect": self.branch_defect,
                "in_order": self.in_order, "defect_free": self.defect_free, "driver": self.driver,
                "direction": self.direction, "travel": self.travel,
                "transmission_angle": None if mu is None else [float(mu[0]), float(mu[1])]}


def loop_order(s) -> tuple[bool, int, float]:
    """Whether loop parameters ``s`` (in [0, 1)) run monotonically once around, and which way.

    Returns (in_order, direction, travel): travel is the fraction of the loop run
    from the first parameter to the last in that direction.

    Examples
    --------
    >>> loop_order([0.9, 0.95, 0.1, 0.3])      # forward, through s = 0
    (True, 1, 0.4)
    >>> loop_order([0.5, 0.4, 0.2])[:2]         # backward
    (True, -1)
    >>> loop_order([0.1, 0.3, 0.2, 0.6])[:2]    # out of order
    (False, 0)
    """
    s = np.mod(np.asarray(s, dtype=float), 1.0)
    if s.size < 2:
        return True, 1, 0.0
    for direction in (1, -1):
        steps = np.mod(direction * np.diff(s), 1.0)
        steps = np.where(steps > 1 - ORDER_TOL, 0.0, steps)  # a repeated position is no step back
        if steps.sum() < 1 - ORDER_TOL:
            return True, direction, round(float(steps.sum()), 12)
    return False, 0, float(np.sum(np.minimum(np.mod(np.diff(s), 1.0), np.mod(-np.diff(s), 1.0))))


def _motion(circuit: Circuit, s, in_order: bool, direction: int, per_step: int | None = None) -> np.ndarray:
    """Loop parameters of the motion from each position to the next: one row a step.

    24 samples a step, fewer (at least 2) when there are so many positions that the
    motion would need more than about 4000 samples: the steps are short then.
    """
    s = np.mod(np.asarray(s, dtype=float), 1.0)
    if per_step is None:
        per_step = int(np.clip(4000 // max(len(s) - 1, 1), 2, 24))
    a, b = s[:-1], s[1:]
    if in_order:
        d = np.full(a.shape, float(direction))
    else:
        d = np.where(np.mod(b - a, 1.0) <= np.mod(a - b, 1.0), 1.0, -1.0)
    length = np.mod(d * (b - a), 1.0)
    return a[:, None] + (d * length)[:, None] * np.linspace(0.0, 1.0, per_step)[None, :]


def _crosses_dead_centre(circuit: Circuit, steps: np.ndarray) -> bool:
    """Whether a rocking input's motion passes an end of its arc (s = 0 or 1/2) strictly inside a step."""
    if circuit.arc is None or len(steps) == 0:
        return False
    lo = np.minimum(steps[:, 0], steps[:, -1])[:, None]
    hi = np.maximum(steps[:, 0], steps[:, -1])[:, None]
    ends = np.array([0.0, 0.5, 1.0, 1.5, -0.5, -1.0])[None, :]
    return bool(np.any((lo + ORDER_TOL < ends) & (ends < hi - ORDER_TOL)))


def _output_drives(fourbar: FourBar, circuit: Circuit, steps) -> bool:
    """Whether an RR output's angle runs one way over the whole motion (no dead centre of its own)."""
    out = fourbar.output
    if out.type != "RR" or len(steps) == 0:
        return False
    phi, sign = circuit.parameters(steps.ravel())
    B = fourbar.pivots(phi, sign)["moving"][1]
    turn = np.diff(np.unwrap(np.angle(B - out.fixed_pivot)))
    tol = 1e-12
    return bool(np.all(turn >= -tol) or np.all(turn <= tol)) and abs(np.sum(turn)) < 2 * np.pi


def transmission_angles(fourbar: FourBar, circuit: Circuit, s, driver: str = "input") -> np.ndarray | None:
    """Transmission angle μ in [0, π] at loop parameters ``s`` (None for an RP output).

    Driven by the output link (``driver="output"``, RR only) the roles swap: μ is
    the angle between the coupler and the input link.

    Examples
    --------
    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> fb = example1_mechanism()
    >>> mu = transmission_angles(fb, fb.circuits()[0], np.linspace(0, 1, 360, endpoint=False))
    >>> bool(0 < mu.min() < mu.max() < np.pi)
    True
    """
    out = fourbar.output
    if out.type == "RP":
        return None
    phi, sign = circuit.parameters(np.asarray(s, dtype=float))
    conf = fourbar.pivots(phi, sign)
    A, B = conf["moving"]
    coupler = B - A
    if driver == "output" and out.type == "RR":
        coupler, link = A - B, A - fourbar.input.fixed_pivot
    elif out.type == "RR":
        link = B - out.fixed_pivot
    else:  # PR: measured from the normal of the slider's line
        link = complex(out.line[0], out.line[1]) * np.ones_like(coupler)
    cos = np.real(coupler * np.conj(link)) / np.maximum(np.abs(coupler) * np.abs(link), 1e-300)
    return np.arccos(np.clip(cos, -1.0, 1.0))


def linkage_defects(fourbar: FourBar, circuit_index: int, circuit_errors: list[CircuitErrors],
                    size: float) -> Defects:
    """Defects of ``fourbar`` scored on circuit ``circuit_index``.

    Parameters
    ----------
    fourbar : FourBar
    circuit_index : int
        Index into ``fourbar.circuits()``.
    circuit_errors : list of CircuitErrors
        The errors of the positions on every circuit of the linkage, in circuit order.
    size : float
        The positions' size (RMS radius), to weigh path against angle errors.

    Examples
    --------
    Positions taken in order from Example 1's mechanism have no defect:

    >>> from linkage_lab.mechanisms import example1_mechanism
    >>> from linkage_lab.metrics import circuit_errors
    >>> fb = example1_mechanism()
    >>> c = fb.circuits()
    >>> point, zeta = c[0].at(np.array([0.1, 0.3, 0.5, 0.7]))
    >>> errs = [circuit_errors(k, point, zeta) for k in c]
    >>> d = linkage_defects(fb, 0, errs, 1.0)
    >>> d.defect_free, d.position_circuits, round(d.travel, 6)
    (True, (0, 0, 0, 0), 0.6)
    >>> linkage_defects(fb, 0, [circuit_errors(c[0], point[[0, 2, 1, 3]], zeta[[0, 2, 1, 3]]), errs[1]], 1.0).in_order
    False
    """
    circuits = fourbar.circuits()
    circuit = circuits[circuit_index]

    def cost(e: CircuitErrors) -> np.ndarray:
        return e.path_errors / size + np.nan_to_num(np.abs(e.angle_errors))

    costs = np.array([cost(e) for e in circuit_errors])
    own = costs[circuit_index]
    nearest = np.argmin(costs, axis=0)
    # a position as near to this circuit as to any other (to rounding) counts as on it
    on = own <= costs.min(axis=0) * (1 + 1e-9) + 1e-12
    position_circuits = tuple(int(circuit_index if ok else k) for ok, k in zip(on, nearest))
    s = circuit_errors[circuit_index].parameters
    in_order, direction, travel = loop_order(s)
    steps = _motion(circuit, s, in_order, direction)
    driver = "input"
    if _crosses_dead_centre(circuit, steps):
        driver = "output" if _output_drives(fourbar, circuit, steps) else None
    mu = transmission_angles(fourbar, circuit, steps.ravel(), driver or "input") if len(steps) else None
    mu_range = None if mu is None or mu.size == 0 else (float(mu.min()), float(mu.max()))
    return Defects(circuit_index, position_circuits, bool(on.all()), driver is None, bool(in_order),
                   int(direction), float(travel), mu_range, driver)
