"""Update latency of the design studio: re-synthesis and redraw of a 12-position problem.

Run ``python benchmarks/studio_latency.py [--repeats N]``. It loads the paper's
Example 1 (5 poses, 7 path points) into a :class:`linkage_lab.studio.Studio`
on matplotlib's Agg canvas, moves one position by a small step many times (each
step a new problem, as a drag makes) and prints the median time of one update:
synthesis, redraw (artists updated with ``set_data`` and blitted onto the kept
background) and their sum, the latency target being 50 ms. It also prints the
time to encode the frame the browser gets: the studio's full-frame PNG
(:func:`linkage_lab.studio.frames.png_bytes`, part of the update in the browser)
beside Pillow's default PNG, which ipympl would use.

``measure_update_latency()`` returns the median update time in seconds, for
other benchmark scripts.
"""

from __future__ import annotations

import argparse
import io
import os
import statistics
import time

import numpy as np


def _studio(ui: bool):
    import matplotlib

    matplotlib.use("Agg")
    from linkage_lab.allocator import keep_heap_slack
    from linkage_lab.studio import EXAMPLE1, Studio

    keep_heap_slack()  # as the studio notebook does

    try:
        return Studio(EXAMPLE1, ui=ui)
    except ImportError:
        return Studio(EXAMPLE1, ui=False)


def measure(repeats: int = 40, ui: bool = True) -> dict:
    """Median seconds of the studio's update over ``repeats`` moves of position 4.

    Returns a dict with ``synthesis``, ``draw``, ``update`` (their sum, as one
    call of ``move_position`` takes), ``cpu`` (the update's CPU time, which a
    busy machine inflates less than the wall time), ``png`` (encoding the frame
    as the studio sends it), ``png_pillow`` (as ipympl's own canvas would) and ``positions``.
    """
    studio = _studio(ui)
    x0, y0 = studio.positions[3][:2]
    synth, draw, update, png, png_pillow, cpu = [], [], [], [], [], []
    from PIL import Image

    from linkage_lab.studio.frames import png_bytes

    for k in range(repeats):
        step = 0.002 * (k % 10 + 1)
        c0, t0 = time.process_time(), time.perf_counter()
        studio.move_position(3, x0 + step, y0 - step)
        update.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
        synth.append(studio.timing["synthesis"])
        draw.append(studio.timing["draw"])
        buf = np.asarray(studio.figure.canvas.buffer_rgba())
        t1 = time.perf_counter()
        png_bytes(buf)
        t2 = time.perf_counter()
        Image.fromarray(buf).save(io.BytesIO(), format="png")
        png.append(t2 - t1)
        png_pillow.append(time.perf_counter() - t2)
    return {"synthesis": statistics.median(synth), "draw": statistics.median(draw),
            "update": statistics.median(update), "png": statistics.median(png),
            "png_pillow": statistics.median(png_pillow), "cpu": statistics.median(cpu),
            "positions": len(studio.positions), "repeats": repeats}


def measure_update_latency(repeats: int = 40) -> float:
    """Median seconds of one studio update (re-synthesis + redraw) of a 12-position problem."""
    return measure(repeats)["update"]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=40)
    args = parser.parse_args(argv)
    m = measure(args.repeats)
    ms = {k: 1e3 * v for k, v in m.items() if k in ("synthesis", "draw", "update", "png", "png_pillow", "cpu")}
    print(f"studio update latency, {m['positions']} positions, median of {m['repeats']}:")
    print(f"  synthesis  {ms['synthesis']:7.1f} ms")
    print(f"  redraw     {ms['draw']:7.1f} ms  (artists + blit)")
    print(f"  update     {ms['update']:7.1f} ms  (target <= 50 ms: {'met' if ms['update'] <= 50 else 'NOT met'})")
    print(f"  update CPU time {ms['cpu']:.1f} ms (load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores)")
    print(f"  frame PNG for the browser {ms['png']:.1f} ms (the studio's full frame; Pillow's default PNG, "
          f"as ipympl encodes: {ms['png_pillow']:.1f} ms)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
