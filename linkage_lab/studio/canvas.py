"""The studio's canvas: its mouse and keyboard, turned into the studio's edits by the chosen tool.

:class:`StudioCanvas` is the studio's drawing (:class:`~.drawing.StudioDrawing`)
with its events: a click does what the chosen tool (:data:`TOOLS`) says, a
drag moves or turns a position or moves the fixed-pivot star and ends on
mouse-up anywhere (also where the mouse leaves the canvas), Ctrl+Z / Ctrl+Y
undo and redo, Delete removes the selected position, Escape drops the first
click of a two-click tool.

Examples
--------
>>> import matplotlib; matplotlib.use("Agg")
>>> from linkage_lab.studio import Studio
>>> studio = Studio(ui=False)
>>> studio.tool = "crank"; studio.status
'click the input fixed pivot, then the input moving pivot at position 1 (crank MIC)'
"""

from __future__ import annotations

import time

import numpy as np

from .drawing import StudioDrawing

__all__ = ["TOOLS", "StudioCanvas"]

#: What a click on the canvas does, and the hint for its next click.
TOOLS = {
    "move": "drag a position, a pose's round handle or the fixed-pivot star",
    "add": "click to add a path point",
    "remove": "click a position to remove it",
    "point/pose": "click a position to switch point / pose",
    "fixed pivot": "click where the input link's fixed pivot must be (MIC)",
    "crank": "click the input fixed pivot, then the input moving pivot at position 1 (crank MIC)",
    "coupler": "click the input moving pivot at position 1 (coupler MIC)",
    "pivot line": "click two points of the line the pivots must lie on (MOC)",
    "pivot point": "click where the pivots must be (MOC)",
}
_SECOND_CLICK = {"crank": "now click the input moving pivot at position 1",
                 "pivot line": "now click a second point of the line"}


class StudioCanvas(StudioDrawing):
    """The studio's figure and its canvas events.

    Parameters
    ----------
    studio : Studio
        The studio the events edit.
    figsize : (float, float)
        Figure size in inches.
    dpi : float or None
        Resolution (None: matplotlib's default).
    live_interval : float
        While dragging, re-synthesize at most once per this many seconds, and
        never for more than half the drag's time (the dragged item follows the
        mouse in between); releasing always re-synthesizes what is not yet shown.
    pick_radius : float
        How near (in pixels) a click must be to a position or handle.

    Attributes
    ----------
    drag : tuple or None
        What the mouse drags: ("move", i), ("turn", i) or ("pivot", None).

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> from matplotlib.backend_bases import MouseEvent
    >>> from linkage_lab.studio import Studio
    >>> studio = Studio(ui=False)
    >>> canvas = studio.view
    >>> x, y = studio.ax.transData.transform(studio.positions[3][:2])
    >>> canvas.figure.canvas.callbacks.process("button_press_event", MouseEvent(
    ...     "button_press_event", canvas.figure.canvas, x, y, button=1))
    >>> canvas.drag
    ('move', 3)
    """

    def __init__(self, studio, figsize=(5.2, 5.2), dpi=None, live_interval: float = 0.03, pick_radius: float = 10.0):
        super().__init__(studio, figsize, dpi)
        self.live_interval = float(live_interval)
        self.pick_radius = float(pick_radius)
        self.drag = None
        self._last_update = 0.0
        self._update_seconds = 0.0  # how long the last live update took
        self._stale = False  # the drag moved something the last update has not synthesized
        self._moved = False  # the drag moved something at all
        canvas = self.figure.canvas
        if canvas.manager is not None and canvas.manager.key_press_handler_id is not None:
            # matplotlib's own keys (backspace = back, l = log scale, ...) would fight the studio's
            canvas.mpl_disconnect(canvas.manager.key_press_handler_id)
        canvas.mpl_connect("button_press_event", self._on_press)
        canvas.mpl_connect("motion_notify_event", self._on_motion)
        canvas.mpl_connect("button_release_event", self._on_release)
        canvas.mpl_connect("figure_leave_event", self._on_leave)
        canvas.mpl_connect("key_press_event", self._on_key)

    # -- where things are on the canvas ------------------------------------------------
    def canvas_fraction(self, x: float, y: float) -> tuple[float, float]:
        """Where the data point (x, y) is on the canvas, as fractions of its width and height from the top left.

        Parameters
        ----------
        x, y : float
            A point in data coordinates.

        Returns
        -------
        (float, float)
            Fractions of the figure's width from the left and height from the top.

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> from linkage_lab.studio import Studio
        >>> canvas = Studio(ui=False).view
        >>> fx, fy = canvas.canvas_fraction(*canvas.ax.get_xlim()[:1], canvas.ax.get_ylim()[1])
        >>> bool(0 < fx < 0.2 and 0 < fy < 0.1)   # the top left corner of the axes
        True
        """
        self.ax.apply_aspect()  # the axes box of equal aspect, even before the first draw
        dx, dy = self.ax.transData.transform((x, y))
        bbox = self.figure.bbox
        return float(dx / bbox.width), float(1 - dy / bbox.height)

    def _pixels(self, pts) -> np.ndarray:
        pts = np.asarray(pts, dtype=complex).reshape(-1)
        if pts.size == 0:
            return np.zeros((0, 2))
        return self.ax.transData.transform(np.column_stack([pts.real, pts.imag]))

    def _nearest(self, event, pts) -> int | None:
        px = self._pixels(pts)
        if len(px) == 0:
            return None
        d = np.hypot(px[:, 0] - event.x, px[:, 1] - event.y)
        k = int(np.argmin(d))
        return k if d[k] <= self.pick_radius else None

    def _busy_toolbar(self) -> bool:
        toolbar = self.figure.canvas.toolbar
        return toolbar is not None and bool(toolbar.mode)

    def _on_press(self, event) -> None:
        if event.inaxes is not self.ax or event.xdata is None or self._busy_toolbar():
            return
        s = self.studio
        here = complex(event.xdata, event.ydata)
        z = [complex(p[0], p[1]) for p in s.positions]
        tool = s.tool
        if tool == "move":
            poses = [i for i, p in enumerate(s.positions) if p[2] is not None]
            tips = [z[i] + self.frame_size * np.exp(1j * s.positions[i][2]) for i in poses]
            k, h = self._nearest(event, z), self._nearest(event, tips)
            if h is not None and (k is None or abs(tips[h] - here) < abs(z[k] - here)):
                self.drag = ("turn", poses[h])
            elif k is not None:
                self.drag = ("move", k)
            elif s.mixed.fixed_pivot is not None and self._nearest(event, [complex(*s.mixed.fixed_pivot)]) is not None:
                self.drag = ("pivot", None)
            if self.drag is not None:
                s.record()  # the whole drag is one undo step
                self._moved = False
                if self.drag[1] is not None:
                    s.selected = self.drag[1]
                    s.refresh(resynthesized=False)
            return
        k = self._nearest(event, z)
        if tool == "add":
            s.add_position(here.real, here.imag)
        elif tool == "remove" and k is not None:
            s.remove_position(k)
        elif tool == "point/pose" and k is not None:
            s.toggle_pose(k)
        elif tool == "fixed pivot":
            s.set_fixed_pivot(here.real, here.imag)
        elif tool == "coupler":
            s.guard(lambda: s.set_coupler_by_point(here))
        elif tool == "pivot point":
            s.guard(lambda: s.add_motion_constraint(f"{s.constraint_pivot}_pivot_at", [here], s.applies_to))
        elif tool in _SECOND_CLICK:
            if self.first_click is None:
                self.first_click = here
                s.status = _SECOND_CLICK[tool]
                s.refresh(resynthesized=False)
                return
            start, self.first_click = self.first_click, None
            if abs(here - start) <= 1e-12 * max(abs(here), 1.0):
                return
            if tool == "crank":
                s.guard(lambda: s.set_crank_by_points(start, here))
            else:
                s.guard(lambda: s.add_motion_constraint(f"{s.constraint_pivot}_pivot_on_line", [start, here],
                                                        s.applies_to))

    def _apply_drag(self, event) -> None:
        s = self.studio
        kind, i = self.drag
        here = complex(event.xdata, event.ydata)
        before = (s.positions[i][:] if i is not None else None, s.mixed)
        if kind == "move":
            s.positions[i][:2] = [here.real, here.imag]
        elif kind == "turn":
            p = s.positions[i]
            d = here - complex(p[0], p[1])
            if abs(d) > 0:
                p[2] = float(np.angle(d))
        else:
            from dataclasses import replace

            s.mixed = replace(s.mixed, fixed_pivot=(here.real, here.imag))
        changed = before != (s.positions[i][:] if i is not None else None, s.mixed)
        self._stale = self._stale or changed
        self._moved = self._moved or changed

    def _on_motion(self, event) -> None:
        if self.drag is None:
            return
        if event.buttons is not None and not event.buttons:  # released where the canvas could not see it
            self.end_drag()
            return
        if event.inaxes is not self.ax or event.xdata is None:
            return
        self._apply_drag(event)
        # at most one live update per live_interval, and never more than half the time in them:
        # the mouse events that queue up meanwhile then only move the dragged item
        if time.perf_counter() - self._last_update >= max(self.live_interval, self._update_seconds):
            self._resynthesize()
        else:  # keep up with the mouse; the next update re-synthesizes
            self.draw_positions()
            self.draw_constraints()
            self.show()

    def _on_release(self, event) -> None:
        if self.drag is None:
            return
        if event.inaxes is self.ax and event.xdata is not None:
            self._apply_drag(event)
        self.end_drag()

    def _on_leave(self, event) -> None:
        # the canvas sees no mouse-up outside itself: leaving it ends the drag where the mouse left
        if self.drag is not None:
            self.end_drag()

    def _resynthesize(self) -> None:
        start = time.perf_counter()
        self.studio.update(panel_later=True)  # the frame first: the panel follows when the browser has drawn it
        self._stale = False
        self._last_update = time.perf_counter()
        self._update_seconds = self._last_update - start

    def end_drag(self) -> None:
        """Finish a drag: re-synthesize, unless the last live update already showed where it ended.

        A drag that moved nothing (a click of the move tool) leaves no undo step.

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> from matplotlib.backend_bases import MouseButton, MouseEvent
        >>> from linkage_lab.studio import Studio
        >>> studio = Studio(ui=False)
        >>> canvas, fc = studio.view, studio.figure.canvas
        >>> x, y = studio.ax.transData.transform(studio.positions[3][:2])
        >>> before = studio.updates
        >>> fc.callbacks.process("button_press_event", MouseEvent("button_press_event", fc, x, y, button=1))
        >>> fc.callbacks.process("motion_notify_event", MouseEvent("motion_notify_event", fc, x, y + 8,
        ...                                                        buttons=[MouseButton.LEFT]))
        >>> canvas.end_drag()   # the move's live update showed where the drag ended: no second synthesis
        >>> canvas.drag, studio.updates - before, studio.can_undo
        (None, 1, True)
        """
        self.drag = None
        if not self._moved:  # a click without a move: no edit, no undo step
            self.studio.discard_record()
        if self._stale:
            self._resynthesize()

    def _on_key(self, event) -> None:
        key = (event.key or "").lower()
        s = self.studio
        if key in ("ctrl+z", "cmd+z"):
            s.undo()
        elif key in ("ctrl+y", "ctrl+shift+z", "cmd+shift+z"):
            s.redo()
        elif key in ("delete", "backspace"):
            s.remove_selected()
        elif key == "escape" and self.first_click is not None:
            self.first_click = None
            s.status = TOOLS[s.tool]
            s.refresh(resynthesized=False)
