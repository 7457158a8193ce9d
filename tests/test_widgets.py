"""The design studio, driven through its methods and simulated canvas events (no browser).

Every edit is checked against an independent truth: the same edit made by hand
on the problem's JSON data, synthesized with :func:`synthesize`; the numbers
the studio shows (its result, its panel text and the drawn artists) must be
those of that synthesis.
"""

import copy
import json
import math

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

pytest.importorskip("ipywidgets")

from matplotlib.backend_bases import MouseButton, MouseEvent  # noqa: E402

from linkage_lab import load_problem  # noqa: E402
from linkage_lab.synthesis import classify, synthesize  # noqa: E402
from linkage_lab.errors import LinkageLabError, UnderconstrainedError  # noqa: E402
from linkage_lab.studio import Studio, insertion_index  # noqa: E402
from linkage_lab.studio.report import solution_html  # noqa: E402


def data(examples_dir, name):
    raw = json.loads((examples_dir / name).read_text())
    raw.pop("description", None)
    return raw


def mouse(studio, kind, x, y, held=True):
    """Send a matplotlib mouse event at data point (x, y) through the canvas callbacks.

    A motion event carries the buttons held (the left one unless ``held`` is False), as ipympl sends them.
    """
    px, py = studio.ax.transData.transform((x, y))
    if kind == "motion_notify_event":
        event = MouseEvent(kind, studio.figure.canvas, px, py, buttons=[MouseButton.LEFT] if held else [])
    else:
        event = MouseEvent(kind, studio.figure.canvas, px, py, button=1)
    studio.figure.canvas.callbacks.process(kind, event)


def drag(studio, start, end, steps=3):
    mouse(studio, "button_press_event", *start)
    for k in range(1, steps + 1):
        f = k / steps
        mouse(studio, "motion_notify_event", start[0] + f * (end[0] - start[0]), start[1] + f * (end[1] - start[1]))
    mouse(studio, "button_release_event", *end)


def click(studio, x, y):
    mouse(studio, "button_press_event", x, y)
    mouse(studio, "button_release_event", x, y)


def assert_shows(studio, problem_data, k=0):
    """The studio's result, panel and drawing are those of synthesize(problem_data)."""
    expected = synthesize(load_problem(problem_data))
    got = studio.result
    assert got is not None and studio.message is None
    assert len(got.linkages) == len(expected.linkages) > 0
    for a, b in zip(got.linkages, expected.linkages):
        assert a.dyads == b.dyads and a.circuit == b.circuit
        assert a.mean_path_error == pytest.approx(b.mean_path_error, rel=1e-6, abs=1e-9)
        if b.max_angle_error is None:
            assert a.max_angle_error is None
        else:
            assert a.max_angle_error == pytest.approx(b.max_angle_error, rel=1e-6, abs=1e-9)
    want = expected.linkages[k]
    assert studio.linkage_index == k
    html = solution_html(studio)
    assert f"{want.mean_path_error:.4f}" in html
    if want.max_angle_error is not None:
        assert f"{math.degrees(want.max_angle_error):.2f}°" in html  # the panel's angles are in degrees
    # the drawn coupler curve of the chosen circuit is the expected linkage's curve
    _, pts, _ = want.fourbar.circuits()[want.circuit].sample(360)
    x, y = studio.artists["curves"][want.circuit].get_data()
    assert np.allclose(x[:-1], pts.real, atol=1e-6) and np.allclose(y[:-1], pts.imag, atol=1e-6)
    # the drawn fixed pivots are the linkage's, assembled nearest to position 1
    gx, gy = studio.artists["ground"].get_data()
    fixed = [f for f in want.configuration["fixed"] if f is not None]
    assert np.allclose(gx, [f.real for f in fixed], atol=1e-6) and np.allclose(gy, [f.imag for f in fixed], atol=1e-6)
    return expected


@pytest.fixture
def ex1(examples_dir):
    return data(examples_dir, "example1.json")


def test_default_studio_is_example1(ex1):
    studio = Studio(ui=False)
    assert_shows(studio, ex1)
    # positions drawn as dots and poses as squares
    pose = [p for p in ex1["positions"] if "angle" in p]
    px, py = studio.artists["poses"].get_data()
    assert np.allclose(px, [p["x"] for p in pose]) and np.allclose(py, [p["y"] for p in pose])
    assert len(studio.artists["points"].get_data()[0]) == 12 - len(pose)


def test_drag_a_position_on_the_canvas(ex1):
    studio = Studio(ex1, ui=False)
    start = (ex1["positions"][3]["x"], ex1["positions"][3]["y"])
    end = (-2.3, -2.2)
    drag(studio, start, end)
    got = studio.problem.positions[3]
    assert (got.x, got.y) == pytest.approx(end, abs=1e-9)
    edited = copy.deepcopy(ex1)
    edited["positions"][3].update(x=got.x, y=got.y)
    before = synthesize(load_problem(ex1)).best.mean_path_error
    expected = assert_shows(studio, edited)
    assert expected.best.mean_path_error != pytest.approx(before, rel=1e-6)


def test_turn_a_pose_by_its_handle(ex1):
    studio = Studio(ex1, ui=False)
    p = ex1["positions"][2]
    tip = complex(p["x"], p["y"]) + studio.frame_size * np.exp(1j * p["angle"])
    target = complex(p["x"], p["y"]) + 0.5 * np.exp(1j * 1.0)
    drag(studio, (tip.real, tip.imag), (target.real, target.imag))
    got = studio.problem.positions[2]
    assert (got.x, got.y) == (p["x"], p["y"])
    assert got.angle == pytest.approx(1.0, abs=1e-9)
    edited = copy.deepcopy(ex1)
    edited["positions"][2]["angle"] = got.angle
    assert_shows(studio, edited)


def test_live_drag_is_rate_limited_and_release_resynthesizes(ex1):
    studio = Studio(ex1, ui=False, live_interval=1e6)
    count = studio.updates
    p = ex1["positions"][0]
    mouse(studio, "button_press_event", p["x"], p["y"])
    mouse(studio, "motion_notify_event", 0.2, -1.3)
    assert studio.updates == count  # moved, not yet re-synthesized
    x, y = studio.artists["points"].get_data()
    assert (x[0], y[0]) == pytest.approx((0.2, -1.3))
    mouse(studio, "button_release_event", 0.2, -1.3)
    assert studio.updates == count + 1
    edited = copy.deepcopy(ex1)
    edited["positions"][0].update(x=studio.problem.positions[0].x, y=studio.problem.positions[0].y)
    assert_shows(studio, edited)


def test_angle_slider_turns_the_selected_pose(ex1):
    studio = Studio(ex1, ui=True)
    assert studio.selected == 2  # the first pose
    # the browser echoes the value snapped to the slider's step: the pose must not move
    count = studio.updates
    studio.panel.angle_slider.value = round(studio.panel.angle_slider.value * 2) / 2
    assert studio.updates == count and studio.problem.positions[2].angle == ex1["positions"][2]["angle"]
    studio.panel.angle_slider.value = 14.5  # degrees
    edited = copy.deepcopy(ex1)
    edited["positions"][2]["angle"] = math.radians(14.5)
    assert studio.problem.positions[2].angle == pytest.approx(math.radians(14.5), abs=1e-15)
    assert_shows(studio, edited)


def test_insertion_index_prefers_the_shortest_detour():
    z = [0, 2, 2 + 2j, 2j]
    assert insertion_index(z, 1 - 0.1j) == 1
    assert insertion_index(z, 2.1 + 1j) == 2
    assert insertion_index(z, -0.1 + 1j) == 4  # on the closing chord


def test_add_and_remove_positions_by_clicking(ex1):
    studio = Studio(ex1, ui=False)
    a, b = ex1["positions"][3], ex1["positions"][4]
    mid = ((a["x"] + b["x"]) / 2 - 0.05, (a["y"] + b["y"]) / 2)
    studio.tool = "add"
    click(studio, *mid)
    got = studio.problem.positions[4]
    assert (got.x, got.y, got.angle) == (pytest.approx(mid[0]), pytest.approx(mid[1]), None)
    edited = copy.deepcopy(ex1)
    edited["positions"].insert(4, {"x": got.x, "y": got.y})
    assert_shows(studio, edited)

    studio.tool = "remove"
    count = studio.updates
    click(studio, 3.5, 2.5)  # nowhere near a position: nothing happens
    assert studio.updates == count and len(studio.problem.positions) == 13
    click(studio, ex1["positions"][0]["x"], ex1["positions"][0]["y"])
    del edited["positions"][0]
    assert len(studio.problem.positions) == 12
    assert_shows(studio, edited)


def test_toggle_point_and_pose(ex1):
    studio = Studio(ex1, ui=False)
    before = synthesize(load_problem(ex1))
    eq16 = before.orientation_sets[before.best.orientation_set].orientations[0]
    studio.tool = "point/pose"
    click(studio, ex1["positions"][0]["x"], ex1["positions"][0]["y"])
    edited = copy.deepcopy(ex1)
    edited["positions"][0]["angle"] = float(eq16)
    assert studio.problem.positions[0].angle == pytest.approx(eq16, abs=1e-12)
    assert studio.problem.m == 6
    assert_shows(studio, edited)
    # and a pose back to a point
    click(studio, ex1["positions"][8]["x"], ex1["positions"][8]["y"])
    del edited["positions"][8]["angle"]
    assert studio.problem.positions[8].angle is None
    assert_shows(studio, edited)


def test_refused_then_fixed_pivot_by_click(examples_dir):
    ex3 = data(examples_dir, "example3.json")
    bare = copy.deepcopy(ex3)
    del bare["mixed_constraints"]
    studio = Studio(bare, ui=True)
    with pytest.raises(UnderconstrainedError) as refusal:
        classify(load_problem(bare))
    assert studio.result is None
    assert "add 1 mixed constraint" in studio.message
    assert studio.message.startswith(str(refusal.value))
    # the refusal names the studio's tools, in the status line off the drawing
    assert "fixed pivot, crank or coupler tool" in studio.message
    assert "Refused" in studio.panel.status.value and "add 1 mixed constraint" in studio.panel.status.value
    assert "Refused" in studio.panel.solution.value
    assert all(len(c.get_data()[0]) == 0 for c in studio.artists["curves"])
    assert studio.panel.linkage_picker.options == ()
    studio.panel.tool_buttons.value = "fixed pivot"
    click(studio, 1.0, 2.2)
    fp = studio.problem.mixed_constraints.fixed_pivot
    assert fp == pytest.approx((1.0, 2.2), abs=1e-9)
    edited = copy.deepcopy(bare)
    edited["mixed_constraints"] = {"fixed_pivot": list(fp)}
    assert_shows(studio, edited)
    assert studio.artists["mic"].get_data()[0] == pytest.approx([1.0])
    # the star is a pivot of the drawn linkage: its input dyad carries the MIC
    for lk in studio.result.linkages:
        assert lk.fourbar.input.fixed_pivot == pytest.approx(complex(1.0, 2.2), abs=1e-9)
    assert studio.artists["ground"].get_data()[0][0] == pytest.approx(1.0, abs=1e-9)
    assert "carries the MIC: fixed pivot" in studio.panel.solution.value
    # moving the MIC star by dragging
    studio.tool = "move"
    drag(studio, (1.0, 2.2), (1.2, 2.0))
    assert studio.problem.mixed_constraints.fixed_pivot == pytest.approx((1.2, 2.0), abs=1e-9)
    edited["mixed_constraints"]["fixed_pivot"] = list(studio.problem.mixed_constraints.fixed_pivot)
    assert_shows(studio, edited)
    # the paper's Example 3: the fixed pivot at (1, 3)
    studio.set_fixed_pivot(1.0, 3.0)
    assert_shows(studio, ex3)


def test_line_constraint_with_two_clicks(examples_dir):
    ex4 = data(examples_dir, "example4.json")
    bare = copy.deepcopy(ex4)
    del bare["motion_constraints"]
    studio = Studio(bare, ui=False)
    assert studio.result is None and "motion constraint" in studio.message
    studio.tool = "pivot line"
    # two points of the paper's line through (-4, 1) and (1, 4), inside the view
    a, b = (-4 + 5 * 0.45, 1 + 3 * 0.45), (-4 + 5 * 0.55, 1 + 3 * 0.55)
    click(studio, *a)
    assert studio.result is None and len(studio.artists["first_click"].get_data()[0]) == 1
    click(studio, *b)
    (c,) = studio.problem.motion_constraints
    assert c.type == "fixed_pivot_on_line"
    assert np.allclose(c.through, [a, b], atol=1e-9)
    edited = copy.deepcopy(bare)
    edited["motion_constraints"] = [{"type": "fixed_pivot_on_line", "through": [list(p) for p in c.through]}]
    expected = assert_shows(studio, edited)
    paper = synthesize(load_problem(ex4))  # the same line through other points
    assert expected.best.mean_path_error == pytest.approx(paper.best.mean_path_error, rel=1e-6)
    # bad input is refused with its own message: six conditions leave no dyad to fit
    for k in range(5):
        studio.add_line_constraint((k, 0.0), (k + 1.0, 1.0))
    assert studio.result is None
    assert studio.message.startswith("motion_constraints impose 6 conditions: use at most 5: more leave no dyad to fit")
    assert "remove one with its x in the list of constraints" in studio.message
    studio.clear_motion_constraints()
    assert studio.result is None and "motion constraint" in studio.message


def test_pick_a_dyad_pair_and_play(ex1):
    studio = Studio(ex1, ui=True)
    expected = synthesize(load_problem(ex1))
    labels = [label for label, _ in studio.panel.linkage_picker.options]
    assert len(labels) == len(expected.linkages)
    studio.panel.linkage_picker.value = 3
    want = expected.linkages[3]
    assert studio.linkage.dyads == want.dyads and studio.linkage.circuit == want.circuit
    assert f"dyads {want.dyads[0]} + {want.dyads[1]}" in studio.panel.solution.value
    assert f"{want.mean_path_error:.4f}" in studio.panel.solution.value
    rows = studio.panel.dyad_table.value.split("<tr")[2:]
    marked = [i for i, r in enumerate(rows) if "background" in r]
    assert marked == sorted(want.dyads)
    # the table's pivots are those of the JSON result (README "Result format")
    for i, d in enumerate(expected.to_dict()["dyads"]):
        if d["type"] == "RR":
            assert f"{d['fixed_pivot'][0]:.3f}, {d['fixed_pivot'][1]:.3f}" in rows[i]
            assert f"{d['moving_pivot'][0]:.3f}, {d['moving_pivot'][1]:.3f}" in rows[i]
    gx, gy = studio.artists["ground"].get_data()
    fixed = [f for f in want.configuration["fixed"] if f is not None]
    assert np.allclose(gx, [f.real for f in fixed]) and np.allclose(gy, [f.imag for f in fixed])
    # play: the input link's moving pivot runs round its circle at the loop parameter
    circuit = want.fourbar.circuits()[want.circuit]
    for step in (30, 60):
        studio.panel.phase_slider.index = step
        s = want.errors.parameters[0] + step / 120
        phi, sign = circuit.parameters(np.array([s]))
        conf = want.fourbar.pivots(phi, sign)
        lx, ly = studio.artists["links"].get_data()
        a = conf["moving"][0][0]
        assert (lx[1], ly[1]) == pytest.approx((a.real, a.imag), abs=1e-9)
        # the slider's value is the crank angle of the drawn input link, in degrees
        drawn = math.degrees(math.atan2(ly[1] - ly[0], lx[1] - lx[0])) % 360
        assert float(studio.panel.phase_slider.label.rstrip("°")) == pytest.approx(drawn, abs=0.051)
        assert abs(complex(lx[1], ly[1]) - want.fourbar.input.fixed_pivot) == pytest.approx(want.fourbar.input.length)
        px, py = studio.artists["coupler_edge"].get_data()
        p = conf["point"][0]
        assert (px[2], py[2]) == pytest.approx((p.real, p.imag), abs=1e-9)
    # the pick survives an edit while that dyad pair and circuit still exist
    studio.move_position(0, ex1["positions"][0]["x"] + 1e-4, ex1["positions"][0]["y"])
    assert (studio.linkage.dyads, studio.linkage.circuit) == (want.dyads, want.circuit)


def test_save_and_load_json(ex1, examples_dir, tmp_path):
    studio = Studio(ex1, ui=True)
    studio.move_position(1, -0.5, -1.4)
    studio.set_fixed_pivot(-3.0, 0.0)
    target = tmp_path / "edited.json"
    studio.panel.path_text.value = str(target)
    save_button = studio.panel.save_button
    save_button.click()
    saved = json.loads(target.read_text())
    assert saved["positions"][1] == {"x": -0.5, "y": -1.4}
    assert saved["mixed_constraints"] == {"fixed_pivot": [-3.0, 0.0]}
    assert load_problem(target) == studio.problem
    assert "saved" in studio.panel.file_status.value
    # load another problem through the panel
    studio.panel.path_text.value = str(examples_dir / "example2.json")
    load_button = studio.panel.load_button
    load_button.click()
    assert studio.problem.name == "Example 2"
    assert_shows(studio, data(examples_dir, "example2.json"))
    # and back from the saved file, through the method
    studio.load(target)
    assert studio.problem == load_problem(target)
    saved.pop("name")
    assert_shows(studio, {"name": "Example 1", **saved})
    # a missing file is reported in the panel, the studio stays as it was
    studio.panel.path_text.value = str(tmp_path / "missing.json")
    load_button.click()
    assert "cannot be read" in studio.panel.file_status.value and studio.problem == load_problem(target)


@pytest.mark.filterwarnings("ignore:Passing unrecognized arguments:DeprecationWarning")
def test_widget_box_holds_the_ipympl_canvas(ex1):
    pytest.importorskip("ipympl")
    import ipywidgets
    import matplotlib.pyplot as plt

    matplotlib.use("module://ipympl.backend_nbagg")
    try:
        studio = Studio(ex1, ui=True)
        canvas = studio.figure.canvas
        assert isinstance(canvas, ipywidgets.DOMWidget)
        box = studio.widget
        assert "linkage-studio" in box._dom_classes
        assert canvas in box.children[3].children
        assert studio.panel.tool_buttons.options == ("move", "add", "remove", "point/pose", "fixed pivot", "crank",
                                                     "coupler", "pivot line", "pivot point")
        studio.tool = "pivot line"
        assert studio.panel.tool_buttons.value == "pivot line"
        studio.panel.tool_buttons.value = "add"
        assert studio.tool == "add"
        with pytest.raises(ValueError, match="not one of"):
            studio.tool = "erase"
        assert math.isclose(studio.panel.angle_slider.value, math.degrees(ex1["positions"][2]["angle"] - 2 * math.pi))
        assert_shows(studio, ex1)
    finally:
        plt.close("all")
        matplotlib.use("Agg")


def test_motion_slider_value_is_the_drawn_crank_angle_also_where_the_input_rocks(ex1):
    studio = Studio(ex1, ui=True)
    slider = studio.panel.phase_slider
    rocking = [k for k, lk in enumerate(studio.result.linkages) if lk.fourbar.circuits()[lk.circuit].arc is not None]
    assert rocking  # Example 1 has triple-rockers
    studio.select_linkage(rocking[0])
    arc = studio.linkage.fourbar.circuits()[studio.linkage.circuit].arc
    seen = set()
    for step in range(0, 120, 7):
        slider.index = step
        x, y = studio.artists["links"].get_data()
        drawn = math.degrees(math.atan2(y[1] - y[0], x[1] - x[0]))
        angle, way = slider.label.split("° ")
        assert float(angle) == pytest.approx(drawn % 360, abs=0.051)
        lo, hi = sorted(arc)  # the input rocks within its arc
        assert any(lo - 1e-9 <= math.radians(drawn) + 2 * math.pi * j <= hi + 1e-9 for j in (-1, 0, 1))
        seen.add(way)
    assert seen == {"out", "back"}
    studio.select_best()  # a crank: plain angles, 3 degrees a step from position 1's
    labels = [float(label.rstrip("°")) for label, _ in slider.options]
    assert np.allclose(np.diff(labels) % 360, 3.0, atol=0.11)  # labels to 0.1 degree
    assert labels[0] == pytest.approx(math.degrees(studio.configuration(studio.phase_parameter())["crank"]) % 360,
                                      abs=0.051)


def test_link_labels_sit_beside_their_links_away_from_the_coupler(ex1):
    studio = Studio(ex1, ui=False)
    for k in (0, 1, 3):
        studio.select_linkage(k)
        for s in (0.0, 0.3, 0.7):
            studio.set_phase(s)
            conf = studio.configuration(s)
            (f1, f2), (m1, m2), point = conf["fixed"], conf["moving"], conf["point"]
            plate = (m1 + m2 + point) / 3
            for name, (p, q) in {"input": (f1, m1), "output": (f2, m2), "ground": (f1, f2)}.items():
                x, y = studio.artists["link_labels"][name].get_data()
                w = complex(x[0], y[0])
                d = (q - p) / abs(q - p)
                off = (w - (p + q) / 2) / d  # along the link, across it
                assert off.real == pytest.approx(0, abs=1e-9) and abs(off.imag) == pytest.approx(studio.frame_size)
                assert np.sign(off.imag) != np.sign((((plate - (p + q) / 2)) / d).imag)  # the other side


@pytest.mark.parametrize("k", [0, 1, 5])
def test_fit_view_holds_the_linkage_through_its_whole_motion(ex1, k):
    studio = Studio(ex1, ui=False)
    studio.select_linkage(k)
    studio.fit_view()
    lk = studio.linkage
    circuit = lk.fourbar.circuits()[lk.circuit]
    conf = lk.fourbar.pivots(*circuit.parameters(np.linspace(0, 1, 721)))
    z = np.concatenate([np.atleast_1d(v) for v in (*conf["fixed"], *conf["moving"], conf["point"]) if v is not None])
    z = np.concatenate([z, [complex(p[0], p[1]) for p in studio.positions]])
    (x0, x1), (y0, y1) = studio.ax.get_xlim(), studio.ax.get_ylim()
    assert x0 < z.real.min() and z.real.max() < x1 and y0 < z.imag.min() and z.imag.max() < y1
    assert x1 - x0 < 1.2 * max(np.ptp(z.real), np.ptp(z.imag))  # and not much more


def test_savefig_draws_the_blitted_artists(ex1, tmp_path):
    studio = Studio(ex1, ui=False)
    studio.savefig(tmp_path / "s.png", dpi=40)
    from matplotlib.image import imread

    img = imread(tmp_path / "s.png")
    blue = (np.abs(img[..., 0] - 0.12) < 0.08) & (np.abs(img[..., 2] - 0.71) < 0.08)
    assert blue.sum() > 50  # the coupler curves (C0 blue) are in the saved picture
    assert all(a.get_animated() for a in studio.artists["curves"])


# -- undo, redo and the chosen linkage (the model, no browser) ---------------------------
def test_undo_and_redo_restore_problem_and_chosen_linkage(ex1):
    studio = Studio(ex1, ui=True)
    studio.select_linkage(3)
    chosen = studio.linkage
    before = studio.problem
    studio.add_position(0.3, -1.2)
    studio.set_fixed_pivot(0.5, 2.0)
    assert studio.problem != before
    studio.undo()
    studio.undo()
    assert studio.problem == before
    # the same linkage as before, by its geometry, whatever its rank now
    got = studio.linkage
    assert got.dyads == chosen.dyads and got.circuit == chosen.circuit
    assert got.mean_path_error == chosen.mean_path_error and studio.linkage_index == 3
    assert not studio.panel.undo_button.disabled is False or not studio.can_undo
    studio.redo()
    edited = copy.deepcopy(ex1)
    edited["positions"].insert(1, {"x": 0.3, "y": -1.2})
    assert studio.problem == load_problem(edited)
    studio.redo()
    assert studio.problem.mixed_constraints.fixed_pivot == (0.5, 2.0)
    assert not studio.can_redo and studio.panel.redo_button.disabled
    # a drag is one undo step
    studio.undo()
    studio.undo()
    p = ex1["positions"][3]
    drag(studio, (p["x"], p["y"]), (p["x"] + 0.2, p["y"] - 0.1), steps=5)
    assert studio.problem.positions[3].x == pytest.approx(p["x"] + 0.2)
    studio.undo()
    assert studio.problem == before and studio.linkage_index == 3


def test_selection_is_kept_by_geometry_through_resynthesis(ex1):
    studio = Studio(ex1, ui=False)
    studio.select_linkage(3)
    want = studio.linkage
    # a small move keeps the same dyad pair and circuit: the choice follows it
    studio.move_position(3, ex1["positions"][3]["x"] - 0.04, ex1["positions"][3]["y"] - 0.03)
    edited = copy.deepcopy(ex1)
    edited["positions"][3].update(x=studio.problem.positions[3].x, y=studio.problem.positions[3].y)
    expected = synthesize(load_problem(edited))
    k = studio.linkage_index
    assert studio.notice is None
    assert (expected.linkages[k].dyads, expected.linkages[k].circuit) == (want.dyads, want.circuit)
    assert studio.linkage.mean_path_error == expected.linkages[k].mean_path_error
    # the pivots moved little (the geometry is the identity, not the dyad numbers)
    assert abs(studio.linkage.fourbar.input.fixed_pivot - want.fourbar.input.fixed_pivot) < 0.25
    # an edit that changes the design beyond recognition falls back to the best, and says so
    studio.move_position(0, 3.0, 2.0)
    assert studio.linkage_index == 0 and "gone" in studio.notice
    studio.undo()
    assert (studio.linkage.dyads, studio.linkage.circuit) == (expected.linkages[k].dyads, expected.linkages[k].circuit)
    # "best" follows the best from then on
    studio.select_best()
    studio.move_position(3, ex1["positions"][3]["x"], ex1["positions"][3]["y"])
    assert studio.linkage_index == 0 and studio.choice is None


def test_keys_undo_redo_and_delete(ex1):
    from matplotlib.backend_bases import KeyEvent

    studio = Studio(ex1, ui=False)
    canvas = studio.figure.canvas

    def key(name):
        canvas.callbacks.process("key_press_event", KeyEvent("key_press_event", canvas, name))

    assert studio.selected == 2
    key("delete")
    assert len(studio.problem.positions) == 11 and studio.problem.positions[2].x == ex1["positions"][3]["x"]
    key("ctrl+z")
    assert studio.problem == load_problem(ex1)
    key("ctrl+y")
    assert len(studio.problem.positions) == 11
    # matplotlib's own keys are off: "l" would switch the y axis to a log scale
    key("l")
    assert studio.ax.get_yscale() == "linear"


def test_a_release_outside_the_canvas_ends_the_drag(ex1):
    studio = Studio(ex1, ui=False)
    p = ex1["positions"][3]
    mouse(studio, "button_press_event", p["x"], p["y"])
    mouse(studio, "motion_notify_event", p["x"] + 0.1, p["y"])
    # released outside: the canvas only sees the mouse come back with no button held
    mouse(studio, "motion_notify_event", p["x"] + 0.5, p["y"] + 0.5, held=False)
    assert studio.view.drag is None
    assert studio.problem.positions[3].x == pytest.approx(p["x"] + 0.1)
    mouse(studio, "motion_notify_event", p["x"] + 0.7, p["y"] + 0.7, held=False)
    assert studio.problem.positions[3].x == pytest.approx(p["x"] + 0.1)  # it no longer follows the mouse
    edited = copy.deepcopy(ex1)
    edited["positions"][3]["x"] = studio.problem.positions[3].x
    assert_shows(studio, edited)
    # leaving the canvas while dragging ends the drag there
    from matplotlib.backend_bases import LocationEvent

    mouse(studio, "button_press_event", edited["positions"][3]["x"], p["y"])
    mouse(studio, "motion_notify_event", p["x"] + 0.2, p["y"])
    canvas = studio.figure.canvas
    canvas.callbacks.process("figure_leave_event", LocationEvent("figure_leave_event", canvas, 0, 0))
    assert studio.view.drag is None
    mouse(studio, "motion_notify_event", p["x"] + 0.9, p["y"])
    assert studio.problem.positions[3].x == pytest.approx(p["x"] + 0.2)


# -- every constraint a tool -------------------------------------------------------------
def _example3_bare(examples_dir):
    bare = data(examples_dir, "example3.json")
    del bare["mixed_constraints"]
    return bare


def test_crank_and_coupler_mic_tools(examples_dir):
    bare = _example3_bare(examples_dir)
    studio = Studio(bare, ui=True)
    assert studio.result is None
    studio.tool = "crank"
    click(studio, 1.0, 2.2)
    assert "now click the input moving pivot" in studio.panel.status.value
    click(studio, 1.2, 0.3)
    crank = studio.problem.mixed_constraints.crank
    assert crank.length == pytest.approx(abs(0.2 - 1.9j)) and crank.theta1 == pytest.approx(np.angle(0.2 - 1.9j))
    edited = copy.deepcopy(bare)
    edited["mixed_constraints"] = {"crank": {"length": crank.length, "theta1": crank.theta1, "phi0": 0.0}}
    with_crank = assert_shows(studio, edited)
    assert studio.linkage.fourbar.input.length == pytest.approx(crank.length, rel=1e-9)  # the drawn input link
    assert "MIC crank: length 1.910, direction -84.0°" in studio.panel.constraint_box.children[0].children[1].value
    # removed alone, by its own button: refused again
    studio.panel.constraint_box.children[0].children[0].click()
    assert studio.result is None and studio.problem.mixed_constraints.count == 0
    studio.tool = "coupler"
    click(studio, 1.2, 0.3)
    coupler = studio.problem.mixed_constraints.coupler
    p1 = complex(bare["positions"][0]["x"], bare["positions"][0]["y"])
    assert coupler.r == pytest.approx(abs(p1 - (1.2 + 0.3j)))
    # the tool's inverse: the pivot it implies is where the click was
    assert studio.coupler_pivot() == pytest.approx(1.2 + 0.3j, abs=1e-12)
    edited["mixed_constraints"] = {"coupler": {"r": coupler.r, "alpha": coupler.alpha, "delta": coupler.delta}}
    with_coupler = assert_shows(studio, edited)
    conf = studio.linkage.configuration  # the drawn coupler: its point at distance r from the input moving pivot
    assert abs(conf["point"] - conf["moving"][0]) == pytest.approx(coupler.r, rel=1e-9)
    assert with_coupler.best.mean_path_error != pytest.approx(with_crank.best.mean_path_error, rel=1e-3)


def test_each_moc_tool_changes_the_result_and_is_removed_alone(examples_dir, ex1):
    ex4 = data(examples_dir, "example4.json")
    bare = copy.deepcopy(ex4)
    del bare["motion_constraints"]
    studio = Studio(bare, ui=True)
    assert studio.result is None and "pivot line or pivot point tool" in studio.message
    results = {}
    for pivot, tool, clicks in (("fixed", "pivot line", [(-1.75, 2.35), (-1.25, 2.65)]),
                                ("fixed", "pivot point", [(-1.5, 2.5)]),
                                ("moving", "pivot point", [(2.0, 1.0)]),
                                ("moving", "pivot line", [(-2.2, -0.5), (-1.5, -0.5)])):
        studio.panel.pivot_kind.value = pivot
        studio.tool = tool
        if tool == "pivot point":  # both pivots of a linkage at one point is no linkage: refused, with the fix
            studio.panel.applies.value = "both"
            click(studio, *clicks[0])
            assert studio.problem.motion_constraints == () and "applies_to" in studio.error
            assert "choose the input or the output dyad" in studio.panel.status.value
            studio.panel.applies.value = "input"
        else:
            studio.panel.applies.value = "both"
        for xy in clicks:
            click(studio, *xy)
        (c,) = studio.problem.motion_constraints
        assert c.type == f"{pivot}_pivot_{'on_line' if tool == 'pivot line' else 'at'}"
        edited = copy.deepcopy(bare)
        edited["motion_constraints"] = [c.to_dict()]
        if pivot == "moving":  # moving-frame coordinates of the clicks: P1 and ζ1 of position 1
            p1 = complex(bare["positions"][0]["x"], bare["positions"][0]["y"])
            local = (complex(*clicks[0]) - p1) * np.exp(-1j * bare["positions"][0]["angle"])
            got = complex(*(c.point if c.point is not None else c.through[0]))
            assert got == pytest.approx(local, abs=1e-12)
        try:
            expected = synthesize(load_problem(edited))
        except LinkageLabError as exc:  # the independent synthesis refuses: the studio says the same
            assert studio.result is None and studio.message.startswith(str(exc))
            results[(pivot, tool)] = str(exc)
        else:
            if expected.linkages:
                results[(pivot, tool)] = assert_shows(studio, edited).best.mean_path_error
            else:
                assert studio.linkage is None and studio.message == expected.notes[-1]
                results[(pivot, tool)] = len(expected.dyads)
        studio.remove_constraint(("moc", 0))
        assert studio.problem.motion_constraints == () and studio.result is None
    lines = [results[("fixed", "pivot line")], results[("moving", "pivot line")]]
    assert abs(lines[0] - lines[1]) > 1e-3  # fully constrained (4 positions + 1 row): exact on one of them
    # two constraints, the first removed alone by its button in the list
    studio.add_line_constraint((-1.75, 2.35), (-1.25, 2.65))
    studio.add_motion_constraint("fixed_pivot_at", [(-1.5, 2.5)], applies_to="output")
    assert len(studio.panel.constraint_box.children) == 2
    studio.panel.constraint_box.children[0].children[0].click()
    (c,) = studio.problem.motion_constraints
    assert c.type == "fixed_pivot_at"


def test_messages_count_positions_from_one(ex1):
    studio = Studio(ex1, ui=False)
    p = ex1["positions"][3]
    studio.move_position(4, p["x"], p["y"])  # onto position 4 (index 3)
    with pytest.raises(LinkageLabError) as refusal:
        synthesize(studio.problem)
    assert "positions[4] repeats positions[3]" in str(refusal.value)
    assert studio.result is None and studio.message.startswith("position 5 repeats position 4 ")
    # the canvas labels count from 1 too: label k + 1 sits at position k
    x, y = studio.artists["labels"][4].get_data()
    assert (x[0], y[0]) == (p["x"], p["y"])
    assert studio.artists["labels"][4].get_marker() == "$5$"


def test_savefig_at_another_size_leaves_the_screen_frame_true(ex1, tmp_path):
    """Saving draws the figure at the file's dpi (or on another canvas, SVG); the next frame is the screen's."""
    studio = Studio(ex1, ui=False)
    studio.view.show()
    before = np.asarray(studio.figure.canvas.buffer_rgba()).copy()
    studio.savefig(tmp_path / "small.png", dpi=40)
    studio.savefig(tmp_path / "s.svg")
    assert (tmp_path / "s.svg").read_text().count("<path") > 50
    studio.view.show()
    assert np.array_equal(np.asarray(studio.figure.canvas.buffer_rgba()), before)


# -- the frame first, the panel after it (a drag in a kernel) -----------------------------
def _in_own_loop(coroutine_function):
    """Run an asyncio loop (as a kernel's) in a thread of its own: one may already run in this thread."""
    import asyncio
    import threading

    out = []
    thread = threading.Thread(target=lambda: out.append(asyncio.run(coroutine_function())))
    thread.start()
    thread.join()
    assert out, "the coroutine raised (see the thread's traceback above)"
    return out[0]


def test_a_drag_sends_its_frame_before_the_panel_follows(ex1):
    """In a running asyncio loop (a kernel's) a drag's panel update comes PANEL_DELAY after its frame.

    The frame shows the new synthesis at once; the panel still shows the last one until the
    delay has passed, and then what an independent synthesis of the dragged problem gives.
    An edit made at once (a button) brings the panel up to date at once and drops the pending update.
    """
    import asyncio

    from linkage_lab.studio.app import PANEL_DELAY

    studio = Studio(ex1, ui=True)
    p = ex1["positions"][3]

    async def run():
        shown_before = studio.panel.solution.value
        drag(studio, (p["x"], p["y"]), (p["x"] + 0.05, p["y"] - 0.04))
        moved = studio.problem
        truth = synthesize(moved).best
        frame_now = studio.artists["links"].get_data()
        at_once = studio.panel.solution.value
        await asyncio.sleep(3 * PANEL_DELAY)
        return shown_before, moved, truth, frame_now, at_once, studio.panel.solution.value

    before, moved, truth, (lx, ly), at_once, after = _in_own_loop(run)
    assert moved.positions[3].x == pytest.approx(p["x"] + 0.05)
    assert studio.linkage.mean_path_error == truth.mean_path_error
    assert complex(lx[0], ly[0]) == studio.linkage.configuration["fixed"][0]  # the frame: the new linkage
    assert at_once == before != after  # the panel: the old text until the delay has passed
    assert f"{truth.mean_path_error:.4f}" in after and after == solution_html(studio)

    async def button_after_drag():
        drag(studio, (p["x"] + 0.05, p["y"] - 0.04), (p["x"], p["y"]))
        pending = studio._panel_due is not None
        studio.select_linkage(1)  # at once: the panel follows now, nothing stays pending
        return pending, studio._panel_due, studio.panel.linkage_picker.value

    pending, left, picked = _in_own_loop(button_after_drag)
    assert pending and left is None and picked == 1
    # without a running loop (a script) the panel follows at once; in a thread of its own, since this thread
    # may hold a loop that runs elsewhere (Playwright's sync API keeps one set while the browser tests run)
    import threading

    thread = threading.Thread(target=lambda: drag(studio, (p["x"], p["y"]), (p["x"] + 0.03, p["y"])))
    thread.start()
    thread.join()
    assert studio.positions[3][0] == pytest.approx(p["x"] + 0.03)
    assert studio.panel.solution.value == solution_html(studio) and studio._panel_due is None
