"""The studio's state: the edited problem, its synthesis, the chosen linkage and the edit history.

:class:`StudioModel` holds an editable synthesis problem (positions, the MIC
of Sec. 3 and the MOC), re-runs :func:`linkage_lab.synthesis.synthesize` after
every edit and keeps

* the **chosen linkage by identity**: its geometry (pivots and coupler point in
  the configuration nearest to position 1, :class:`LinkageIdentity`), not its
  dyad numbers, which change with every synthesis; after an edit the studio
  shows the linkage of the new result that is unambiguously nearest to it, or
  falls back to the best and says so;
* an **undo and redo history** of the problem and the choice: every edit, and
  every drag as one step.

The constraint edits (MIC and MOC) are :class:`~.constraints.ConstraintEdits`,
which it mixes in. No drawing and no widgets here: :mod:`.canvas` draws the
model, :mod:`.panel` shows and edits it.

Examples
--------
>>> from linkage_lab.studio.model import StudioModel
>>> m = StudioModel()                      # the paper's Example 1
>>> len(m.problem.positions), m.message is None
(12, True)
>>> m.remove_position(0); len(m.problem.positions)
11
>>> m.undo(); len(m.problem.positions)
12
>>> m.redo(); len(m.problem.positions)
11
"""

from __future__ import annotations

import re
import time
from dataclasses import dataclass

import numpy as np

from ..errors import LinkageLabError, UnderconstrainedError
from ..io import load_problem
from ..problem import MotionConstraint, Position, Problem
from ..synthesis import synthesize
from .constraints import ConstraintEdits
from .identity import LinkageIdentity, find_linkage

__all__ = ["EXAMPLE1", "StudioModel", "Snapshot", "insertion_index", "studio_message"]

#: The paper's Example 1 (Table 3): 5 poses and 7 path points; the studio's default problem.
EXAMPLE1 = {
    "name": "Example 1",
    "positions": [
        {"x": 0.35, "y": -1.16}, {"x": -0.41, "y": -1.34}, {"x": -1.585, "y": -1.737, "angle": 5.853},
        {"x": -2.11, "y": -2.03}, {"x": -2.8, "y": -2.97}, {"x": -2.216, "y": -3.665, "angle": 5.896},
        {"x": -0.42, "y": -3.5}, {"x": 0.91, "y": -2.58}, {"x": 1.52, "y": -1.832, "angle": 0.351},
        {"x": 1.912, "y": -1.036, "angle": 0.385}, {"x": 1.56, "y": -0.86}, {"x": 1.0, "y": -1.0, "angle": 0.0},
    ],
}



def insertion_index(z, point: complex) -> int:
    """Where a new position lengthens the closed path z_1 ... z_N z_1 least.

    Parameters
    ----------
    z : array_like of complex
        The positions' points, in order.
    point : complex
        The new position's point.

    Returns
    -------
    int
        The index to insert it at: after z[k - 1], the start of the edge
        (z[k - 1], z[k]) whose detour through ``point`` is shortest.

    Examples
    --------
    >>> insertion_index([0, 1, 1 + 1j, 1j], 0.5 + 1.1j)
    3
    """
    z = np.asarray(z, dtype=complex)
    if len(z) < 2:
        return len(z)
    nxt = np.roll(z, -1)
    detour = np.abs(point - z) + np.abs(point - nxt) - np.abs(nxt - z)
    return int(np.argmin(detour)) + 1


@dataclass(frozen=True)
class Snapshot:
    """One step of the edit history: the problem and the chosen linkage.

    Attributes
    ----------
    problem : Problem
        The problem as it was.
    choice : LinkageIdentity or None
        The chosen linkage (None: the best).
    selected : int or None
        The selected position.

    Examples
    --------
    >>> m = StudioModel()
    >>> m.select_linkage(2); m.record(); m._undo[-1].choice == m.choice
    True
    """

    problem: Problem
    choice: LinkageIdentity | None
    selected: int | None


def studio_message(exc: Exception, problem: Problem) -> str:
    """A refusal in the studio's words: positions counted from 1, the tools that fix it.

    Parameters
    ----------
    exc : Exception
        The package's refusal (:class:`~linkage_lab.errors.ProblemError`,
        :class:`~linkage_lab.errors.UnderconstrainedError`).
    problem : Problem
        The refused problem.

    Returns
    -------
    str
        The message, positions and motion constraints counted from 1 as the
        canvas labels them, followed by the studio's tools that fix it.

    Examples
    --------
    >>> p = load_problem({"positions": [{"x": 0, "y": 0}, {"x": 1, "y": 0}, {"x": 1, "y": 1}]})
    >>> from linkage_lab.errors import ProblemError
    >>> studio_message(ProblemError("positions[2].x", "is NaN", "give a number"), p)
    'position 3 x is NaN: give a number'
    """
    text = str(exc)
    text = re.sub(r"positions\[(\d+)\]\.?", lambda m: f"position {int(m.group(1)) + 1} ", text).replace("  ", " ")
    text = re.sub(r"motion_constraints\[(\d+)\]\.?",
                  lambda m: f"motion constraint {int(m.group(1)) + 1} of the list ", text).replace("  ", " ")
    hints = []
    if isinstance(exc, UnderconstrainedError):
        if exc.needs.get("mixed"):
            hints.append("set it with the fixed pivot, crank or coupler tool")
        if exc.needs.get("motion"):
            hints.append("draw it with the pivot line or pivot point tool")
        if exc.needs.get("positions"):
            hints.append("add positions with the add tool (point/pose turns a point into a pose)")
    elif "applies_to" in text:
        hints.append("choose the input or the output dyad with 'of' before the click")
    elif "motion constraint" in text or "motion_constraints" in text:
        hints.append("remove one with its x in the list of constraints")
    return text + ("" if not hints else " -- in the studio: " + "; ".join(hints))


class StudioModel(ConstraintEdits):
    """An editable synthesis problem, its synthesis and the chosen linkage, with undo and redo.

    Parameters
    ----------
    problem : Problem, dict, str or path, optional
        The problem to start from (a file in the README's JSON format, its
        parsed dict or a :class:`~linkage_lab.problem.Problem`); by default the
        paper's Example 1.

    Attributes
    ----------
    result : SynthesisResult or None
        The synthesis of :attr:`problem`; None while the problem is refused.
    message : str or None
        The refusal (Table 1 or bad input) while the problem is refused, in the
        studio's words (:func:`studio_message`).
    notice : str or None
        What the last update changed that was not asked for (a chosen linkage
        that is gone).
    linkage_index : int
        Index of the shown linkage in ``result.linkages``.
    timing : dict
        Seconds spent in the last update: ``synthesis``.

    Examples
    --------
    >>> m = StudioModel({"positions": [{"x": 0, "y": 0}, {"x": 1, "y": 0}, {"x": 1, "y": 1}]})
    >>> m.result is None, m.message.startswith("0 poses and 3 path points")
    (True, True)
    >>> m = StudioModel(); m.select_linkage(3)
    >>> m.move_position(3, -2.12, -2.03); m.linkage_index, m.notice is None   # the same linkage, found again
    (3, True)
    >>> m.undo(); m.problem.positions[3].x, m.linkage_index
    (-2.11, 3)
    """

    def __init__(self, problem=None):
        self.result = None
        self.message: str | None = None
        self.notice: str | None = None
        self.linkage_index = 0
        self.choice: LinkageIdentity | None = None
        self.selected: int | None = None
        self.timing = {"synthesis": 0.0}
        self.updates = 0
        self._undo: list[Snapshot] = []
        self._redo: list[Snapshot] = []
        self._set_problem(self._as_problem(EXAMPLE1 if problem is None else problem))
        self.update()

    # -- the problem ---------------------------------------------------------------
    @staticmethod
    def _as_problem(problem) -> Problem:
        return problem if isinstance(problem, Problem) else load_problem(problem)

    def _set_problem(self, problem: Problem) -> None:
        self.name = problem.name
        self.texts = {"description": problem.description, "source": problem.source}
        self.positions = [[p.x, p.y, p.angle] for p in problem.positions]
        self.mixed = problem.mixed_constraints
        self.motion: list[MotionConstraint] = list(problem.motion_constraints)
        if self.selected is None or self.selected >= len(self.positions):
            poses = [i for i, p in enumerate(self.positions) if p[2] is not None]
            self.selected = poses[0] if poses else (0 if self.positions else None)

    @property
    def problem(self) -> Problem:
        """The problem as edited so far."""
        return Problem(tuple(Position(x, y, a) for x, y, a in self.positions), self.name, self.mixed,
                       tuple(self.motion), **self.texts)

    @property
    def linkage(self):
        """The shown linkage (a :class:`~linkage_lab.synthesis.Linkage`), or None."""
        if self.result is None or not self.result.linkages:
            return None
        return self.result.linkages[self.linkage_index]

    def position_one_angle(self) -> float:
        """The orientation of position 1: given (a pose), from Eq. 16 for the shown linkage, else 0.

        Returns
        -------
        float
            ζ1 in radians: position 1's own angle if it is a pose, else the
            angle the shown linkage's orientation set gives it, else 0 (refused).

        Examples
        --------
        >>> m = StudioModel()   # the paper's Example 1
        >>> m.position_one_angle() == float(m.result.orientation_sets[m.linkage.orientation_set].orientations[0])
        True
        >>> m.turn_pose(0, 0.3); m.position_one_angle()
        0.3
        """
        first = self.positions[0][2] if self.positions else None
        if first is not None:
            return float(first)
        lk = self.linkage
        if lk is not None:
            return float(self.result.orientation_sets[lk.orientation_set].orientations[0])
        return 0.0

    # -- history -------------------------------------------------------------------
    def _snapshot(self) -> Snapshot:
        return Snapshot(self.problem, self.choice, self.selected)

    def record(self) -> None:
        """Save the present state as an undo step (before an edit); clears the redo steps.

        Examples
        --------
        >>> m = StudioModel()   # the paper's Example 1
        >>> m.record(); m.can_undo, m.can_redo
        (True, False)
        """
        self._undo.append(self._snapshot())
        self._redo.clear()

    def discard_record(self) -> None:
        """Drop the last undo step (an edit begun and not made, as a click of the move tool).

        Examples
        --------
        >>> m = StudioModel()   # the paper's Example 1
        >>> m.record(); m.discard_record(); m.can_undo
        False
        """
        if self._undo:
            self._undo.pop()

    @property
    def can_undo(self) -> bool:
        return bool(self._undo)

    @property
    def can_redo(self) -> bool:
        return bool(self._redo)

    def _restore(self, snap: Snapshot) -> None:
        self.selected = snap.selected
        self._set_problem(snap.problem)
        self.choice = snap.choice
        self.update()

    def undo(self) -> None:
        """Go back one edit: the problem and the chosen linkage as they were (nothing without one).

        Examples
        --------
        >>> m = StudioModel()   # the paper's Example 1
        >>> m.select_linkage(2); chosen = m.choice
        >>> m.remove_position(5); m.undo()
        >>> len(m.positions), m.choice == chosen, m.can_redo
        (12, True, True)
        """
        if not self._undo:
            return
        self._redo.append(self._snapshot())
        self._restore(self._undo.pop())

    def redo(self) -> None:
        """Redo the last undone edit (nothing without one).

        Examples
        --------
        >>> m = StudioModel()   # the paper's Example 1
        >>> m.remove_position(5); m.undo(); m.redo(); len(m.positions)
        11
        """
        if not self._redo:
            return
        self._undo.append(self._snapshot())
        self._restore(self._redo.pop())

    # -- editing (each is one undo step and re-synthesizes at once) ---------------
    def move_position(self, i: int, x: float, y: float) -> None:
        """Move position ``i`` (0-based) to (x, y), keeping its angle; one undo step, re-synthesized.

        Parameters
        ----------
        i : int
            The position (0-based; the canvas numbers it ``i + 1``).
        x, y : float
            Its new point.

        Examples
        --------
        >>> m = StudioModel()   # the paper's Example 1
        >>> m.move_position(2, -1.6, -1.7); m.problem.positions[2]
        Position(x=-1.6, y=-1.7, angle=5.853)
        """
        self.record()
        self.positions[i][:2] = [float(x), float(y)]
        self.selected = i
        self.update()

    def turn_pose(self, i: int, angle: float) -> None:
        """Give pose ``i`` the orientation ``angle`` (radians); a path point becomes a pose.

        Parameters
        ----------
        i : int
            The position (0-based).
        angle : float
            Its orientation in radians.

        Examples
        --------
        >>> m = StudioModel()   # the paper's Example 1
        >>> m.turn_pose(0, 1.0); m.problem.m, m.problem.positions[0].angle   # 6 poses now
        (6, 1.0)
        """
        self.record()
        self.positions[i][2] = float(angle)
        self.selected = i
        self.update()

    def add_position(self, x: float, y: float, angle: float | None = None, index: int | None = None) -> int:
        """Insert a path point (or a pose with ``angle``); returns its index.

        By default it goes where it lengthens the closed path least
        (:func:`insertion_index`).

        Parameters
        ----------
        x, y : float
            Its point.
        angle : float, optional
            Its orientation in radians: a pose; None, a path point.
        index : int, optional
            Where to insert it (0-based); by default :func:`insertion_index`.

        Returns
        -------
        int
            Its index, which is also the selected position.

        Examples
        --------
        >>> m = StudioModel()   # the paper's Example 1
        >>> m.add_position(0.7, -1.05), len(m.positions), m.selected   # on the closing edge, 12 to 1
        (12, 13, 12)
        """
        if index is None:
            index = insertion_index([complex(p[0], p[1]) for p in self.positions], complex(x, y))
        self.record()
        self.positions.insert(index, [float(x), float(y), None if angle is None else float(angle)])
        self.selected = index
        self.update()
        return index

    def remove_position(self, i: int) -> None:
        """Remove position ``i`` (0-based); one undo step, re-synthesized.

        Parameters
        ----------
        i : int
            The position.

        Examples
        --------
        >>> m = StudioModel()   # the paper's Example 1
        >>> m.remove_position(11); len(m.positions), m.problem.m   # the last pose is gone
        (11, 4)
        """
        self.record()
        del self.positions[i]
        if self.selected is not None and self.selected >= len(self.positions):
            self.selected = len(self.positions) - 1 if self.positions else None
        self.update()

    def remove_selected(self) -> None:
        """Remove the selected position (the Delete key); the last position is kept.

        Examples
        --------
        >>> m = StudioModel()   # the paper's Example 1
        >>> m.selected, m.positions[2][:2]
        (2, [-1.585, -1.737])
        >>> m.remove_selected(); len(m.positions), m.positions[2][:2]
        (11, [-2.11, -2.03])
        """
        if self.selected is not None and len(self.positions) > 1:
            self.remove_position(self.selected)

    def toggle_pose(self, i: int) -> None:
        """Switch position ``i`` between pose and path point.

        A point becomes a pose with the orientation the shown linkage's
        orientation set gives it (Eq. 16), or 0 while the problem is refused.

        Parameters
        ----------
        i : int
            The position (0-based).

        Examples
        --------
        >>> m = StudioModel()   # the paper's Example 1
        >>> m.toggle_pose(2); m.positions[2][2] is None, m.problem.m
        (True, 4)
        """
        self.record()
        p = self.positions[i]
        if p[2] is not None:
            p[2] = None
        else:
            lk = self.linkage
            p[2] = 0.0 if lk is None else float(self.result.orientation_sets[lk.orientation_set].orientations[i])
        self.selected = i
        self.update()

    def load(self, source) -> None:
        """Load a problem (file, dict, JSON bytes or Problem) and re-synthesize; one undo step.

        The choice of linkage goes back to the best.

        Parameters
        ----------
        source : str, path-like, dict, bytes or Problem
            What :func:`~linkage_lab.io.load_problem` reads, or a Problem.

        Examples
        --------
        >>> m = StudioModel()   # the paper's Example 1
        >>> m.load({"positions": [{"x": 0, "y": 0}, {"x": 1, "y": 0}, {"x": 1, "y": 1}]})
        >>> len(m.positions), m.result is None; m.undo(); len(m.positions)
        (3, True)
        12
        """
        problem = self._as_problem(source)
        self.record()
        self.selected = None
        self._set_problem(problem)
        self.choice = None
        self.update()

    # -- the chosen linkage --------------------------------------------------------
    def select_linkage(self, k: int) -> None:
        """Choose linkage ``k`` of the ranked list; the choice is kept by its geometry.

        Parameters
        ----------
        k : int
            Index into ``result.linkages``.

        Raises
        ------
        IndexError
            Where there is no linkage ``k`` (the message counts from 1).

        Examples
        --------
        >>> m = StudioModel()   # the paper's Example 1
        >>> m.select_linkage(3); m.linkage_index, m.choice == LinkageIdentity.of(m.result.linkages[3])
        (3, True)
        """
        if self.result is None or not 0 <= k < len(self.result.linkages):
            count = 0 if self.result is None else len(self.result.linkages)
            raise IndexError(f"no linkage {k + 1}: the studio has {count}")
        self.linkage_index = int(k)
        self.choice = LinkageIdentity.of(self.result.linkages[k])
        self.notice = None

    def select_best(self) -> None:
        """Show the best linkage and follow the best from now on.

        Examples
        --------
        >>> m = StudioModel()   # the paper's Example 1
        >>> m.select_linkage(3); m.select_best(); m.linkage_index, m.choice
        (0, None)
        """
        self.linkage_index = 0
        self.choice = None
        self.notice = None

    def _size(self) -> float:
        z = np.array([complex(p[0], p[1]) for p in self.positions], dtype=complex)
        return float(np.sqrt(np.mean(np.abs(z - z.mean()) ** 2))) if len(z) > 1 else 1.0

    # -- synthesis -----------------------------------------------------------------
    def update(self) -> None:
        """Re-synthesize the edited problem and find the chosen linkage in the new result.

        A refused problem leaves :attr:`result` None and says why in
        :attr:`message`; a chosen linkage that is gone falls back to the best,
        with a :attr:`notice`.

        Examples
        --------
        >>> m = StudioModel()   # the paper's Example 1
        >>> m.positions[3][:2] = [-2.2, -2.0]; m.update()
        >>> m.result.problem.positions[3].x, m.timing["synthesis"] > 0
        (-2.2, True)
        """
        t0 = time.perf_counter()
        problem = self.problem
        try:
            self.result = synthesize(problem)
            self.message = None
            if not self.result.linkages:
                last = self.result.notes[-1] if self.result.notes else ""
                self.message = last if last.startswith("no linkage") else "no linkage"
        except LinkageLabError as exc:
            self.result, self.message = None, studio_message(exc, problem)
        except (ValueError, ArithmeticError, np.linalg.LinAlgError) as exc:  # degenerate positions while dragging
            self.result, self.message = None, f"synthesis failed ({type(exc).__name__}: {exc})"
        self.linkage_index = 0
        self.notice = None
        if self.choice is not None and self.result is not None and self.result.linkages:
            k = find_linkage(self.result.linkages, self.choice, self._size())
            if k is None:
                self.notice = "the chosen linkage is gone after this edit: showing the best"
                self.choice = None
            else:
                self.linkage_index = k
                self.choice = LinkageIdentity.of(self.result.linkages[k])
        self.timing = {"synthesis": time.perf_counter() - t0}
        self.updates += 1
