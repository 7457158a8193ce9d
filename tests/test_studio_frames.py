"""The studio's frames for the browser: every frame full, its PNG lossless (linkage_lab.studio.frames)."""

from __future__ import annotations

import io

import matplotlib
import numpy as np
import pytest
from PIL import Image

matplotlib.use("Agg")

from linkage_lab.studio import Studio  # noqa: E402
from linkage_lab.studio.frames import png_bytes  # noqa: E402


def _decoded(data: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(data)).convert("RGBA"))


@pytest.mark.parametrize("shape", [(1, 1), (7, 3), (520, 520), (33, 250)])
def test_png_bytes_is_lossless_on_any_pixels(shape):
    rng = np.random.default_rng(sum(shape))
    rgba = rng.integers(0, 256, (*shape, 4), dtype=np.uint8)
    rgba[: shape[0] // 2, :, 3] = 255  # opaque and translucent rows
    assert np.array_equal(_decoded(png_bytes(rgba)), rgba)


def test_png_bytes_of_the_studio_figure_equals_it_and_pillows_png():
    studio = Studio(ui=False)
    pixels = np.asarray(studio.figure.canvas.buffer_rgba())
    ours = png_bytes(pixels)
    theirs = io.BytesIO()
    Image.fromarray(pixels).save(theirs, format="png")
    assert np.array_equal(_decoded(ours), pixels)
    assert np.array_equal(_decoded(ours), _decoded(theirs.getvalue()))
    assert len(ours) < 1.5 * len(theirs.getvalue())  # about as small as Pillow's default


def test_png_bytes_refuses_other_than_rgba():
    with pytest.raises(ValueError, match=r"needs RGBA pixels, shape \(h, w, 4\)"):
        png_bytes(np.zeros((4, 4, 3), np.uint8))


@pytest.mark.filterwarnings("ignore:Passing unrecognized arguments:DeprecationWarning")
def test_every_frame_sent_to_the_browser_is_full_and_is_the_figure():
    pytest.importorskip("ipympl")
    matplotlib.use("module://ipympl.backend_nbagg")
    try:
        studio = Studio(ui=False)
        canvas = studio.figure.canvas
        sent = []
        canvas.syncing_data_url = False  # as once the browser has said "initialized"
        canvas.send = lambda content, buffers=None: sent.append((content, buffers))  # what goes to the browser
        canvas.draw()
        frames = []
        for k in range(4):  # edits, each a blitted update; a diff frame would differ from the figure
            studio.move_position(3, -2.11 + 0.05 * k, -2.03)
            studio.set_phase(0.1 * k)
            frames += [b[0] for c, b in sent if b]
            assert canvas._current_image_mode == "full"
            assert np.array_equal(_decoded(frames[-1]), np.asarray(canvas.buffer_rgba()))
            sent.clear()
        assert len(frames) >= 8  # every update sent a frame
    finally:
        matplotlib.use("Agg")
