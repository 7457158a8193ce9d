"""The course's live widgets: sliders that re-run a computation and redraw it on every change.

ipywidgets is imported only when a widget is built, with an error that says how to
get it when it is missing.
"""

from __future__ import annotations

from ..errors import LinkageLabError

__all__ = ["require_ipywidgets", "live"]


def require_ipywidgets():
    """ipywidgets, or an ImportError that says how to get it."""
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
