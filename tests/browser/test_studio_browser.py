"""The studio notebook in a real JupyterLab and Chromium: drag a pose, move a control, see it change.

The test serves a copy of the notebooks with one cell added at the end, which
prints where the positions are on the canvas (as fractions of the canvas, from
:meth:`Studio.handle_fractions`), so the mouse can be put on a pose, and the
errors that :func:`synthesize` gives for the notebook's problem.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import time
from pathlib import Path

import pytest


RUN_TIMEOUT = 120_000  # ms: the first kernel start and run of all cells


def _add_probe_cell(path):
    nb = json.loads(path.read_text())
    nb["cells"].append({"cell_type": "code", "execution_count": None, "metadata": {}, "outputs": [],
                        "source": ["import json\n", "print('HANDLES=' + json.dumps(studio.handle_fractions()))\n",
                                   "_ref = synthesize(load_problem('../data/examples/example1.json')).best\n",
                                   "print(f'REF={_ref.mean_path_error:.4f} {_ref.max_angle_error:.4f}')"]})
    path.write_text(json.dumps(nb))


def _panel(page) -> str:
    return page.locator(".lls-errors").first.inner_text() + "\n" + page.locator(".lls-dyads").first.inner_text()


def _canvas_digest(canvas) -> str:
    return hashlib.sha1(canvas.evaluate("c => c.toDataURL()").encode()).hexdigest()


def _shot(page, name):
    """Screenshots for a person to look at, when $STUDIO_SCREENSHOTS names a folder."""
    folder = os.environ.get("STUDIO_SCREENSHOTS")
    if folder:
        Path(folder).mkdir(parents=True, exist_ok=True)
        page.locator(".linkage-studio").first.screenshot(path=str(Path(folder) / f"{name}.png"))


def _settled(page, read, quiet=1.5, timeout=30.0):
    """What ``read`` returns once it has stopped changing for ``quiet`` seconds."""
    deadline = time.monotonic() + timeout
    last, since = read(), time.monotonic()
    while time.monotonic() < deadline:
        page.wait_for_timeout(250)
        now = read()
        if now != last:
            last, since = now, time.monotonic()
        elif time.monotonic() - since >= quiet:
            return now
    pytest.fail(f"the studio kept changing for {timeout:.0f} s")


def _wait_change(page, read, before, what, timeout=30.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        now = read()
        if now != before:
            return now
        page.wait_for_timeout(200)
    pytest.fail(f"{what} did not change within {timeout:.0f} s")


def test_drag_pose_move_slider_and_play(lab_server, browser_context):
    url, token, served = lab_server
    _add_probe_cell(served / "notebooks" / "studio.ipynb")
    page = browser_context.new_page()
    errors = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(f"{url}/lab/tree/notebooks/studio.ipynb?token={token}", wait_until="domcontentloaded")
    page.wait_for_function("() => window.jupyterapp && document.querySelector('.jp-Notebook .jp-Cell')",
                           timeout=RUN_TIMEOUT)
    # wait for the kernel, then run every cell
    page.wait_for_function(
        "() => { const w = window.jupyterapp.shell.currentWidget;"
        " return w && w.sessionContext && w.sessionContext.session && w.sessionContext.session.kernel"
        " && w.sessionContext.session.kernel.connectionStatus === 'connected'; }", timeout=RUN_TIMEOUT)
    page.evaluate("() => window.jupyterapp.commands.execute('notebook:run-all-cells')")
    probe = page.locator(".jp-OutputArea-output", has_text="HANDLES=")
    probe.wait_for(timeout=RUN_TIMEOUT)
    handles = json.loads(re.search(r"HANDLES=(\{.*\})", probe.inner_text()).group(1))
    reference = re.search(r"REF=(\S+) (\S+)", probe.inner_text()).groups()

    figure = page.locator(".jupyter-matplotlib-figure").first
    figure.wait_for(timeout=RUN_TIMEOUT)
    canvas = figure.locator("canvas").first
    canvas.scroll_into_view_if_needed()
    page.locator(".lls-errors").first.wait_for(timeout=RUN_TIMEOUT)
    page.wait_for_timeout(1000)
    panel0, image0 = _panel(page), _canvas_digest(canvas)
    assert "mean path error" in panel0 and "RR" in panel0
    # what the page shows is what synthesize gives for the notebook's problem, untouched by showing it
    panel0 = _settled(page, lambda: _panel(page))
    assert all(v in panel0 for v in reference), (reference, panel0)
    image0 = _canvas_digest(canvas)
    _shot(page, "0-loaded")

    # drag the first pose (position 3) 40 px to the right and 25 px down
    box = canvas.bounding_box()
    fx, fy = handles["positions"][2]
    x0, y0 = box["x"] + fx * box["width"], box["y"] + fy * box["height"]
    page.mouse.move(x0, y0)
    page.mouse.down()
    for k in range(1, 6):
        page.mouse.move(x0 + 8 * k, y0 + 5 * k)
        page.wait_for_timeout(60)
    page.wait_for_timeout(300)
    page.mouse.move(x0 + 41, y0 + 25)
    page.mouse.up()
    _wait_change(page, lambda: _panel(page), panel0, "the errors and dyad table after dragging a pose")
    panel1 = _settled(page, lambda: _panel(page))
    image1 = _settled(page, lambda: _canvas_digest(canvas))
    assert panel1 != panel0 and image1 != image0, "the drag's final update undid the change"
    _shot(page, "1-dragged")

    # move a control: the selected pose's angle slider, by keyboard
    slider = page.locator(".widget-slider", has_text="angle").locator(".noUi-handle").first
    slider.scroll_into_view_if_needed()
    slider.focus()
    for _ in range(5):
        slider.press("ArrowRight")
        page.wait_for_timeout(100)
    panel2 = _wait_change(page, lambda: _panel(page), panel1, "the errors and dyad table after moving the angle slider")
    _wait_change(page, lambda: _canvas_digest(canvas), image1, "the canvas after moving the angle slider")
    assert "mean path error" in panel2
    page.wait_for_timeout(500)
    _shot(page, "2-slider")

    # play the linkage through its motion: the picture keeps changing, the solution does not
    panel2 = _settled(page, lambda: _panel(page))
    image2 = _canvas_digest(canvas)
    play = page.locator(".widget-play button").first
    play.click()
    image3 = _wait_change(page, lambda: _canvas_digest(canvas), image2, "the canvas while playing")
    _wait_change(page, lambda: _canvas_digest(canvas), image3, "the canvas while playing, a later frame")
    page.locator(".widget-play button").nth(1).click()  # stop
    assert _panel(page) == panel2
    assert not errors, errors
    page.close()


def test_voila_app_shows_the_studio(voila_server, browser_context):
    """``voila notebooks/studio.ipynb``: the studio runs as an app and answers the canvas."""
    page = browser_context.new_page()
    page.goto(voila_server, wait_until="commit")
    figure = page.locator(".jupyter-matplotlib-figure").first
    figure.wait_for(timeout=RUN_TIMEOUT)
    page.locator(".lls-errors").first.wait_for(timeout=RUN_TIMEOUT)
    panel = _panel(page)
    # the paper's Example 1, as the notebook's own assert cell computed it
    assert re.search(r"\b0\.0497\b", panel), panel  # the best defect-free linkage (defects.py ranks it first)
    # a control answers: pick the second linkage
    picker = page.locator(".widget-dropdown select").first
    picker.select_option(index=1)
    _wait_change(page, lambda: _panel(page), panel, "the Voila app's panel after picking another linkage")
    page.close()
