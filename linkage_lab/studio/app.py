"""The live design studio: the model, its canvas and its panel as one object.

:class:`Studio` is a :class:`~.model.StudioModel` (the problem, its synthesis,
the chosen linkage, undo and redo) drawn by a :class:`~.canvas.StudioCanvas`
and, with ``ui=True``, edited through a :class:`~.panel.StudioPanel` of
ipywidgets beside the canvas. Every editing method is public, so the studio
can be driven from code and tests without a browser.

Examples
--------
>>> import matplotlib; matplotlib.use("Agg")
>>> from linkage_lab.studio import Studio
>>> studio = Studio(ui=False)          # the paper's Example 1, no controls
>>> len(studio.problem.positions), studio.message is None
(12, True)
>>> studio.set_fixed_pivot(0.5, 3.0)
>>> studio.problem.mixed_constraints.fixed_pivot
(0.5, 3.0)
>>> studio.undo(); studio.problem.mixed_constraints.fixed_pivot is None
True
"""

from __future__ import annotations

import asyncio
import time

import numpy as np

from ..errors import LinkageLabError
from .canvas import TOOLS, StudioCanvas
from .model import StudioModel, studio_message

__all__ = ["PANEL_DELAY", "Studio", "studio"]

#: Seconds between a drag's canvas frame and the panel catching up with it (in a kernel). The browser
#: draws a frame 10-25 ms after it arrives (it first encodes the previous one, then decodes and copies
#: the new one); the panel's ten or so widget messages, sent after that, no longer hold it up, and
#: 50 ms is still well under the 0.1 s at which a person sees two parts of a picture change apart.
PANEL_DELAY = 0.05


class Studio(StudioModel):
    """The live design studio over one editable problem.

    Parameters
    ----------
    problem : Problem, dict, str or path, optional
        The problem to start from; by default the paper's Example 1.
    ui : bool
        Build the ipywidgets panel (needs ipywidgets). With ``ui=False`` the
        studio is only the figure and the editing methods.
    figsize, dpi, live_interval, pick_radius
        Of the canvas (:class:`~.canvas.StudioCanvas`).

    Attributes
    ----------
    view : StudioCanvas
        The figure (``view.figure``) and its events.
    panel : StudioPanel or None
        The controls, with ``ui=True``.
    phase : float or None
        Where the shown linkage is drawn on its circuit (loop parameter), None
        for the configuration nearest to position 1.
    status : str
        The hint for the next click of the chosen tool.
    path : str or None
        The file the problem came from, if any (the panel's load and save default).
    timing : dict
        Seconds spent in the last update: ``synthesis``, ``draw`` (canvas, frame sent), ``panel``
        (its last update: after the frame, and :data:`PANEL_DELAY` later in a drag) and ``cpu``
        (the process's CPU time for the update up to the frame, with the panel where it is updated
        at once; a busy machine inflates it less than the wall times).

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> studio = Studio(ui=False)
    >>> studio.select_linkage(1); studio.set_phase(0.25)
    >>> conf = studio.configuration(0.25)
    >>> x, y = studio.artists["links"].get_data()      # the input link drawn at that phase
    >>> complex(x[1], y[1]) == conf["moving"][0]
    True
    >>> studio.tool = "pivot line"; studio.status
    'click two points of the line the pivots must lie on (MOC)'
    """

    def __init__(self, problem=None, *, ui: bool = True, figsize=(5.2, 5.2), dpi=None,
                 live_interval: float = 0.03, pick_radius: float = 10.0):
        self.view = None
        self.panel = None
        self.phase: float | None = None
        self._tool = "move"
        self.status = TOOLS["move"]
        self.constraint_pivot = "fixed"
        self.applies_to = "both"
        self.error: str | None = None
        self.path = problem if isinstance(problem, str) else None
        self._panel_due = None  # the panel's pending catch-up (asyncio.TimerHandle) after a drag's frame
        super().__init__(problem)
        self.view = StudioCanvas(self, figsize, dpi, live_interval, pick_radius)
        if ui:
            self._build_panel()
        self.view.fit(draw=False)
        self.refresh()
        self.view.fit()

    def _build_panel(self) -> None:
        from .panel import StudioPanel

        self.panel = StudioPanel(self)

    # -- the parts -------------------------------------------------------------------
    @property
    def figure(self):
        return self.view.figure

    @property
    def ax(self):
        return self.view.ax

    @property
    def artists(self) -> dict:
        return self.view.artists

    @property
    def frame_size(self) -> float:
        return self.view.frame_size

    @property
    def widget(self):
        """The studio's controls and canvas as one ipywidgets box."""
        if self.panel is None:
            self._build_panel()
            self.panel.sync()
        return self.panel.box

    def _ipython_display_(self):
        from IPython.display import display

        display(self.widget)

    @property
    def tool(self) -> str:
        """What a click on the canvas does: one of :data:`~.canvas.TOOLS`."""
        return self._tool

    @tool.setter
    def tool(self, name: str) -> None:
        if name not in TOOLS:
            raise ValueError(f"tool {name!r} is not one of {', '.join(TOOLS)}")
        self._tool = name
        self.status = TOOLS[name]
        if self.view is not None:
            self.view.first_click = None
            self.refresh(resynthesized=False)

    # -- updates -----------------------------------------------------------------------
    def update(self, panel_later: bool = False) -> None:
        """Re-synthesize the edited problem, then redraw and bring the panel up to date.

        Parameters
        ----------
        panel_later : bool
            Send the canvas's frame now and update the panel :data:`PANEL_DELAY`
            later (as a drag does, see :meth:`sync_panel`).

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> studio = Studio(ui=False)
        >>> studio.positions[3][:2] = [-2.2, -2.0]; studio.update()
        >>> studio.result.problem.positions[3].x, sorted(studio.timing)
        (-2.2, ['cpu', 'draw', 'panel', 'synthesis'])
        """
        cpu = time.process_time()
        super().update()
        self.phase = None
        self.error = None
        self.refresh(panel_later=panel_later)
        self.timing["cpu"] = time.process_time() - cpu

    def refresh(self, resynthesized: bool = True, panel_later: bool = False) -> None:
        """Redraw the canvas, send its frame and bring the panel up to date (no re-synthesis).

        Parameters
        ----------
        resynthesized : bool
            Whether the result changed (redraw the linkage too) or only the
            positions, constraints and hints.
        panel_later : bool
            Update the panel :data:`PANEL_DELAY` after the frame (:meth:`sync_panel`).

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> studio = Studio(ui=False)
        >>> studio.positions[0][:2] = [0.4, -1.2]; studio.refresh(resynthesized=False)
        >>> x, y = studio.artists["points"].get_data(); float(x[0]), float(y[0])
        (0.4, -1.2)
        """
        if self.view is None:
            return
        t0 = time.perf_counter()
        if resynthesized:
            self.view.draw_all()
        else:
            self.view.draw_positions()
            self.view.draw_constraints()
        self.view.show()
        self.timing = {**self.timing, "draw": time.perf_counter() - t0, "panel": 0.0}
        if self.panel is not None:
            self.sync_panel(later=panel_later)

    def sync_panel(self, later: bool = False) -> None:
        """Bring the panel up to date with the studio, at once or :data:`PANEL_DELAY` from now.

        ``later`` is for drags: the canvas's frame goes to the browser first,
        and the panel follows once the browser has drawn it (in a kernel,
        whose asyncio loop runs the catch-up; without a running loop, as in a
        script, at once). Several requests within the delay make one update,
        so a fast drag updates the panel at most once per :data:`PANEL_DELAY`;
        an update at once supersedes a pending one.

        Parameters
        ----------
        later : bool
            Update :data:`PANEL_DELAY` from now (where an asyncio loop runs).

        Examples
        --------
        >>> import asyncio, matplotlib; matplotlib.use("Agg")
        >>> studio = Studio()
        >>> async def drag():
        ...     studio.positions[3][:2] = [-2.2, -2.0]; studio.update(panel_later=True)
        ...     before = studio.panel.solution.value == studio.panel.solution_html()
        ...     await asyncio.sleep(2 * PANEL_DELAY)
        ...     return before, studio.panel.solution.value == studio.panel.solution_html()
        >>> import threading   # a loop of its own in a thread of its own (one may run in this one)
        >>> out = []; t = threading.Thread(target=lambda: out.append(asyncio.run(drag()))); t.start(); t.join()
        >>> out   # the panel follows the frame
        [(False, True)]
        """
        if self.panel is None:
            return
        if later:
            try:
                loop = asyncio.get_running_loop()
            except RuntimeError:  # no loop runs (a script, a test): nothing could run a later update
                loop = None
            if loop is not None:
                if self._panel_due is None:
                    self._panel_due = loop.call_later(PANEL_DELAY, self.sync_panel)
                return
        if self._panel_due is not None:
            self._panel_due.cancel()
            self._panel_due = None
        t0 = time.perf_counter()
        self.panel.sync()
        self.timing = {**self.timing, "panel": time.perf_counter() - t0}

    def guard(self, action) -> bool:
        """Run an edit; a refused one (bad input) leaves the studio as it was and says why in :attr:`error`.

        Parameters
        ----------
        action : callable
            The edit, called without arguments (a click's tool action).

        Returns
        -------
        bool
            True when the edit was made; False when the package refused it
            (:class:`~linkage_lab.errors.LinkageLabError`), the message in the
            studio's words (:func:`~.model.studio_message`) in :attr:`error`.

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> studio = Studio(ui=False)
        >>> studio.guard(lambda: studio.set_crank_by_points(1j, 1j)), studio.error
        (False, 'the crank has zero length: click two different points')
        """
        try:
            action()
            return True
        except LinkageLabError as exc:
            self.error = studio_message(exc, self.problem)
            self.refresh(resynthesized=False)
            return False

    def select_linkage(self, k: int) -> None:
        """Show linkage ``k`` of the ranked list; the choice is kept by its geometry through later edits.

        Parameters
        ----------
        k : int
            Index into ``result.linkages`` (0: the best).

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> studio = Studio(ui=False)
        >>> studio.select_linkage(2); studio.linkage is studio.result.linkages[2]
        True
        """
        super().select_linkage(k)
        self.phase = None
        self.refresh()

    def select_best(self) -> None:
        """Show the best linkage, and the best after every later edit.

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> studio = Studio(ui=False)
        >>> studio.select_linkage(2); studio.select_best()
        >>> studio.linkage_index, studio.choice is None
        (0, True)
        """
        super().select_best()
        self.phase = None
        self.refresh()

    def fit_view(self, draw: bool = True) -> None:
        """Fit the view to the positions, the constraints and the shown linkage through its whole motion.

        Parameters
        ----------
        draw : bool
            Redraw the axes and send the frame (False: only set the limits).

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> studio = Studio(ui=False)
        >>> _ = studio.ax.set_xlim(0, 1); studio.fit_view()
        >>> x0, x1 = studio.ax.get_xlim(); bool(x0 < -2.8 and x1 > 1.9)   # every position in view
        True
        """
        self.view.fit(draw)

    def savefig(self, path, **kw) -> None:
        """Save the figure as shown, with the title the panel shows (:meth:`~.drawing.StudioDrawing.savefig`).

        Parameters
        ----------
        path : str or path-like
            The file; its extension chooses the format (any matplotlib writes).
        **kw
            ``Figure.savefig``'s keywords (``dpi``, ...).

        Examples
        --------
        >>> import matplotlib, os, tempfile; matplotlib.use("Agg")
        >>> studio = Studio(ui=False)
        >>> path = os.path.join(tempfile.mkdtemp(), "studio.png")
        >>> studio.savefig(path, dpi=40); os.path.getsize(path) > 1000
        True
        """
        self.view.savefig(path, **kw)

    def save(self, path) -> None:
        """Save the edited problem as JSON (the README's problem format) on the kernel's machine.

        Parameters
        ----------
        path : str or path-like
            The file to write.

        Examples
        --------
        >>> import matplotlib, os, tempfile; matplotlib.use("Agg")
        >>> from linkage_lab import load_problem
        >>> studio = Studio(ui=False)
        >>> studio.remove_position(0)
        >>> path = os.path.join(tempfile.mkdtemp(), "edited.json")
        >>> studio.save(path); len(load_problem(path).positions)
        11
        """
        from ..io import save_problem

        save_problem(self.problem, path)

    def load(self, source) -> None:
        """Load a problem (file, dict, JSON bytes or Problem), re-synthesize and fit the view; one undo step.

        Parameters
        ----------
        source : str, path-like, dict, bytes or Problem
            A problem file in the README's JSON format (its path, its parsed
            dict or its bytes, as uploaded) or a :class:`~linkage_lab.problem.Problem`.
            A path becomes :attr:`path`.

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> studio = Studio(ui=False)
        >>> studio.load(b'{"positions": [{"x": 0, "y": 0}, {"x": 1, "y": 0}, {"x": 1, "y": 1}]}')
        >>> len(studio.positions), studio.result is None
        (3, True)
        """
        super().load(source)
        if isinstance(source, str):
            self.path = source
        if self.view is not None:
            self.view.fit()

    # -- motion ------------------------------------------------------------------------
    def phase_parameter(self) -> float:
        """The loop parameter the shown linkage is drawn at.

        Returns
        -------
        float
            :attr:`phase`, or with it None the loop parameter nearest to
            position 1 (the first of the linkage's error parameters).

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> studio = Studio(ui=False)
        >>> bool(studio.phase_parameter() == studio.linkage.errors.parameters[0])
        True
        >>> studio.set_phase(0.25); studio.phase_parameter()
        0.25
        """
        return self.linkage.errors.parameters[0] if self.phase is None else self.phase

    def set_phase(self, s: float | None) -> None:
        """Place the shown linkage at loop parameter ``s`` in [0, 1) of its circuit (None: nearest position 1).

        Parameters
        ----------
        s : float or None
            The loop parameter (taken modulo 1); None for the configuration
            nearest to position 1.

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> studio = Studio(ui=False)
        >>> studio.set_phase(1.5); studio.phase
        0.5
        """
        self.phase = None if s is None else float(s) % 1.0
        if self.linkage is not None:
            self.view.draw_linkage()
            self.view.show()
        if self.panel is not None:
            self.panel.sync_motion()

    def configuration(self, s: float) -> dict:
        """Pivots, coupler point, coupler angle and crank angle φ of the shown linkage at loop parameter ``s``.

        Parameters
        ----------
        s : float
            Loop parameter of the shown linkage's circuit.

        Returns
        -------
        dict
            ``fixed`` and ``moving``: (input, output) pivots as complex (None
            for a prismatic joint's missing one); ``point``: the coupler point;
            ``angle``: the coupler's angle; ``crank``: the input link's
            direction φ (radians), all at ``s``.

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> studio = Studio(ui=False)
        >>> conf = studio.configuration(0.3)
        >>> (f1, _), (m1, _) = conf["fixed"], conf["moving"]
        >>> bool(abs(m1 - f1 - abs(m1 - f1) * np.exp(1j * conf["crank"])) < 1e-9)   # A = A0 + l e^{jφ}
        True
        """
        lk = self.linkage
        circuit = lk.fourbar.circuits()[lk.circuit]
        phi, sign = circuit.parameters(np.array([s]))
        conf = lk.fourbar.pivots(phi, sign)
        first = lambda v: None if v is None else complex(np.atleast_1d(v)[0])
        return {"fixed": tuple(first(v) for v in conf["fixed"]), "moving": tuple(first(v) for v in conf["moving"]),
                "point": first(conf["point"]), "angle": float(np.atleast_1d(conf["angle"])[0]),
                "crank": float(np.atleast_1d(phi)[0])}

    # -- for driving the canvas from a browser ----------------------------------------
    def canvas_fraction(self, x: float, y: float) -> tuple[float, float]:
        """Where the data point (x, y) is on the canvas, as fractions of its width and height from the top left.

        Parameters
        ----------
        x, y : float
            A point in data coordinates.

        Returns
        -------
        (float, float)
            Its fractions of the canvas's width (from the left) and height
            (from the top), as a browser places the mouse.

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> studio = Studio(ui=False)
        >>> fx, fy = studio.canvas_fraction(*studio.positions[0][:2]); bool(0 < fx < 1 and 0 < fy < 1)
        True
        """
        return self.view.canvas_fraction(x, y)

    def handle_fractions(self) -> dict:
        """Canvas fractions of every position and pose handle (for driving the canvas from a browser).

        Returns
        -------
        dict
            ``positions``: a list of (x, y) fractions (:meth:`canvas_fraction`),
            one a position; ``handles``: position index -> the fractions of that
            pose's round handle.

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> studio = Studio(ui=False)
        >>> out = studio.handle_fractions()
        >>> len(out["positions"]), sorted(out["handles"])   # Example 1: poses at positions 3, 6, 9, 10, 12
        (12, [2, 5, 8, 9, 11])
        """
        out = {"positions": [self.canvas_fraction(p[0], p[1]) for p in self.positions], "handles": {}}
        for i, p in enumerate(self.positions):
            if p[2] is not None:
                tip = complex(p[0], p[1]) + self.frame_size * np.exp(1j * p[2])
                out["handles"][i] = self.canvas_fraction(tip.real, tip.imag)
        return out


def studio(problem=None, **kw) -> Studio:
    """Build a :class:`Studio` (shorthand for notebooks: ``studio("problem.json")``).

    Parameters
    ----------
    problem : Problem, dict, str or path, optional
        The problem to start from; by default the paper's Example 1.
    kw
        :class:`Studio`'s keywords (``ui``, ``figsize``, ...).

    Returns
    -------
    Studio

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> studio({"positions": [{"x": 0, "y": 0}, {"x": 1, "y": 0}, {"x": 1, "y": 1}]}, ui=False).result is None
    True
    """
    return Studio(problem, **kw)
