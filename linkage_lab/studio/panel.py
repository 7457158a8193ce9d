"""The studio's controls: tools, history, the linkage list, motion, constraints, files and status.

:class:`StudioPanel` builds the ipywidgets around a studio's canvas: the tool
buttons and the status line (the refusal, a notice, the hint for the next
click) above the canvas, and beside it the chosen linkage (list, "best"
button, play and the motion slider, whose value is the crank angle), the selected pose's
angle in degrees, the chosen linkage's errors with its defects, transmission
angle and score, the constraints in force each with its own remove button, the
dyads (the solution and the dyads as HTML: :mod:`.report`), and the files (upload and download of the problem and of the result,
load and save on the kernel's machine).

ipywidgets is the ``lab`` extra; it is imported only here.
"""

from __future__ import annotations

import base64
import html
import json
import math
from pathlib import Path

import numpy as np

from ..circuits import frac
from ..errors import LinkageLabError
from ..metrics import wrap_angle
from .canvas import TOOLS
from .constraints import APPLIES_TO, supports_applies_to
from .report import dyad_table_html, solution_html

__all__ = ["STEPS", "StudioPanel", "crank_steps", "data_link"]

STEPS = 120  # motion slider steps over one loop of the circuit


def _require_widgets():
    try:
        import ipywidgets
    except ImportError:  # pragma: no cover - depends on the environment
        raise ImportError("the design studio's controls need ipywidgets (and ipympl for the live canvas): "
                          "pip install 'linkage-lab[lab]'") from None
    return ipywidgets


def data_link(data: bytes, filename: str, label: str, mime: str = "application/json") -> str:
    """An HTML link that downloads ``data`` as ``filename`` in the browser (Voila and JupyterLab).

    Parameters
    ----------
    data : bytes
        The file's content (carried in the link as a base64 ``data:`` URL).
    filename : str
        The name the browser saves it under.
    label : str
        The link's text.
    mime : str
        The content's media type.

    Returns
    -------
    str
        An ``<a download>`` element of class ``lls-download``.

    Examples
    --------
    >>> data_link(b"{}", "p.json", "problem")
    '<a download="p.json" href="data:application/json;base64,e30=" class="lls-download">problem</a>'
    """
    encoded = base64.b64encode(data).decode("ascii")
    return (f'<a download="{html.escape(filename)}" href="data:{mime};base64,{encoded}" '
            f'class="lls-download">{html.escape(label)}</a>')


class StudioPanel:
    """The ipywidgets of a studio; :attr:`box` holds them and the canvas.

    Parameters
    ----------
    studio : Studio
        The studio the controls show and edit (its canvas goes into :attr:`box`).

    Attributes
    ----------
    box : ipywidgets.VBox
        The tool buttons, the row of MOC settings, history and view, the status
        line, and the canvas with the side panel beside it (below it where the
        page is too narrow for both).
    tool_buttons, linkage_picker, phase_slider, angle_slider, play
        The controls (ipywidgets); the motion slider's value is the crank angle
        in degrees (:func:`crank_steps`).

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> from linkage_lab.studio import Studio
    >>> panel = Studio().panel
    >>> panel.linkage_picker.value, panel.phase_slider.label == panel.phase_slider.options[0][0]
    (0, True)
    >>> panel.tool_buttons.value = "add"; panel.studio.tool
    'add'
    """

    def __init__(self, studio):
        w = self.w = _require_widgets()
        self.studio = s = studio
        self._syncing = False
        self._constraint_rows: list | None = None  # what the constraint list shows; None: not yet built
        self._problem_json = None
        self.tool_buttons = w.ToggleButtons(options=list(TOOLS), value=s.tool, description="",
                                            tooltips=list(TOOLS.values()),
                                            style={"button_width": "auto"})
        self.tool_buttons.observe(self._on_tool, names="value")
        self.pivot_kind = w.Dropdown(options=[("fixed pivots", "fixed"), ("moving pivots", "moving")],
                                     value=s.constraint_pivot, description="MOC on",
                                     layout=w.Layout(width="200px"), style={"description_width": "initial"})
        self.pivot_kind.observe(lambda c: setattr(s, "constraint_pivot", c["new"]), names="value")
        self.applies = w.Dropdown(options=[(f"{v} dyad{'s' if v == 'both' else ''}", v) for v in APPLIES_TO],
                                  value=s.applies_to, description="of", layout=w.Layout(width="150px"),
                                  style={"description_width": "initial"},
                                  disabled=not supports_applies_to(),
                                  tooltip="which dyads a new motion constraint restricts")
        self.applies.observe(lambda c: setattr(s, "applies_to", c["new"]), names="value")
        self.undo_button = w.Button(description="undo", icon="undo", tooltip="undo (Ctrl+Z on the canvas)",
                                    layout=w.Layout(width="80px"))
        self.redo_button = w.Button(description="redo", icon="redo", tooltip="redo (Ctrl+Y on the canvas)",
                                    layout=w.Layout(width="80px"))
        self.undo_button.on_click(lambda _: s.undo())
        self.redo_button.on_click(lambda _: s.redo())
        fit = w.Button(description="fit view", layout=w.Layout(width="80px"))
        fit.on_click(lambda _: s.fit_view())
        self.status = w.HTML(layout=w.Layout(min_height="22px"))
        self.status.add_class("lls-status")

        self.linkage_picker = w.Dropdown(options=[], description="linkage", style={"description_width": "initial"},
                                         layout=w.Layout(flex="1 1 auto", width="auto", min_width="0"))
        self.linkage_picker.observe(self._on_pick, names="value")
        self.best_button = w.Button(description="best", tooltip="show the best linkage, after every edit",
                                    layout=w.Layout(width="60px", flex="0 0 auto"))
        self.best_button.on_click(lambda _: s.select_best())
        self.play = w.Play(value=0, min=0, max=STEPS - 1, step=1, interval=60, description="play",
                           repeat=True, show_repeat=False,  # a circuit is a loop: play runs round it
                           layout=w.Layout(width="100px", flex="0 0 auto"))
        # the motion slider's steps are named by the crank angle they show (degrees); step 0 is position 1
        self.phase_slider = w.SelectionSlider(options=[("-", 0)], description="crank", readout=True,
                                              tooltip="the motion: the input crank's angle (°) from the x axis",
                                              style={"description_width": "initial"},
                                              layout=w.Layout(flex="1 1 auto", width="auto", min_width="0"))
        self.phase_slider.add_class("lls-motion")
        self._motion_key = None  # the linkage and start the slider's steps were named for
        w.jslink((self.play, "value"), (self.phase_slider, "index"))
        self.phase_slider.observe(self._on_phase, names="index")
        self.angle_slider = w.FloatSlider(value=0.0, min=-180.0, max=180.0, step=0.5, description="pose angle (°)",
                                          readout_format=".1f", continuous_update=True,
                                          style={"description_width": "initial"}, layout=w.Layout(width="100%"))
        self.angle_slider.observe(self._on_angle, names="value")
        self.solution = w.HTML()
        self.constraint_box = w.VBox()
        self.dyad_table = w.HTML()
        dyads = w.Accordion(children=[self.dyad_table], titles=("dyads",))
        dyads.selected_index = None

        self.upload = w.FileUpload(accept=".json", multiple=False, description="upload problem",
                                   layout=w.Layout(width="auto"))
        self.upload.observe(self._on_upload, names="value")
        self.problem_link = w.HTML()
        self.result_button = w.Button(description="prepare result (.json)", layout=w.Layout(width="170px"),
                                      tooltip="the synthesis result in the --json format, as a download link")
        self.result_button.on_click(lambda _: self.prepare_result())
        self.result_link = w.HTML()
        name = s.path or ""
        self.path_text = w.Text(value=name, description="file", placeholder="path on the kernel's machine",
                                layout=w.Layout(width="100%"))
        self.path_text.observe(lambda _: self._check_path(), names="value")
        self.load_button = w.Button(description="load", icon="folder-open")
        self.save_button = w.Button(description="save", icon="save")
        self.load_button.on_click(lambda _: self._file(lambda: s.load(self.path_text.value), "loaded"))
        self.save_button.on_click(lambda _: self._file(lambda: s.save(self.path_text.value), "saved"))
        self.file_status = w.HTML()
        self._check_path()
        files = w.VBox([w.HBox([self.upload, self.problem_link]), w.HBox([self.result_button, self.result_link]),
                        self.path_text, w.HBox([self.load_button, self.save_button]), self.file_status])

        canvas = s.figure.canvas
        side = w.VBox([w.HBox([self.linkage_picker, self.best_button]),
                       w.HBox([self.play, self.phase_slider]), self.angle_slider,
                       self.solution, w.HTML("<b>constraints</b>"), self.constraint_box, dyads, files],
                      layout=w.Layout(flex="1 1 310px", min_width="310px", max_width="520px"))
        if isinstance(canvas, w.DOMWidget):
            canvas.layout.flex = "0 0 auto"  # the canvas keeps its size; the panel takes the rest
            left = [canvas]
        else:
            left = []
        top = w.HBox([self.pivot_kind, self.applies, self.undo_button, self.redo_button, fit],
                     layout=w.Layout(flex_flow="row wrap"))
        self.box = w.VBox([self.tool_buttons, top, self.status,
                           # beside the canvas where there is room, else below it
                           w.HBox(left + [side], layout=w.Layout(align_items="flex-start", flex_flow="row wrap"))])
        self.box.add_class("linkage-studio")
        self.sync()

    # -- events ----------------------------------------------------------------------
    def _on_tool(self, change) -> None:
        if not self._syncing:
            self.studio.tool = change["new"]

    def _on_pick(self, change) -> None:
        if self._syncing or change["new"] is None:
            return
        self.studio.select_linkage(change["new"])

    def _on_phase(self, change) -> None:
        s = self.studio
        if self._syncing or s.linkage is None or change["new"] is None:
            return
        s.set_phase(s.linkage.errors.parameters[0] + change["new"] / STEPS)

    def _on_angle(self, change) -> None:
        s = self.studio
        if self._syncing or s.selected is None:
            return
        p = s.positions[s.selected]
        new = math.radians(change["new"])
        # the browser snaps the slider to its step and sends that back: a change within
        # half a step is that echo, not the user's, and must not alter the pose
        if p[2] is not None and abs(math.degrees(float(wrap_angle(new - p[2])))) > self.angle_slider.step / 2 + 1e-9:
            s.turn_pose(s.selected, new)

    def _on_upload(self, change) -> None:
        files = change["new"]
        if not files:
            return
        item = files[0]
        content = bytes(item["content"])
        self._file(lambda: self.studio.load(content), f"uploaded {item['name']}:")

    def _file(self, action, done: str) -> None:
        try:
            action()
            shown = self.path_text.value if done in ("loaded", "saved") else ""
            self.file_status.value = f"<span class='lls-file'>{html.escape(done)} {html.escape(shown)}</span>"
        except (OSError, LinkageLabError) as exc:
            self.file_status.value = f"<span class='lls-file' style='color:#c00'>{html.escape(str(exc))}</span>"
        self._check_path()

    def _check_path(self) -> None:
        name = self.path_text.value.strip()
        self.load_button.disabled = not (name and Path(name).is_file())
        self.load_button.tooltip = "load this file" if not self.load_button.disabled else "no such file on the kernel's machine"
        self.save_button.disabled = not name

    def prepare_result(self) -> None:
        """Put the synthesis result (``--json`` format) behind a download link (:func:`data_link`).

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> from linkage_lab.studio import Studio
        >>> panel = Studio().panel
        >>> panel.prepare_result(); panel.result_link.value.startswith('<a download="example_1-result.json"')
        True
        """
        s = self.studio
        if s.result is None:
            self.result_link.value = "<span style='color:#c00'>refused: no result</span>"
            return
        data = json.dumps(s.result.to_dict(), indent=1).encode()
        self.result_link.value = data_link(data, f"{self._stem()}-result.json", "download result")

    def _stem(self) -> str:
        return (self.studio.name or "studio").replace(" ", "_").lower()

    # -- what the panel shows --------------------------------------------------------
    def sync(self) -> None:
        """Bring every control up to date with the studio.

        The linkage list, the history buttons, the pose angle, the solution,
        the dyads, the status line, the constraints (rebuilt only when they
        changed), the problem's download link and the motion slider.

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> from linkage_lab.studio import Studio
        >>> panel = Studio().panel
        >>> panel.studio.select_linkage(2)   # the studio syncs its panel after each change
        >>> panel.linkage_picker.value, panel.undo_button.disabled
        (2, True)
        >>> panel.studio.remove_position(0); panel.undo_button.disabled, len(panel.linkage_picker.options) > 0
        (False, True)
        """
        s, w = self.studio, self.w
        self._syncing = True
        try:
            if self.tool_buttons.value != s.tool:
                self.tool_buttons.value = s.tool
            result = s.result
            if result is None or not result.linkages:
                self.linkage_picker.options = []
                self.linkage_picker.disabled = True
            else:
                self.linkage_picker.options = [(self.label(k), k) for k in range(len(result.linkages))]
                self.linkage_picker.value = s.linkage_index
                self.linkage_picker.disabled = False
            self.best_button.disabled = s.choice is None
            self.undo_button.disabled = not s.can_undo
            self.redo_button.disabled = not s.can_redo
            i = s.selected
            if i is not None and i < len(s.positions) and s.positions[i][2] is not None:
                self.angle_slider.value = math.degrees(float(wrap_angle(s.positions[i][2])))
                self.angle_slider.disabled = False
                self.angle_slider.description = f"pose {i + 1} angle (°)"
            else:
                self.angle_slider.disabled = True
                self.angle_slider.description = "pose angle (°)"
            self.solution.value = self.solution_html()
            self.dyad_table.value = self.dyad_table_html()
            self.status.value = self.status_html()
            rows = s.constraints()
            if self._constraint_rows is None or [t for _, t in rows] != [t for _, t in self._constraint_rows]:
                self._constraint_rows = rows
                self.constraint_box.children = [self._constraint_row(key, text) for key, text in rows] or \
                    [w.HTML("<span class='lls-none'>none</span>")]
            text = json.dumps(s.problem.to_dict(), indent=1)
            if text != self._problem_json:
                self._problem_json = text
                self.problem_link.value = data_link(text.encode(), f"{self._stem()}.json", "download problem")
                self.result_link.value = ""
        finally:
            self._syncing = False
        self.sync_motion()

    def sync_motion(self) -> None:
        """The motion slider: its steps named by their crank angles (degrees), at the drawn configuration.

        The steps are renamed only after a new synthesis or for another
        linkage; without a linkage the slider and play are disabled.

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> from linkage_lab.studio import Studio
        >>> panel = Studio().panel
        >>> panel.studio.set_phase(panel.studio.linkage.errors.parameters[0] + 10 / STEPS)   # syncs the slider
        >>> panel.phase_slider.index
        10
        """
        s = self.studio
        lk = s.linkage
        self._syncing = True
        try:
            if lk is None:
                if self._motion_key is not None:
                    self.phase_slider.options = [("-", 0)]
                    self._motion_key = None
                self.phase_slider.disabled = self.play.disabled = True
                return
            start = float(lk.errors.parameters[0])
            key = (s.updates, s.linkage_index)  # a new synthesis or another linkage
            if key != self._motion_key:
                self.phase_slider.options = crank_steps(lk, start)
                self._motion_key = key
            self.phase_slider.disabled = self.play.disabled = False
            step = 0 if s.phase is None else round((s.phase - start) * STEPS) % STEPS
            if self.phase_slider.index != step:
                self.phase_slider.index = step
        finally:
            self._syncing = False

    def _constraint_row(self, key, text):
        w = self.w
        button = w.Button(description="x", tooltip="remove this constraint", layout=w.Layout(width="32px"))
        button.on_click(lambda _: self.studio.remove_constraint(key))
        button.add_class("lls-remove")
        label = w.HTML(f"<span class='lls-constraint'>{html.escape(text)}</span>")
        row = w.HBox([button, label])
        row.add_class("lls-constraint-row")
        return row

    def status_html(self) -> str:
        """The status line: the refusal, an error, a notice, then the hint for the chosen tool's next click.

        Returns
        -------
        str
            HTML spans ``lls-refusal``, ``lls-error``, ``lls-notice`` (where
            there is one) and ``lls-hint``.

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> from linkage_lab.studio import Studio
        >>> panel = Studio().panel
        >>> panel.studio.tool = "add"; "add: click to add a path point" in panel.status_html()
        True
        """
        s = self.studio
        parts = []
        if s.message:
            parts.append(f"<span class='lls-refusal' style='color:#c00'><b>Refused:</b> {html.escape(s.message)}</span>")
        if s.error:
            parts.append(f"<span class='lls-error' style='color:#c00'>{html.escape(s.error)}</span>")
        if s.notice:
            parts.append(f"<span class='lls-notice' style='color:#b60'>{html.escape(s.notice)}</span>")
        parts.append(f"<span class='lls-hint' style='color:#555'>{html.escape(s.tool)}: {html.escape(s.status)}</span>")
        return " &nbsp; ".join(parts)

    def label(self, k: int) -> str:
        """The linkage list's entry for linkage ``k``: rank from 1, Grashof type, circuit and errors.

        Parameters
        ----------
        k : int
            Index into the result's linkages.

        Returns
        -------
        str
            For example ``"1: crank-rocker, circuit 0, path 0.0845, angle 2.64°"``.

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> from linkage_lab.studio import Studio
        >>> panel = Studio().panel
        >>> panel.label(0).startswith("1: "), "path" in panel.label(0)
        (True, True)
        """
        lk = self.studio.result.linkages[k]
        err = "" if lk.max_angle_error is None else f", angle {math.degrees(lk.max_angle_error):.2f}°"
        return f"{k + 1}: {lk.grashof}, circuit {lk.circuit}, path {lk.mean_path_error:.4f}{err}"

    def solution_html(self) -> str:
        """The panel's solution box (:func:`solution_html` of its studio).

        Returns
        -------
        str

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> from linkage_lab.studio import Studio
        >>> panel = Studio().panel
        >>> panel.solution_html() == panel.solution.value
        True
        """
        return solution_html(self.studio)

    def dyad_table_html(self) -> str:
        """The panel's dyad table (:func:`dyad_table_html` of its studio).

        Returns
        -------
        str

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> from linkage_lab.studio import Studio
        >>> panel = Studio().panel
        >>> panel.dyad_table_html() == panel.dyad_table.value
        True
        """
        return dyad_table_html(self.studio)


def crank_steps(linkage, start: float) -> list[tuple[str, int]]:
    """The motion slider's steps: (crank angle in degrees, step) at loop parameters start + k / STEPS.

    The crank angle φ is the input link's direction from the x axis,
    A(φ) = A0 + l e^{jφ}. Where the input rocks, the circuit runs its arc out
    (one assembly sign) and back (the other), and the steps say which.

    Parameters
    ----------
    linkage : Linkage
        The shown linkage (its circuit :attr:`~linkage_lab.synthesis.Linkage.circuit`).
    start : float
        The loop parameter of step 0 (the configuration nearest position 1).

    Returns
    -------
    list of (str, int)
        The slider's options: the crank angle of step k in degrees on [0, 360), and k.

    Examples
    --------
    >>> from linkage_lab.synthesis import synthesize
    >>> from linkage_lab.studio import EXAMPLE1
    >>> from linkage_lab import load_problem
    >>> lk = synthesize(load_problem(EXAMPLE1)).best
    >>> steps = crank_steps(lk, lk.errors.parameters[0])
    >>> len(steps), steps[1][1]
    (120, 1)
    """
    circuit = linkage.fourbar.circuits()[linkage.circuit]
    s = start + np.arange(STEPS) / STEPS
    phi, _ = circuit.parameters(s)
    degrees = np.degrees(phi) % 360
    if circuit.arc is None:
        return [(f"{d:.1f}°", k) for k, d in enumerate(degrees)]
    half = frac(s) < 0.5
    return [(f"{d:.1f}° {'out' if h else 'back'}", k) for k, (d, h) in enumerate(zip(degrees, half))]
