"""Full frames for the browser: the studio's ipympl canvas sends every frame whole, quickly encoded.

ipympl (and matplotlib's webagg, which it builds on) normally sends the
difference to the previous frame. The browser replaces an image that has not
finished loading by the next one, so under fast drags some differences are
never drawn and the canvas stays wrong for good (matplotlib issue 19116). A
full frame depends on no earlier frame: the last one sent is the one that stays
on screen.

A full frame is a PNG of the whole figure. Pillow's PNG encoder chooses a
filter for every row adaptively, which costs about 8 ms for the studio's
640 x 520 figure even without compression, more than drawing it; the frame's
PNG here (:func:`png_bytes`) uses no filter and zlib's fastest level, about
3 ms, and is as lossless (the browser tests compare its pixels with the
figure's).

Examples
--------
>>> import io, numpy as np
>>> from PIL import Image
>>> rgba = np.random.default_rng(1).integers(0, 256, (5, 7, 4), dtype=np.uint8)
>>> back = np.asarray(Image.open(io.BytesIO(png_bytes(rgba))))
>>> back.shape, bool((back == rgba).all())
((5, 7, 4), True)
"""

from __future__ import annotations

import functools
import struct
import zlib

import numpy as np

__all__ = ["png_bytes", "full_frame_canvas"]

_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _chunk(tag: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data))


def png_bytes(rgba, level: int = 1) -> bytes:
    """A PNG (8-bit RGBA, no row filter, zlib ``level``) of an (h, w, 4) uint8 array.

    Parameters
    ----------
    rgba : array_like, shape (h, w, 4), uint8
        The pixels, top row first (as ``FigureCanvasAgg.buffer_rgba()``).
    level : int
        zlib's compression level: 1, the fastest, makes the studio's frame
        about 40 kB, as small as Pillow's default within 15 %.

    Returns
    -------
    bytes
        The PNG file (PNG specification, 2nd ed., Secs. 5, 9.2, 11.2: filter type 0 on every row).

    Examples
    --------
    >>> png_bytes(np.zeros((1, 1, 4), np.uint8))[:8] == b"\\x89PNG\\r\\n\\x1a\\n"
    True
    """
    rgba = np.asarray(rgba, dtype=np.uint8)
    h, w, depth = rgba.shape
    if depth != 4:
        raise ValueError(f"png_bytes needs RGBA pixels, shape (h, w, 4); got {rgba.shape}")
    rows = np.zeros((h, 1 + 4 * w), dtype=np.uint8)  # each row: its filter type (0, none), then its pixels
    rows[:, 1:] = rgba.reshape(h, 4 * w)
    header = struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0)  # 8 bits, colour type 6 (RGBA), no interlace
    return (_SIGNATURE + _chunk(b"IHDR", header) + _chunk(b"IDAT", zlib.compress(rows.tobytes(), level))
            + _chunk(b"IEND", b""))


@functools.cache
def _full_frame_class():
    from ipympl.backend_nbagg import Canvas

    class FullFrameCanvas(Canvas):
        """ipympl's canvas, every frame sent in full (:func:`png_bytes`)."""

        def get_diff_image(self):
            # webagg's FigureCanvasWebAggCore.get_diff_image, always in full mode
            if not self._png_is_old:
                return None
            pixels = np.asarray(self.get_renderer().buffer_rgba())
            self.set_image_mode("full")
            self._last_buff = pixels.view(np.uint32).squeeze(2).copy()  # ipympl's picture without a browser
            self._force_full = False
            self._png_is_old = False
            return png_bytes(pixels)

        def send_json(self, content):
            # the toolbar's "x=..., y=..." under the mouse shows only in the footer: hidden, it need not
            # travel to the browser on every mouse move, ahead of the frame the move makes
            if content["type"] == "message" and not self.footer_visible:
                return
            super().send_json(content)

    return FullFrameCanvas


def full_frame_canvas(figure):
    """Attach an ipympl canvas that sends every frame in full to ``figure``; returns the canvas.

    The figure is not registered with pyplot (the studio shows its canvas in
    its own box).

    Parameters
    ----------
    figure : matplotlib.figure.Figure

    Returns
    -------
    ipympl.backend_nbagg.Canvas
        An ipywidgets DOMWidget, ``figure.canvas``, with its figure manager.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> figure = Figure((2, 1), dpi=50)
    >>> canvas = full_frame_canvas(figure)
    >>> canvas is figure.canvas, canvas.manager.web_sockets == [canvas]
    (True, True)
    >>> canvas.draw(); canvas.get_diff_image() is None, canvas._current_image_mode  # sent in full
    (True, 'full')
    """
    from ipympl.backend_nbagg import FigureManager

    canvas = _full_frame_class()(figure)
    FigureManager(canvas, 0)
    return canvas
