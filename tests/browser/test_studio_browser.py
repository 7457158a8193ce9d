"""The studio notebook in a real JupyterLab (and Voila) and Chromium: what the browser shows is true.

Each test drives the page with the mouse and keyboard as a person would and
checks the outcome against the kernel: the browser's canvas against the
kernel's figure pixel by pixel, the edited problem and the chosen linkage
against an independent :func:`synthesize` of the same problem.
"""

from __future__ import annotations

import base64
import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE1 = "../data/examples/example1.json"
RESET = f"""
from linkage_lab.synthesis import synthesize as _synth

def _independent():  # what synthesize says of the studio's problem
    try:
        r = _synth(studio.problem)
    except Exception as e:
        return ["refused", str(e)]
    return ["no linkage", r.notes[-1]] if not r.linkages else ["linkage", r.best.mean_path_error]

def _shown():  # what the studio shows
    if studio.result is None:
        return ["refused", studio.message]
    return ["no linkage", studio.message] if studio.linkage is None else ["linkage", studio.linkage.mean_path_error]

studio.load({EXAMPLE1!r}); studio.select_best(); studio.tool = 'move'
"""


@pytest.fixture
def page(studio_page):
    """The shared studio page, back on Example 1 with the move tool."""
    studio_page.kernel(RESET)
    studio_page.settled(studio_page.digest, quiet=1.0)
    return studio_page


def _panel(p) -> str:
    return p.page.locator(".lls-solution").first.inner_text() + "\n" + p.page.locator(".lls-errors").first.inner_text()


def _upload(page, path) -> None:
    """Upload a file through the studio's upload button (the browser's file chooser)."""
    with page.expect_file_chooser() as chooser:
        page.locator(".linkage-studio button", has_text="upload").first.click()
    chooser.value.set_files(str(path))


def _picker(p):
    return p.page.locator(".widget-dropdown", has_text="linkage").locator("select").first


def test_frame_after_fast_drags_equals_kernel_figure(page):
    """After a burst of fast drags (10 moves 30 ms apart, six times) the canvas is the kernel's figure."""
    for k, i in enumerate((3, 6, 2, 9, 4, 0)):
        start = page.position(i)
        sign = 1 if k % 2 == 0 else -1
        page.drag(start, [(sign * 3 * j, 2 * j) for j in range(1, 11)], pause_ms=30)
    page.settled(page.digest)
    moved = page.kernel_json("[p[:2] for p in studio.positions]")
    original = json.loads((page.served / "data/examples/example1.json").read_text())["positions"]
    assert sum(abs(m[0] - o["x"]) > 1e-6 for m, o in zip(moved, original)) == 6  # every drag moved its position
    assert page.differing_pixels() == 0
    # and the frame shows the synthesis of the edited problem
    assert page.kernel_json("_synth(studio.problem).best.mean_path_error == studio.linkage.mean_path_error")
    assert not page.errors, page.errors


def test_release_outside_the_canvas_ends_the_drag(page):
    start = page.position(3)
    box = page.canvas.bounding_box()
    outside = (box["x"] + box["width"] + 150, box["y"] + box["height"] / 2)
    page.drag(start, [(4 * j, 0) for j in range(1, 6)], pause_ms=60, release=outside)
    page.page.wait_for_timeout(500)
    left_at = page.kernel_json("studio.positions[3][:2]")
    # back over the canvas with no button held: the position must not follow the mouse
    mouse = page.page.mouse
    for j in range(6):
        mouse.move(start[0] - 30 - 8 * j, start[1] + 20 + 5 * j)
        page.page.wait_for_timeout(60)
    page.settled(page.digest)
    assert page.kernel_json("studio.positions[3][:2]") == left_at
    assert page.kernel_json("studio.view.drag is None")
    assert page.differing_pixels() == 0


def test_undo_and_redo_restore_problem_and_chosen_linkage(page):
    _picker(page).select_option(index=3)
    page.page.wait_for_function("() => document.querySelector('.lls-solution').innerText.startsWith('linkage 4 of')")
    chosen = page.kernel_json("[list(studio.linkage.dyads), studio.linkage.circuit, studio.linkage.mean_path_error]")
    before = page.kernel_json("studio.problem.to_dict()")
    page.drag(page.position(4), [(3 * j, -2 * j) for j in range(1, 6)], pause_ms=40)
    page.settled(page.digest)
    dragged = page.kernel_json("studio.problem.to_dict()")
    assert dragged != before
    page.page.locator(".linkage-studio button", has_text="undo").first.click()
    page.settled(page.digest)
    assert page.kernel_json("studio.problem.to_dict()") == before
    assert page.kernel_json("[list(studio.linkage.dyads), studio.linkage.circuit, studio.linkage.mean_path_error]") \
        == chosen
    assert _panel(page).startswith("linkage 4 of")
    page.page.locator(".linkage-studio button", has_text="redo").first.click()
    page.settled(page.digest)
    assert page.kernel_json("studio.problem.to_dict()") == dragged
    # Ctrl+Z on the canvas
    box = page.canvas.bounding_box()
    page.page.mouse.click(box["x"] + box["width"] - 4, box["y"] + box["height"] - 4)  # off the axes: focus only
    page.page.keyboard.press("Control+z")
    page.settled(page.digest)
    assert page.kernel_json("studio.problem.to_dict()") == before
    assert page.differing_pixels() == 0


def test_selection_survives_a_resynthesis_that_keeps_it(page):
    _picker(page).select_option(index=3)
    page.page.wait_for_function("() => document.querySelector('.lls-solution').innerText.startsWith('linkage 4 of')")
    chosen = page.kernel_json("[list(studio.linkage.dyads), studio.linkage.circuit]")
    page.drag(page.position(4), [(1, 1), (2, 1), (3, 2)], pause_ms=60)
    page.settled(page.digest)
    # the independent synthesis of the edited problem has that dyad pair and circuit where the studio shows it
    got = page.kernel_json("[studio.notice, studio.linkage_index, list(studio.linkage.dyads), studio.linkage.circuit]")
    assert got[0] is None and got[2:] == chosen
    again = page.kernel_json("(lambda r: [list(r.linkages[studio.linkage_index].dyads), "
                             "r.linkages[studio.linkage_index].circuit])(_synth(studio.problem))")
    assert again == chosen
    assert _panel(page).startswith(f"linkage {got[1] + 1} of")


EXAMPLE3_BARE = ("import json as _j; _p = _j.load(open('../data/examples/example3.json')); "
                 "_p.pop('mixed_constraints'); studio.load(_p)")
EXAMPLE4_BARE = ("import json as _j; _p = _j.load(open('../data/examples/example4.json')); "
                 "_p.pop('motion_constraints'); studio.load(_p)")


def _remove_first_constraint(page) -> None:
    page.page.locator(".lls-constraint-row .lls-remove").first.click()


@pytest.mark.parametrize("setup, tool, pivot, clicks", [
    (EXAMPLE3_BARE, "fixed pivot", None, [(1.0, 2.2)]),
    (EXAMPLE3_BARE, "crank", None, [(1.0, 2.2), (1.2, 0.3)]),
    (EXAMPLE3_BARE, "coupler", None, [(1.2, 0.3)]),
    (EXAMPLE4_BARE, "pivot line", "fixed pivots", [(-1.75, 2.35), (-1.25, 2.65)]),
    (EXAMPLE4_BARE, "pivot line", "moving pivots", [(-2.2, -0.5), (-1.5, -0.5)]),
    (EXAMPLE4_BARE, "pivot point", "fixed pivots", [(-1.5, 2.5)]),
    (EXAMPLE4_BARE, "pivot point", "moving pivots", [(2.0, 1.0)]),
])
def test_constraint_tool_changes_the_result_and_is_removed_alone(page, setup, tool, pivot, clicks):
    page.kernel(setup)
    page.settled(page.digest, quiet=1.0)
    assert page.kernel_json("studio.result is None")
    status = page.page.locator(".lls-status").first
    assert "Refused" in status.inner_text()
    refused, refusal = page.digest(), status.inner_text()
    if pivot is not None:
        page.page.locator(".widget-dropdown", has_text="MOC on").locator("select").first.select_option(label=pivot)
        # a point on both dyads' pivots would be a link of zero length: a point binds one dyad
        dyads = "input dyad" if tool == "pivot point" else "both dyads"
        page.page.locator(".widget-dropdown", has_text="of").locator("select").last.select_option(label=dyads)
    page.tool(tool)
    for k, xy in enumerate(clicks):
        page.click_at(*xy)
        if k == 0 and len(clicks) == 2:
            page.page.wait_for_function("() => document.querySelector('.lls-status').innerText.includes('now click')")
    page.settled(page.digest, quiet=1.0)
    assert page.kernel_json("studio.problem.mixed_constraints.count + len(studio.problem.motion_constraints)") == 1
    shown, independent = page.kernel_json("_shown()"), page.kernel_json("_independent()")
    assert shown[0] == independent[0]  # the studio shows the synthesis of the constrained problem
    if shown[0] == "refused":  # its refusal, with the studio's tools named after it
        assert shown[1].startswith(independent[1])
    else:
        assert shown == independent
    assert page.digest() != refused and status.inner_text() != refusal
    _remove_first_constraint(page)
    page.settled(page.digest, quiet=1.0)
    assert page.kernel_json("studio.problem.mixed_constraints.count + len(studio.problem.motion_constraints)") == 0
    assert page.kernel_json("studio.result is None")
    assert page.differing_pixels() == 0


@pytest.mark.parametrize("setup, tools", [
    (EXAMPLE3_BARE, [("fixed pivot", None, [(1.0, 2.2)]), ("crank", None, [(1.0, 2.2), (1.2, 0.3)])]),
    (EXAMPLE4_BARE, [("pivot line", "fixed pivots", [(-1.75, 2.35), (-1.25, 2.65)]),
                     ("pivot line", "moving pivots", [(-2.2, -0.5), (-1.5, -0.5)])]),
])
def test_constraint_removed_alone_leaves_the_others(page, setup, tools):
    """Two constraints in force; the first one's own remove button takes it away and leaves the second."""
    page.kernel(setup)
    page.settled(page.digest, quiet=1.0)
    for tool, pivot, clicks in tools:
        if pivot is not None:
            page.page.locator(".widget-dropdown", has_text="MOC on").locator("select").first.select_option(label=pivot)
        page.tool(tool)
        for k, xy in enumerate(clicks):
            page.click_at(*xy)
            if k == 0 and len(clicks) == 2:
                page.page.wait_for_function("() => document.querySelector('.lls-status').innerText.includes('now click')")
        page.settled(page.digest, quiet=1.0)
    # the list's descriptions, without the MOC numbers (they count the list afresh)
    listed = "[c[1].split(': ', 1)[1] if c[1].startswith('MOC') else c[1] for c in studio.constraints()]"
    both = page.kernel_json(listed)
    assert len(both) == 2 and page.page.locator(".lls-constraint-row").count() == 2
    _remove_first_constraint(page)
    page.settled(page.digest, quiet=1.0)
    assert page.kernel_json(listed) == both[1:]
    assert page.page.locator(".lls-constraint-row").count() == 1
    shown, independent = page.kernel_json("_shown()"), page.kernel_json("_independent()")
    assert shown[0] == independent[0] and (shown[0] == "refused" or shown == independent)
    assert page.differing_pixels() == 0


def test_files_download_and_upload_in_jupyterlab(page, tmp_path):
    link = page.page.locator("a.lls-download", has_text="download problem").first
    href = link.get_attribute("href")
    assert href.startswith("data:application/json;base64,")
    data = json.loads(base64.b64decode(href.split(",", 1)[1]))
    assert data == page.kernel_json("studio.problem.to_dict()")
    page.page.locator("button", has_text="prepare result").first.click()
    result_link = page.page.locator("a.lls-download", has_text="download result").first
    result_link.wait_for()
    result = json.loads(base64.b64decode(result_link.get_attribute("href").split(",", 1)[1]))
    assert result["linkages"][0]["mean_path_error"] == pytest.approx(page.kernel_json("studio.linkage.mean_path_error"))
    example2 = page.served / "data/examples/example2.json"
    _upload(page.page, example2)
    page.page.wait_for_function("() => document.querySelector('.lls-case').innerText.startsWith('Example 2')")
    assert page.kernel_json("studio.problem.name") == "Example 2"


def test_voila_app_shows_the_studio_only(voila_server, browser_context, tmp_path):
    """``voila notebooks/studio.ipynb``: the studio runs as an app, without the scripted demo cells."""
    page = browser_context.new_page()
    page.goto(voila_server, wait_until="commit")
    page.locator(".jupyter-matplotlib-figure").first.wait_for(timeout=120_000)
    page.locator(".lls-errors").first.wait_for(timeout=120_000)
    panel = page.locator(".lls-errors").first.inner_text()
    from linkage_lab.io import load_problem
    from linkage_lab.synthesis import synthesize

    best = synthesize(load_problem(ROOT / "data/examples/example1.json")).best
    assert f"{best.mean_path_error:.4f}" in panel, panel  # the best linkage of the paper's Example 1
    page.wait_for_timeout(2000)
    text = page.locator("body").inner_text()
    assert "Design studio" in text and "The studio from code" not in text and "43 linkages" not in text
    # a control answers: pick the second linkage
    picker = page.locator(".widget-dropdown", has_text="linkage").locator("select").first
    picker.select_option(index=1)
    page.wait_for_function("() => document.querySelector('.lls-solution').innerText.startsWith('linkage 2 of')")
    # files in the app: download the problem, upload another
    href = page.locator("a.lls-download", has_text="download problem").first.get_attribute("href")
    assert json.loads(base64.b64decode(href.split(",", 1)[1]))["name"] == "Example 1"
    upload = ROOT / "data/examples/example4.json"
    _upload(page, upload)
    page.wait_for_function("() => document.querySelector('.lls-case').innerText.startsWith('Example 4')")
    page.close()
