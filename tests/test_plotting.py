"""Drawings of linkage_lab.plotting: the right things, in the right places."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pytest

from linkage_lab import load_problem, plotting
from linkage_lab import course
from linkage_lab.mechanisms import example1_mechanism, fourbar_from_points
from linkage_lab.synthesis import synthesize


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def example2(request):
    from pathlib import Path

    return synthesize(load_problem(Path(__file__).resolve().parents[1] / "data" / "examples" / "example2.json"))


def test_use_course_style():
    plotting.use_course_style(72)
    assert plt.rcParams["figure.dpi"] == 72


def test_draw_frame_axes_are_perpendicular_and_sized():
    _, ax = plt.subplots()
    plotting.draw_frame(ax, 1 + 1j, 0.3, 0.5)
    a, b = (line.get_xydata() for line in ax.lines)
    assert complex(*a[0]) == 1 + 1j and complex(*b[0]) == 1 + 1j
    e1, e2 = complex(*(a[1] - a[0])), complex(*(b[1] - b[0]))
    assert abs(e1) == pytest.approx(0.5) and abs(e2) == pytest.approx(0.5)
    assert np.angle(e1) == pytest.approx(0.3) and (e1.conjugate() * e2).real == pytest.approx(0, abs=1e-12)


def test_draw_line_passes_through_its_points():
    _, ax = plt.subplots()
    plotting.draw_line(ax, ((-4, 1), (1, 4)))
    xy = ax.lines[0].get_xydata()
    d = xy[1] - xy[0]
    for p in ((-4, 1), (1, 4)):
        v = np.subtract(p, xy[0])
        assert abs(d[0] * v[1] - d[1] * v[0]) < 1e-9


def test_plot_spectrum_draws_the_magnitudes():
    k, P = course.coupler_spectrum()
    ax = plotting.plot_spectrum(k, P, p_max=5)
    x, y = ax.lines[0].get_xydata().T
    assert x.tolist() == list(range(-5, 6))
    assert np.allclose(y, np.abs(P[np.abs(k) <= 5]))
    assert ax.get_yscale() == "log"


def test_plot_table1_colours_every_cell():
    grid = course.table1_grid(3, 3)
    ax = plotting.plot_table1(grid)
    assert len(ax.patches) == 16
    green = sum(p.get_facecolor()[1] > p.get_facecolor()[0] for p in ax.patches)
    assert green == sum(c["status"] == "solved" for c in grid.values())


def test_plot_harmonic_fit_and_relation_check_and_motion_fit():
    ax = plotting.plot_harmonic_fit(course.harmonic_fit(3))
    assert len(ax.get_legend().get_texts()) == 4
    axes = plotting.plot_relation_check(course.relation_check())
    sim, eq16 = axes[1].lines[0].get_ydata(), axes[1].lines[1].get_ydata()
    assert np.abs(sim - eq16).max() < 1e-6
    axes = plotting.plot_motion_fit(course.perturbed_motion(0.0))
    assert axes[1].get_yscale() == "log"


def test_draw_fourbar_one_curve_per_circuit_on_the_coupler_curve():
    fb = example1_mechanism()
    ax = plotting.draw_fourbar(fb)
    labels = [l.get_label() for l in ax.lines if l.get_label().startswith("circuit")]
    assert labels == ["circuit 0", "circuit 1"]
    curve = next(l for l in ax.lines if l.get_label() == "circuit 1").get_xydata()
    _, pts, _ = fb.circuits()[1].sample(400)
    assert np.allclose(curve[:-1, 0], pts.real) and np.allclose(curve[:-1, 1], pts.imag)


def test_plot_discriminant_marks_where_assembly_fails():
    rocker = fourbar_from_points((-3, 0), (-0.5, 2.5), (2, 1), (-1, 4), (1, -1))
    ax = plotting.plot_discriminant(rocker)
    assert ax.collections and ax.get_title() == rocker.grashof()


def test_animate_linkage_has_its_frames(example2):
    best = example2.best
    html = plotting.animate_linkage(best.fourbar, best.circuit, frames=12, problem=example2.problem, dpi=30)
    assert "<script" in html and html.count("data:image/png") == 12
    assert plt.get_fignums() == []  # closed


def test_fig1_pipeline_and_fig2_parameters(example2):
    axes = plotting.plot_pipeline(example2)
    assert len(axes) == 4 and axes[3].get_title().startswith("(d) four-bar")
    ax = plotting.plot_fourbar_parameters(example1_mechanism(), 0.4, 1)
    texts = {t.get_text() for t in ax.texts}
    assert {"A0 = (x0, y0)", "B0", "A", "B", "P", "l2", "r", "θ1"} <= texts


def test_paper_comparison_and_dyads(example2, paper_tables):
    ax = plotting.plot_paper_comparison(example2, paper_tables["example2"])
    labels = [l.get_label() for l in ax.lines]
    assert "paper's dyads" in labels and "our dyads" in labels
    p0 = example2.problem.positions[0]
    ax = plotting.draw_dyads(example2.dyads, p0.z, p0.angle)
    tri = [l for l in ax.lines if l.get_marker() == "^"]
    assert np.allclose(sorted(complex(*l.get_xydata()[0]).real for l in tri),
                       sorted(d.fixed_pivot.real for d in example2.dyads))


def test_plot_result_still_draws_both_circuits(example2):
    fig = plotting.plot_result(example2)
    labels = [l.get_label() for l in fig.axes[0].lines]
    assert "circuit 0" in labels and "circuit 1" in labels


# -- plot_result: what an engineer reads off it ----------------------------------------
def by_gid(ax, gid):
    return [a for a in list(ax.lines) + list(ax.texts) if a.get_gid() == gid]


def points_of(line):
    return [complex(x, y) for x, y in line.get_xydata()]


@pytest.fixture(scope="module")
def example4():
    from pathlib import Path

    return synthesize(load_problem(Path(__file__).resolve().parents[1] / "data" / "examples" / "example4.json"))


def test_ground_and_input_crank_are_the_linkages_own(example4):
    fig = plotting.plot_result(example4)
    ax = fig.axes[0]
    fb = example4.best.fourbar
    (ground,) = by_gid(ax, "ground")
    assert np.allclose(points_of(ground), [fb.input.fixed_pivot, fb.output.fixed_pivot])
    (crank,) = by_gid(ax, "input-crank")
    a0, a = points_of(crank)
    assert a0 == pytest.approx(fb.input.fixed_pivot) and abs(a - a0) == pytest.approx(fb.input.length)
    (motor,) = by_gid(ax, "input-pivot")
    assert points_of(motor)[0] == pytest.approx(fb.input.fixed_pivot)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "input crank (driven)" in labels and "ground link" in labels and "input fixed pivot (motor)" in labels


def test_moc_line_drawn_through_its_points_and_the_fixed_pivots(example4):
    ax = plotting.plot_result(example4).axes[0]
    (line,) = by_gid(ax, "moc-line")
    p, q = points_of(line)[0], points_of(line)[-1]
    d = (q - p) / abs(q - p)

    def off_line(z):
        return abs(((z - p) * d.conjugate()).imag)

    for x, y in example4.problem.motion_constraints[0].through:
        assert off_line(complex(x, y)) < 1e-9
    fb = example4.best.fourbar
    # the MOC holds both fixed pivots on the line (the paper's Example 4)
    assert off_line(fb.input.fixed_pivot) < 1e-6 and off_line(fb.output.fixed_pivot) < 1e-6
    assert "MOC: fixed pivot on this line" in [t.get_text() for t in ax.get_legend().get_texts()]


def test_mic_pivot_is_drawn_where_the_linkage_is_driven(examples_dir):
    result = synthesize(load_problem(examples_dir / "example3.json"))
    ax = plotting.plot_result(result).axes[0]
    (star,) = by_gid(ax, "mic-pivot")
    assert points_of(star)[0] == 1 + 3j
    assert plotting.in_view(star, ax.get_xlim(), ax.get_ylim())
    (motor,) = by_gid(ax, "input-pivot")
    assert points_of(motor)[0] == pytest.approx(1 + 3j, abs=1e-9)  # every linkage drives from the MIC pivot
    assert "MIC: input fixed pivot" in [t.get_text() for t in ax.get_legend().get_texts()]


def short_arc_result():
    from linkage_lab.mechanisms import sample_problem

    fb = example1_mechanism()
    problem = sample_problem(fb, 5, 2, np.random.default_rng(3), span=0.04, name="short arc")
    return fb, synthesize(problem)


def test_far_pivots_are_marked_at_the_edge_with_their_coordinates():
    fb, result = short_arc_result()
    ax = plotting.plot_result(result).axes[0]
    xlim, ylim = ax.get_xlim(), ax.get_ylim()
    z = result.problem.z
    # zoomed on the task: it spans a good part of the view
    assert np.ptp(z.imag) / (ylim[1] - ylim[0]) > 0.4 or np.ptp(z.real) / (xlim[1] - xlim[0]) > 0.4
    arrows = by_gid(ax, "far-pivot")
    best = result.best.fourbar
    far = {"A0": best.input.fixed_pivot, "B0": best.output.fixed_pivot}
    assert len(arrows) >= 2
    centre = complex(sum(xlim) / 2, sum(ylim) / 2)
    for name, pivot in far.items():
        (arrow,) = [a for a in arrows if a.get_text().startswith(name + " ")]
        assert arrow.get_text() == f"{name} ({pivot.real:.4g}, {pivot.imag:.4g})"
        tip = complex(*arrow.xy)
        on_edge = min(abs(tip.real - xlim[0]), abs(tip.real - xlim[1]), abs(tip.imag - ylim[0]), abs(tip.imag - ylim[1]))
        assert on_edge < 1e-9 * max(1, abs(tip))
        # the tip lies on the way from the view's centre to the pivot
        assert abs(np.angle((tip - centre) / (pivot - centre))) < 1e-9
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "pivot outside the view (arrow at the edge)" in labels


def test_legend_lists_only_what_is_drawn():
    from linkage_lab.mechanisms import sample_problem

    fb = example1_mechanism()
    motion = synthesize(sample_problem(fb, 5, 0, np.random.default_rng(1), name="five poses"))
    ax = plotting.plot_result(motion).axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "path points" not in labels and "orientation from Eq. 16 (dotted frame)" not in labels
    assert "poses (frame: x red, y green)" in labels
    assert not any(l.startswith("MOC") or l.startswith("MIC") for l in labels)
    xlim, ylim = ax.get_xlim(), ax.get_ylim()
    for line in ax.lines:  # every entry is an artist at least partly in view (or a proxy)
        if line.get_label() in labels and len(line.get_xydata()):
            assert plotting.in_view(line, xlim, ylim), line.get_label()


def test_position_labels_do_not_collide(examples_dir):
    from dataclasses import replace

    base = load_problem(examples_dir / "example1.json")
    # 10, 11 and 12 nearly on top of each other: digitized points a hair apart
    p10 = base.positions[9]
    crowded = replace(base, positions=base.positions[:10] + tuple(
        replace(q, x=p10.x + 0.01 * k, y=p10.y + 0.008 * k) for k, q in ((1, base.positions[10]), (2, base.positions[11]))))
    for problem in (base, crowded):
        result = synthesize(problem)
        fig = plotting.plot_result(result)
        ax = fig.axes[0]
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        texts = [t for t in ax.texts if t.get_gid() == "position-label"]
        assert sorted(t.get_text() for t in texts) == sorted(str(i + 1) for i in range(len(problem.positions)))
        boxes = [t.get_window_extent(renderer) for t in texts]
        for i, a in enumerate(boxes):
            for b in boxes[i + 1:]:
                assert not a.overlaps(b), (texts[i].get_text(), a, b)


def test_saved_plot_is_150_dpi_and_the_format_of_its_extension(example4, tmp_path):
    from PIL import Image

    plotting.save_result_plot(example4, tmp_path / "a.png")
    with Image.open(tmp_path / "a.png") as im:
        assert im.info["dpi"][0] == pytest.approx(150, abs=0.5)
    plotting.save_result_plot(example4, tmp_path / "a.svg")
    plotting.save_result_plot(example4, tmp_path / "a.pdf")
    assert (tmp_path / "a.svg").read_text().lstrip().startswith("<?xml")
    assert (tmp_path / "a.pdf").read_bytes()[:4] == b"%PDF"


def test_animation_runs_the_linkage_from_position_1_to_the_last(example4, tmp_path):
    from PIL import Image

    best = example4.best
    s = plotting.motion_parameters(best, 30)
    circuit = best.fourbar.circuits()[best.circuit]
    point, _ = circuit.at(s)
    z = example4.problem.z
    # the motion starts at position 1 and ends at the last (Example 4 is met exactly)
    assert abs(point[0] - z[0]) < 1e-3 and abs(point[-1] - z[-1]) < 1e-3
    n = plotting.save_animation(example4, tmp_path / "a.gif", frames=30)
    with Image.open(tmp_path / "a.gif") as im:
        assert n == 30 and im.n_frames == 30
