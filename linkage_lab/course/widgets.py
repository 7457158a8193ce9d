"""The course's live widgets: sliders that re-run a computation and redraw it on every change.

ipywidgets is imported only when a widget is built, with an error that says how to
get it when it is missing.
"""

from __future__ import annotations

from ..errors import LinkageLabError

__all__ = ["require_ipywidgets", "live"]


def require_ipywidgets():
    """ipywidgets, or an ImportError that says how to get it.

    Returns
    -------
    module
        The ipywidgets package.

    Raises
    ------
    ImportError
        Without ipywidgets: ``pip install 'linkage-lab[lab]'``.

    Examples
    --------
    >>> require_ipywidgets().__name__
    'ipywidgets'
    """
    try:
        import ipywidgets
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError("the course widgets need ipywidgets: pip install 'linkage-lab[lab]' "
                          "(or run `make lab`)") from exc
    return ipywidgets


def live(controls: dict, compute, draw, text):
    """A VBox of ``controls`` and an output that re-runs ``compute`` on every change.

    ``compute(**values)`` returns the summary; ``draw(summary, plt)`` draws it
    and ``text(summary)`` gives a line printed under the figure. A
    :class:`LinkageLabError` or ValueError is printed instead of a figure. The
    box keeps ``.summary`` (last summary, None after an error), ``.message``
    (last line) and ``.update()`` (re-run now).

    Parameters
    ----------
    controls : dict of str to ipywidgets.ValueWidget
        The keyword arguments of ``compute``, each a widget whose ``.value`` is given.
    compute : callable
        ``compute(**values)`` -> summary.
    draw : callable
        ``draw(summary, plt)`` draws the summary.
    text : callable
        ``text(summary)`` -> the line printed under the figure.

    Returns
    -------
    ipywidgets.VBox
        The controls above the output, with ``.summary``, ``.message``,
        ``.update`` and ``.controls``.

    Examples
    --------
    Example 1's transmission-angle range, and a refusal, as a slider moves:

    >>> import contextlib, io
    >>> import matplotlib; matplotlib.use("Agg")
    >>> import ipywidgets
    >>> import numpy as np
    >>> from linkage_lab.course import transmission_extremes
    >>> from linkage_lab.mechanisms import fourbar_from_points
    >>> def compute(crank):
    ...     mu = transmission_extremes(fourbar_from_points((-3, 0), (-3 + crank, crank), (2, 1), (-1, 4), (1, -1)))
    ...     return {"degrees": [round(float(np.degrees(m)), 1) for m in mu]}
    >>> slider = ipywidgets.FloatSlider(value=1.0, min=0.5, max=2.5)
    >>> with contextlib.redirect_stdout(io.StringIO()):
    ...     box = live({"crank": slider}, compute, lambda s, plt: None, lambda s: f"mu {s['degrees']}")
    >>> box.message
    'mu [57.5, 122.5]'
    >>> with contextlib.redirect_stdout(io.StringIO()):
    ...     slider.value = 2.5
    >>> box.summary, box.message
    (None, 'ValueError: the input of this double-rocker does not turn fully: μ is extreme at its dead centres')
    """
    w = require_ipywidgets()
    import matplotlib.pyplot as plt

    out = w.Output()
    box = w.VBox([w.HBox(list(controls.values())), out])

    def update(*_):
        values = {k: c.value for k, c in controls.items()}
        with out:
            out.clear_output(wait=True)
            try:
                s = compute(**values)
            except (LinkageLabError, ValueError) as exc:
                box.summary, box.message = None, f"{type(exc).__name__}: {exc}"
                print(box.message)
                return
            box.summary, box.message = s, text(s)
            draw(s, plt)
            plt.show()
            print(box.message)

    for c in controls.values():
        c.observe(update, names="value")
    box.update = update
    box.controls = controls
    update()
    return box
