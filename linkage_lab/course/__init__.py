"""The course's experiments: small computations that re-run the package, and their widgets.

Each chapter of the notebook course has one live experiment. Its numbers come
from a plain function here (testable, usable without a browser); a widget
builder wraps it in ipywidgets sliders that call the function again on every
change and redraw with :mod:`linkage_lab.plotting`. ipywidgets is imported only
when a widget is built, with a friendly error when it is missing (:mod:`.widgets`).

========================  ============================================  =========
function                  what it measures                               chapter
========================  ============================================  =========
``example1_index``        index of Example 1's circuit (Table 2)         1, 5, 6
``toggle_positions``      crank angles of a crank-rocker's dead centres  1
``transmission_extremes`` extreme transmission angles (cosine law)       1
``coupler_spectrum``      |P_k| of a real coupler curve (Eq. 3)          5
``harmonic_fit``          task-curve fit with p harmonics (Eqs. 18-23)   5
``chord_and_crank_time``  chord-length t_i against true crank time       5, 6
``harmonic_relations``    Eqs. 4-6 and 10-12, harmonic by harmonic       6
``relation_check``        Eq. 16 and Eqs. 13-15 on a simulated linkage   6
``parametrization_check`` Eq. 16 with t_i that are not crank time        6
``table1_cell``           one cell of Table 1 solved or refused          3
``pencil_quartic``        Eq. 42 on the pencil as one quartic            4
``perturbed_motion``      singular values and dyads of noisy poses       4
``all_poses_problem``     Fig. 6: every position given as a pose         6
``compare_with_paper``    our dyads beside Tables 4, 6, 8, 10            6
``paper_linkage``         the linkage a paper figure shows               6
``best_crank_linkage``    the best candidate a motor can drive           7
``check_answer``          exercise answers, checked with a hint          0-7
========================  ============================================  =========

Widgets: ``harmonics_widget`` (chapter 5), ``parametrization_widget`` and
``relation_widget`` (chapter 6), ``table1_widget``, ``motion_widget``; each returns a box whose ``.summary``
holds the numbers of its last run and ``.controls`` its sliders.

One module a chapter's concept: :mod:`.kinematics` (chapter 1, Fig. 2, the design MSP),
:mod:`.harmonics` (path harmonics, Eqs. 3-17 on a simulated linkage), :mod:`.parametrization`
(the t_i), :mod:`.table1`, :mod:`.motion` (Eq. 42, noisy poses), :mod:`.paper` (the paper's
tables and linkages), :mod:`.exercises`, :mod:`.widgets` (the widgets' machinery). Every name is
importable from ``linkage_lab.course``.
"""

from .kinematics import (design_msp, example1_index, paper_default, plot_design_parameters, toggle_positions,
    transmission_extremes)
from .harmonics import (coupler_spectrum, harmonic_fit, harmonic_relations, harmonics_widget,
    plot_descriptor_families, relation_check, relation_widget)
from .parametrization import (PARAMETRIZATIONS, chord_and_crank_time, parametrization_check,
    parametrization_widget, plot_chord_and_crank_time, plot_parametrization)
from .table1 import MIC_KINDS, exact_constraints, table1_cell, table1_grid, table1_widget
from .motion import motion_widget, pencil_quartic, perturbed_motion
from .paper import all_poses_problem, compare_with_paper, paper_linkage, positions_table
from .exercises import best_crank_linkage, check_answer, fmt

__all__ = ["example1_index", "paper_default", "toggle_positions", "transmission_extremes", "design_msp",
           "plot_design_parameters", "coupler_spectrum", "harmonic_fit", "harmonics_widget",
           "relation_check", "relation_widget", "harmonic_relations", "plot_descriptor_families",
           "chord_and_crank_time", "PARAMETRIZATIONS", "parametrization_check", "plot_parametrization",
           "plot_chord_and_crank_time", "parametrization_widget", "MIC_KINDS", "exact_constraints",
           "table1_cell", "table1_grid", "table1_widget", "pencil_quartic", "perturbed_motion",
           "motion_widget", "positions_table", "compare_with_paper", "all_poses_problem", "paper_linkage",
           "best_crank_linkage", "check_answer", "fmt"]
