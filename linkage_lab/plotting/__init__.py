"""Every matplotlib drawing of the package: positions, pose frames, curves, linkages.

Conventions: equal aspect, labelled axes, path points as dots, poses as small
frames (x axis red, y axis green), the two circuits of a linkage as solid and
dashed coupler curves.

:mod:`.drawing` holds the primitives, :mod:`.view` the limits and labels of a
result's figure, :mod:`.result` the figures of a synthesis result (the CLI's
picture and animation, Fig. 1), :mod:`.chapters` the course's drawings. Every
name is importable from ``linkage_lab.plotting``.
"""

from .drawing import (draw_circuits, draw_curve, draw_dyads, draw_fourbar, draw_frame, draw_line, draw_linkage,
    draw_positions, frame_size, zoom)
from .view import FAR_SPREADS, VIEW_MARGIN, edge_point, in_view, mark_far_points, place_labels, view_box
from .result import (CLI_DPI, CLI_FIGSIZE, motion_parameters, plot_paper_comparison, plot_pipeline,
    plot_result, save_animation, save_result_plot)
from .chapters import (animate_linkage, plot_discriminant, plot_fourbar_parameters, plot_harmonic_fit,
    plot_motion_fit, plot_relation_check, plot_singular_values, plot_spectrum, plot_table1, use_course_style)

__all__ = ["frame_size", "draw_positions", "draw_curve", "draw_linkage", "draw_circuits", "draw_frame",
           "draw_line", "draw_dyads", "draw_fourbar", "zoom", "FAR_SPREADS", "VIEW_MARGIN", "view_box",
           "edge_point", "mark_far_points", "place_labels", "in_view", "CLI_FIGSIZE", "CLI_DPI",
           "plot_result", "save_result_plot", "motion_parameters", "save_animation", "plot_pipeline",
           "plot_paper_comparison", "use_course_style", "plot_spectrum", "plot_harmonic_fit",
           "plot_relation_check", "plot_singular_values", "plot_motion_fit", "plot_table1",
           "plot_discriminant", "animate_linkage", "plot_fourbar_parameters"]
