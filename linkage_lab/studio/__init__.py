"""The live design studio: edit a synthesis problem on the canvas, watch it re-synthesize.

One concept a module:

* :mod:`.model` -- the edited problem, its synthesis, undo and redo (no drawing, no widgets);
* :mod:`.constraints` -- the model's MIC and MOC edits, each a tool of the canvas;
* :mod:`.identity` -- the chosen linkage kept by its geometry through re-synthesis;
* :mod:`.drawing` -- the matplotlib drawing, blitted;
* :mod:`.canvas` -- the mouse and the keyboard (tools, drags, Ctrl+Z, Ctrl+Y, Delete);
* :mod:`.frames` -- every frame sent to the browser in full (ipympl in JupyterLab and Voila);
* :mod:`.panel` -- the ipywidgets controls beside the canvas;
* :mod:`.report` -- the chosen linkage and the dyads as HTML for the panel.

:class:`Studio` (:mod:`.app`) joins them. ipywidgets and ipympl are the ``lab``
extra; they are imported only when the controls or the live canvas are built.

Examples
--------
>>> import matplotlib; matplotlib.use("Agg")
>>> from linkage_lab.studio import Studio
>>> s = Studio({"positions": [{"x": 0, "y": 0}, {"x": 1, "y": 0}, {"x": 1, "y": 1}]}, ui=False)
>>> s.result is None, s.message.startswith("0 poses and 3 path points")
(True, True)
"""

from .app import Studio, studio
from .canvas import TOOLS
from .identity import LinkageIdentity
from .model import EXAMPLE1, StudioModel, insertion_index

__all__ = ["Studio", "studio", "StudioModel", "LinkageIdentity", "TOOLS", "EXAMPLE1", "insertion_index"]
