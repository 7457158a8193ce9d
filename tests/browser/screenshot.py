"""The README's picture of the studio: ``python tests/browser/screenshot.py [docs/studio.png]``.

Runs ``voila notebooks/studio.ipynb`` (as a lecturer would), opens it in
headless Chromium at 1400 x 1000, picks the second linkage, fits the view to it (its whole
motion), moves it part way through its motion (the crank angle is the motion slider's value), chooses the crank tool and clicks once (so the status line
shows the hint for the second click), and saves the studio's box as a PNG.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

import servers  # noqa: E402


def main(out: str = "docs/studio.png") -> None:
    from playwright.sync_api import sync_playwright

    with tempfile.TemporaryDirectory() as tmp, sync_playwright() as p:
        base = Path(tmp)
        (base / "voila").mkdir()
        with servers.voila_server(base / "voila") as url, servers.chromium(p, base / "profile") as ctx:
            page = ctx.new_page()
            page.goto(url, wait_until="commit")
            page.locator(".lls-errors").first.wait_for(timeout=servers.RUN_TIMEOUT)
            page.locator(".widget-dropdown", has_text="linkage").locator("select").first.select_option(index=1)
            page.wait_for_function("() => document.querySelector('.lls-solution').innerText.startsWith('linkage 2 of')")
            page.locator(".linkage-studio button", has_text="fit view").first.click()
            page.wait_for_timeout(1000)
            track = page.locator(".lls-motion .noUi-target").first.bounding_box()
            page.mouse.click(track["x"] + 0.3 * track["width"], track["y"] + track["height"] / 2)
            page.locator(".widget-toggle-buttons button", has_text="crank").first.click()
            canvas = page.locator(".jupyter-matplotlib-figure canvas").first
            box = canvas.bounding_box()
            page.mouse.click(box["x"] + 0.2 * box["width"], box["y"] + 0.25 * box["height"])
            page.wait_for_function("() => document.querySelector('.lls-status').innerText.includes('now click')")
            page.mouse.move(box["x"] + box["width"] + 300, box["y"] + 10)  # off the canvas: its toolbar fades out
            page.wait_for_timeout(1500)
            page.locator(".linkage-studio").first.screenshot(path=out)
            page.close()


if __name__ == "__main__":
    main(*sys.argv[1:])
