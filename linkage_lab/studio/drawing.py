"""The studio's drawing: matplotlib artists on one axes, set from the studio's state and blitted.

:class:`StudioDrawing` draws a :class:`~linkage_lab.studio.app.Studio`: the
positions (path points as dots, poses as small frames with a round handle to
turn them), the task curve, the chosen linkage with its links labelled (input,
coupler, output, ground) and the coupler curves of all its circuits, the path
errors (a segment from each position to the nearest coupler point) and every
constraint in force.

Blitting: a full draw (first show, zoom, pan, resize) renders the axes and
keeps them as the background; every update restores that background and draws
only the studio's own (animated) artists on it. Every frame sent to the
browser is a full frame (:mod:`.frames`).

Examples
--------
>>> import matplotlib; matplotlib.use("Agg")
>>> from linkage_lab.studio import Studio
>>> studio = Studio(ui=False)
>>> x, y = studio.artists["links"].get_data()   # input link, then output link, NaN between
>>> complex(x[0], y[0]) == studio.linkage.configuration["fixed"][0]
True
"""

from __future__ import annotations

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon

from ..io import line_points, moving_line_in_fixed_frame

__all__ = ["StudioDrawing"]

_NAN = np.nan


def _segments(pairs) -> tuple[np.ndarray, np.ndarray]:
    """x and y arrays of NaN-separated segments, from pairs of complex end points."""
    xs, ys = [], []
    for a, b in pairs:
        xs += [a.real, b.real, _NAN]
        ys += [a.imag, b.imag, _NAN]
    return np.array(xs, dtype=float), np.array(ys, dtype=float)


def _xy(points) -> tuple[list, list]:
    return [p.real for p in points], [p.imag for p in points]


def _has_data(artist) -> bool:
    """Whether drawing ``artist`` puts anything on the canvas (an empty line or polygon draws nothing)."""
    if isinstance(artist, Line2D):
        return len(artist.get_xdata(orig=True)) > 0
    if isinstance(artist, Polygon):
        return len(artist.get_xy()) > 0
    return True


class StudioDrawing:
    """The figure of a studio: its artists, set from the studio's state and blitted.

    Parameters
    ----------
    studio : Studio
        What to draw (:class:`~linkage_lab.studio.app.Studio`: positions,
        constraints, result, chosen linkage, phase).
    figsize : (float, float)
        Figure size in inches; square, as the fitted view is.
    dpi : float or None
        Resolution (None: matplotlib's default).

    Attributes
    ----------
    figure : matplotlib.figure.Figure
        On ipympl's canvas (an ipywidgets DOMWidget) under the widget backend, else on Agg.
    ax : matplotlib.axes.Axes
    artists : dict
        The studio's artists by name (all animated: drawn only by blitting).
    frame_size : float
        The length of a pose's axis on the canvas (data units), from the fitted view.
    first_click : complex or None
        The first click of a two-click tool, drawn as a cross until the second.

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> from linkage_lab.studio import Studio
    >>> drawing = Studio(ui=False, dpi=100).view
    >>> float(drawing.figure.bbox.width), float(drawing.figure.bbox.height)
    (520.0, 520.0)
    >>> len(drawing.artists["points"].get_xdata()), len(drawing.artists["poses"].get_xdata())
    (7, 5)
    """

    def __init__(self, studio, figsize=(5.2, 5.2), dpi=None):
        self.studio = studio
        self.first_click: complex | None = None
        self.frame_size = 1.0
        self._make_figure(figsize, dpi)

    # -- figure ----------------------------------------------------------------------
    def _make_figure(self, figsize, dpi) -> None:
        import matplotlib

        backend = matplotlib.get_backend().lower()
        if "ipympl" in backend or "widget" in backend:
            from matplotlib.figure import Figure

            from .frames import full_frame_canvas

            self.figure = Figure(figsize=figsize, dpi=dpi)
            canvas = full_frame_canvas(self.figure)
            canvas.header_visible = False
            canvas.footer_visible = False
            canvas.resizable = False
            canvas.toolbar_position = "left"
        else:
            from matplotlib.backends.backend_agg import FigureCanvasAgg
            from matplotlib.figure import Figure

            self.figure = Figure(figsize=figsize, dpi=dpi)
            FigureCanvasAgg(self.figure)
        fig = self.figure
        # the view is square (fit): a square figure has no empty side margins
        ax = self.ax = fig.add_axes([0.085, 0.075, 0.9, 0.91])
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel("x", labelpad=1)
        ax.set_ylabel("y", labelpad=1)
        ax.tick_params(labelsize=8)
        a = self.artists = {}
        line = lambda *args, **kw: ax.plot([], [], *args, **kw)[0]
        a["task"] = line("-", color="0.65", lw=1, label="task curve")
        a["curves"] = [line("-", color="C0", lw=1.5) for _ in range(4)]
        a["errors"] = line("-", color="C1", lw=1.2)
        a["moc"] = line("-.", color="C4", lw=1.2)
        a["moc_points"] = line("X", color="C4", ms=8)
        a["moc_moving"] = line(":", color="C4", lw=1.5)
        a["moc_moving_points"] = line("P", color="C4", ms=8, mfc="w")
        a["first_click"] = line("x", color="C4", ms=8, mew=2)
        a["coupler"] = ax.fill([], [], color="C0", alpha=0.2)[0]
        a["coupler_edge"] = line("-", color="C0", lw=1.5)
        a["links"] = line("-", color="C0", lw=2.5, solid_capstyle="round")
        a["slider"] = line("--", color="C0", lw=1)
        a["ground"] = line("^", color="k", ms=9)
        a["ground_link"] = line(linestyle=(0, (4, 3)), color="0.35", lw=1)
        a["joints"] = line("o", color="w", mec="C0", ms=5)
        a["frames_x"] = line("-", color="C3", lw=1.5)
        a["frames_y"] = line("-", color="C2", lw=1.5)
        a["computed_x"] = line(":", color="C3", lw=1.2)
        a["computed_y"] = line(":", color="C2", lw=1.2)
        a["points"] = line("o", color="k", ms=5)
        a["poses"] = line("s", color="C3", ms=5)
        a["handles"] = line("o", color="C3", mfc="w", ms=6)
        a["selected"] = line("o", color="C1", mfc="none", ms=12, mew=1.5)
        a["mic"] = line("*", color="C4", ms=13)
        a["mic_crank"] = line("-", color="C4", lw=2, alpha=0.7)
        a["mic_coupler"] = line("--", color="C4", lw=1.2)
        a["mic_coupler_pivot"] = line("D", color="C4", ms=6, mfc="w")
        # link names as mathtext markers, like the position numbers: a tenth of the cost of Text to draw;
        # a marker is scaled to its longer side, so the size is the word's width at a 7 pt height
        from matplotlib.textpath import TextPath

        def word(name):
            ext = TextPath((0, 0), name).get_extents()
            return line(linestyle="none", marker=f"$\\mathrm{{{name}}}$", ms=7 * ext.width / ext.height,
                        color="C0", mew=0, zorder=6)

        a["link_labels"] = {name: word(name) for name in ("input", "coupler", "output", "ground")}
        a["labels"] = []
        a["title"] = ax.set_title("", fontsize=9)
        a["title"].set_visible(False)  # the panel shows it; savefig() adds it to the picture
        for artist in self.animated():
            artist.set_animated(True)
        self._background = None
        self._saving = False
        fig.canvas.mpl_connect("draw_event", self._on_draw)

    def fit(self, draw: bool = True) -> None:
        """Fit the view to the positions, every constraint and the shown linkage through its whole motion.

        The linkage's pivots and coupler point are taken at 24 steps round its
        circuit, so that playing the motion stays in view. The view is square
        (as the figure), with room for markers and labels at the edges; a
        pose's axis is drawn 6 % of the positions' spread long (:attr:`frame_size`).

        Parameters
        ----------
        draw : bool
            Redraw the axes and every artist and send the frame (False: only
            set the limits and the frame size).

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> from linkage_lab.studio import Studio
        >>> drawing = Studio(ui=False).view
        >>> drawing.fit(draw=False)
        >>> (x0, x1), (y0, y1) = drawing.ax.get_xlim(), drawing.ax.get_ylim()
        >>> bool(abs((x1 - x0) - (y1 - y0)) < 1e-12), bool(x0 < min(p[0] for p in drawing.studio.positions))
        (True, True)
        """
        s = self.studio
        z = [complex(p[0], p[1]) for p in s.positions] or [0j]
        base = np.array(z)
        spread = max(np.ptp(base.real), np.ptp(base.imag), 1e-6)
        z += self.constraint_points()
        lk = s.linkage
        if lk is not None:
            circuit = lk.fourbar.circuits()[lk.circuit]
            conf = lk.fourbar.pivots(*circuit.parameters(np.arange(24) / 24))
            for v in (*conf["fixed"], *conf["moving"], conf["point"]):
                if v is not None:
                    z += np.atleast_1d(v).astype(complex).tolist()
        z = np.array(z, dtype=complex)
        lo, hi = complex(z.real.min(), z.imag.min()), complex(z.real.max(), z.imag.max())
        span = max(hi.real - lo.real, hi.imag - lo.imag, 1e-6)
        mid = (lo + hi) / 2
        half = 0.5 * span + 0.08 * spread + 0.03 * span  # room for markers and labels at the edges
        self.ax.set_xlim(mid.real - half, mid.real + half)
        self.ax.set_ylim(mid.imag - half, mid.imag + half)
        self.frame_size = 0.06 * spread
        self.ax.apply_aspect()
        if draw:
            self.draw_all()
            self.redraw()

    def constraint_points(self) -> list[complex]:
        """The fixed-frame points of every constraint drawn (for fitting the view).

        Returns
        -------
        list of complex
            The fixed-pivot MIC, the input moving pivot the coupler MIC implies,
            and the points (or the two points of the line) of every fixed-frame MOC.

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> from linkage_lab.studio import Studio
        >>> drawing = Studio(ui=False).view
        >>> drawing.studio.set_fixed_pivot(0.5, 3.0); drawing.constraint_points()
        [(0.5+3j)]
        """
        s = self.studio
        out = []
        if s.mixed.fixed_pivot is not None:
            out.append(complex(*s.mixed.fixed_pivot))
        pivot = s.coupler_pivot()
        if pivot is not None:
            out.append(pivot)
        for c in s.motion:
            if c.type.startswith("fixed"):
                out += [complex(*v) for v in ((c.point,) if c.point is not None else c.through)]
        return out

    # Blitting: a full draw (first show, zoom, pan, resize) renders the axes and keeps
    # them as the background; every update then restores that background and draws
    # only the studio's own (animated) artists on it.
    def animated(self) -> list:
        """The studio's own artists, which only blitting draws (all but the axes).

        Returns
        -------
        list of matplotlib.artist.Artist
            Every artist of :attr:`artists`, the coupler curves, position
            numbers and link names included.

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> from linkage_lab.studio import Studio
        >>> drawing = Studio(ui=False).view
        >>> all(a.get_animated() for a in drawing.animated()), len(drawing.animated()) > 30
        (True, True)
        """
        a = self.artists
        out = [v for k, v in a.items() if k not in ("curves", "labels", "link_labels")]
        return out + a["curves"] + a["labels"] + list(a["link_labels"].values())

    def _on_draw(self, event) -> None:
        if self._saving:  # a draw into a file, not onto the screen
            return
        self._background = self.figure.canvas.copy_from_bbox(self.figure.bbox)
        self._draw_animated()

    def _draw_animated(self) -> None:
        renderer = self.figure.canvas.get_renderer()  # Figure.draw_artist's, fetched once, not once an artist
        for artist in sorted(self.animated(), key=lambda a: a.get_zorder()):
            if artist.get_visible() and _has_data(artist):
                artist.draw(renderer)

    def show(self) -> None:
        """Send the updated artists to the screen as one full frame (blitted onto the background).

        Before the first full draw there is no background: the canvas is drawn
        whole (in the browser: at the browser's request).

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> from linkage_lab.studio import Studio
        >>> drawing = Studio(ui=False).view
        >>> drawing.studio.positions[0][:2] = [0.0, 0.0]; drawing.draw_positions(); drawing.show()
        >>> px = np.asarray(drawing.figure.canvas.buffer_rgba())
        >>> x, y = drawing.ax.transData.transform((0.0, 0.0))
        >>> px[int(drawing.figure.bbox.height - y), int(x)].tolist()   # the black dot of a path point
        [0, 0, 0, 255]
        """
        canvas = self.figure.canvas
        if self._background is None:
            if hasattr(canvas, "send_event"):  # ipympl: the browser asks for the full draw
                canvas.draw_idle()
            else:
                canvas.draw()
            return
        canvas.restore_region(self._background)
        self._draw_animated()
        canvas.blit(self.figure.bbox)  # in the browser: a full frame (.frames)

    def redraw(self) -> None:
        """Redraw everything, axes included (after changing the view), and send the frame.

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> from linkage_lab.studio import Studio
        >>> drawing = Studio(ui=False).view
        >>> _ = drawing.ax.set_xlim(-10, 10); drawing.redraw()
        >>> drawing.ax.get_xlim()
        (np.float64(-10.0), np.float64(10.0))
        """
        self._background = None
        self.show()

    def savefig(self, path, **kw) -> None:
        """Save the figure as shown (``Figure.savefig`` leaves out blitted artists), with the title.

        Parameters
        ----------
        path : str or path-like
            The file; its extension chooses the format.
        **kw
            ``Figure.savefig``'s keywords.

        Examples
        --------
        >>> import io
        >>> import matplotlib; matplotlib.use("Agg")
        >>> from linkage_lab.studio import Studio
        >>> drawing = Studio(ui=False).view
        >>> out = io.BytesIO(); drawing.savefig(out, format="svg")
        >>> out.getvalue().count(b"<path") > 50   # the blitted artists are in the picture
        True
        """
        animated = self.animated()
        for artist in animated:
            artist.set_animated(False)
        self.artists["title"].set_visible(True)
        self._saving = True
        try:
            self.figure.savefig(path, **kw)
        finally:
            self._saving = False
            self.artists["title"].set_visible(False)
            for artist in animated:
                artist.set_animated(True)
            self.redraw()  # the file's draw (its own size, dpi or canvas) is no background for the screen

    # -- drawing ---------------------------------------------------------------------
    def draw_all(self) -> None:
        """Set every artist's data from the studio: positions, constraints and the shown linkage.

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> from linkage_lab.studio import Studio
        >>> drawing = Studio(ui=False).view
        >>> drawing.studio.result = None; drawing.studio.linkage_index = 0; drawing.draw_all()
        >>> len(drawing.artists["links"].get_xdata()), len(drawing.artists["points"].get_xdata())
        (0, 7)
        """
        self.draw_positions()
        self.draw_constraints()
        self.draw_linkage()

    def draw_positions(self) -> None:
        """Set the positions' artists: path points, poses with their axes and handles, numbers, selection.

        A path point's orientation from Eq. 16 for the shown linkage is drawn
        as a dotted frame; the numbers count from 1.

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> from linkage_lab.studio import Studio
        >>> drawing = Studio(ui=False).view
        >>> drawing.studio.positions[0][2] = 0.5; drawing.draw_positions()   # position 1 becomes a pose
        >>> len(drawing.artists["poses"].get_xdata()), len(drawing.artists["handles"].get_xdata())
        (6, 6)
        """
        s, a, ax = self.studio, self.artists, self.ax
        z = np.array([complex(p[0], p[1]) for p in s.positions], dtype=complex)
        pose = np.array([p[2] is not None for p in s.positions], dtype=bool)
        a["points"].set_data(z[~pose].real, z[~pose].imag)
        a["poses"].set_data(z[pose].real, z[pose].imag)
        e = self.frame_size
        given = [(complex(p[0], p[1]), p[2]) for p in s.positions if p[2] is not None]
        a["frames_x"].set_data(*_segments((w, w + e * np.exp(1j * t)) for w, t in given))
        a["frames_y"].set_data(*_segments((w, w + 0.6 * e * np.exp(1j * (t + np.pi / 2))) for w, t in given))
        tips = np.array([w + e * np.exp(1j * t) for w, t in given], dtype=complex)
        a["handles"].set_data(tips.real, tips.imag)
        lk = s.linkage
        orient = None if lk is None else s.result.orientation_sets[lk.orientation_set].orientations
        computed = [] if orient is None or len(orient) != len(z) else \
            [(z[i], orient[i]) for i in range(len(z)) if not pose[i]]
        a["computed_x"].set_data(*_segments((w, w + e * np.exp(1j * t)) for w, t in computed))
        a["computed_y"].set_data(*_segments((w, w + 0.6 * e * np.exp(1j * (t + np.pi / 2))) for w, t in computed))
        labels = a["labels"]  # numbers as mathtext markers: a tenth of the cost of Text to draw
        if len(labels) < len(z):
            from matplotlib.transforms import ScaledTranslation

            offset = ax.transData + ScaledTranslation(7 / 72, 6 / 72, self.figure.dpi_scale_trans)
            while len(labels) < len(z):
                k = len(labels) + 1
                labels.append(ax.plot([], [], linestyle="none", marker=f"${k}$", ms=5.5 if k < 10 else 8.0, color="k",
                                      mew=0, transform=offset, animated=True)[0])
        for k, mark in enumerate(labels):
            mark.set_data(*(([z[k].real], [z[k].imag]) if k < len(z) else ([], [])))
        i = s.selected
        a["selected"].set_data(*(([z[i].real], [z[i].imag]) if i is not None and i < len(z) else ([], [])))

    def draw_constraints(self) -> None:
        """Set the constraints' artists: the MIC star, crank and coupler, every MOC, a first click.

        A moving-frame MOC is drawn where it lies at position 1 (coupler frame
        of position 1, :meth:`~.model.StudioModel.position_one_angle`); lines
        run past the view's edges.

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> from linkage_lab.studio import Studio
        >>> drawing = Studio(ui=False).view
        >>> drawing.studio.mixed = drawing.studio.mixed.__class__(fixed_pivot=(1.0, 2.0))
        >>> drawing.draw_constraints(); drawing.artists["mic"].get_data()
        ([1.0], [2.0])
        """
        s, a = self.studio, self.artists
        fp = s.mixed.fixed_pivot
        a["mic"].set_data(*(([fp[0]], [fp[1]]) if fp is not None else ([], [])))
        crank = s.mixed.crank
        if crank is not None:
            start = complex(*fp) if fp is not None else None
            if start is None and s.linkage is not None:
                start = complex(s.linkage.configuration["fixed"][0])
            if start is None:
                start = self.first_click if self.first_click is not None else complex(*s.positions[0][:2])
            tip = start + crank.length * np.exp(1j * (crank.theta1 + crank.phi0))
            a["mic_crank"].set_data(*_segments([(start, tip)]))
        else:
            a["mic_crank"].set_data([], [])
        pivot = s.coupler_pivot()
        if pivot is not None:
            p1 = complex(*s.positions[0][:2])
            a["mic_coupler"].set_data(*_segments([(pivot, p1)]))
            a["mic_coupler_pivot"].set_data([pivot.real], [pivot.imag])
        else:
            a["mic_coupler"].set_data([], [])
            a["mic_coupler_pivot"].set_data([], [])
        x0, x1 = self.ax.get_xlim()
        y0, y1 = self.ax.get_ylim()
        reach = 2 * max(x1 - x0, y1 - y0)
        p1 = complex(*s.positions[0][:2]) if s.positions else 0j
        turn = np.exp(1j * s.position_one_angle())
        fixed_lines, fixed_points, moving_lines, moving_points = [], [], [], []
        for c in s.motion:
            moving = c.type.startswith("moving")
            place = (lambda w: p1 + turn * w) if moving else (lambda w: w)
            if c.point is not None:
                (moving_points if moving else fixed_points).append(place(complex(*c.point)))
            else:
                p, q = (place(complex(*v)) for v in c.through)
                d = (q - p) / abs(q - p)
                (moving_lines if moving else fixed_lines).append((p - reach * d, p + reach * d))
        a["moc"].set_data(*_segments(fixed_lines))
        a["moc_points"].set_data(*_xy(fixed_points))
        a["moc_moving"].set_data(*_segments(moving_lines))
        a["moc_moving_points"].set_data(*_xy(moving_points))
        f = self.first_click
        a["first_click"].set_data(*(([f.real], [f.imag]) if f is not None else ([], [])))

    def _clear_linkage(self) -> None:
        a = self.artists
        for key in ("task", "errors", "coupler_edge", "links", "slider", "ground", "ground_link", "joints"):
            a[key].set_data([], [])
        for line in a["curves"]:
            line.set_data([], [])
        a["coupler"].set_xy(np.zeros((0, 2)))
        for mark in a["link_labels"].values():
            mark.set_data([], [])

    def draw_linkage(self) -> None:
        """Set the shown linkage's artists at the studio's phase: links, coupler, curves, errors, names.

        The coupler curve of the linkage's own circuit is solid, its other
        circuits dashed; a segment joins each position to its nearest coupler
        point (the path error); without a linkage everything of it is cleared.

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> from linkage_lab.studio import Studio
        >>> drawing = Studio(ui=False).view
        >>> conf = drawing.studio.configuration(drawing.studio.phase_parameter())
        >>> drawing.draw_linkage(); x, y = drawing.artists["links"].get_data()
        >>> complex(x[0], y[0]) == conf["fixed"][0], complex(x[1], y[1]) == conf["moving"][0]   # the input link
        (True, True)
        """
        s, a = self.studio, self.artists
        lk = s.linkage
        if lk is None:
            self._clear_linkage()
            a["title"].set_text("refused" if s.result is None else "no linkage")
            return
        result, fb = s.result, lk.fourbar
        oset = result.orientation_sets[lk.orientation_set]
        if oset.curve is not None:
            pts = result.frame.point_out(oset.curve.sample(300))
            pts = np.append(pts, pts[:1])
            a["task"].set_data(pts.real, pts.imag)
        else:
            a["task"].set_data([], [])
        circuits = fb.circuits()
        for i, line in enumerate(a["curves"]):
            if i < len(circuits):
                _, pts, _ = circuits[i].sample(360)
                pts = np.append(pts, pts[:1])
                line.set_data(pts.real, pts.imag)
                solid = i == lk.circuit
                line.set_linestyle("-" if solid else "--")
                line.set_linewidth(1.6 if solid else 1.0)
                line.set_alpha(1.0 if solid else 0.6)
            else:
                line.set_data([], [])
        near, _ = circuits[lk.circuit].at(lk.errors.parameters)
        a["errors"].set_data(*_segments(zip(s.problem.z, np.atleast_1d(near))))
        conf = s.configuration(s.phase_parameter())
        (f1, f2), (m1, m2), P = conf["fixed"], conf["moving"], conf["point"]
        links, joints, slider = [(f1, m1)], [m1], []
        e = self.frame_size
        if m2 is not None:
            tri = np.array([m1, m2, P, m1])
            joints.append(m2)
            if f2 is not None:
                links.append((f2, m2))
            else:  # PR: the slider's fixed line
                L = line_points(fb.output.line, m2)
                p, q = complex(*L[0]), complex(*L[1])
                slider.append((p - 3 * e * (q - p) / abs(q - p), p + 3 * e * (q - p) / abs(q - p)))
        else:  # RP: the moving line through the fixed point
            tri = np.array([m1, P, m1])
            L = line_points(moving_line_in_fixed_frame(fb.output.line, P, conf["angle"]), f2)
            p, q = complex(*L[0]), complex(*L[1])
            slider.append((p - 3 * e * (q - p), p + 3 * e * (q - p)))
        a["coupler"].set_xy(np.column_stack([tri.real, tri.imag]))
        a["coupler_edge"].set_data(tri.real, tri.imag)
        a["links"].set_data(*_segments(links))
        a["slider"].set_data(*_segments(slider))
        fixed = [f for f in (f1, f2) if f is not None]
        a["ground"].set_data(*_xy(fixed))
        a["joints"].set_data(*_xy(joints))
        a["ground_link"].set_data(*(_segments([(f1, f2)]) if len(fixed) == 2 else ([], [])))

        def beside(p, q, away):  # beside the middle of link pq, a frame size off it, on the side away from `away`
            d = q - p
            if abs(d) == 0:
                return p
            normal = 1j * d / abs(d)
            mid = (p + q) / 2
            return mid + (e if ((away - mid) * np.conj(normal)).real <= 0 else -e) * normal

        plate = complex(np.mean(tri[:-1]))  # the coupler's centre: link labels go outward from it
        where = {"input": beside(f1, m1, plate), "coupler": plate,
                 "output": None if m2 is None or f2 is None else beside(f2, m2, plate),
                 "ground": None if len(fixed) < 2 else beside(f1, f2, plate)}
        for name, mark in a["link_labels"].items():
            w = where[name]
            mark.set_data(*(([w.real], [w.imag]) if w is not None else ([], [])))
        err = lk.max_angle_error
        a["title"].set_text(f"linkage {s.linkage_index + 1}/{len(result.linkages)}: path error {lk.mean_path_error:.4f}"
                            + ("" if err is None else f", angle error {err:.4f}"))
