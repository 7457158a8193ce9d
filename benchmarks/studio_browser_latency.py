"""End-to-end latency of the design studio in JupyterLab: mouse-up to the true final image.

Run ``python benchmarks/studio_browser_latency.py [--drags N]`` (needs Debian's
Chromium at /usr/bin/chromium and the ``test`` extra). It starts a JupyterLab
server on a copy of the notebooks, opens ``notebooks/studio.ipynb`` (the
paper's Example 1) in headless Chromium, runs it, and drags positions with the
mouse N times. For each drag it measures, in the browser's clock, the time from
the mouse-up event to the last time the studio's canvas was drawn on (ipympl
copies every frame it receives onto the canvas with ``drawImage``), once the
canvas has stayed unchanged for a second. The drag counts only if that final
image is the kernel's figure pixel by pixel (a true frame); it prints the
median, the range and the kernel's part (the studio's own timing of the
last update's synthesis and drawing, and its CPU time), the target being a median of at
most 60 ms. To say where the time goes it also records when the last frame's
message (the PNG) arrived on the page's websocket: mouse-up to arrival is the
transport both ways plus the kernel's work, arrival to the final ``drawImage``
the browser's part (ipympl's handling: it encodes the previous frame as a
PNG for the notebook file, then decodes the new one and copies it onto the
canvas). Nothing is read from the page in the first 0.6 s after the release:
reading the canvas takes the page's main thread for a few milliseconds and
would hold up the very frames being timed.

The tests' server and browser set-up is shared (``tests/browser/servers.py``).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "browser"))  # servers.py: the browser tests' set-up

TARGET_MS = 60.0

# Records when a websocket message holding a PNG (a frame of the studio's canvas) arrives.
_FRAME_CLOCK = """(() => {
  window.__studioFrames = [];
  const Native = window.WebSocket;
  const png = [0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a];
  function holdsPng(data) {
    if (!(data instanceof ArrayBuffer) || data.byteLength < 1000) return false;
    const b = new Uint8Array(data);
    outer: for (let i = 0; i + 8 <= b.length; i++) {
      for (let j = 0; j < 8; j++) if (b[i + j] !== png[j]) continue outer;
      return true;
    }
    return false;
  }
  window.WebSocket = function (...args) {
    const ws = new Native(...args);
    ws.addEventListener('message', e => { const t = performance.now(); if (holdsPng(e.data)) window.__studioFrames.push(t); });
    return ws;
  };
  window.WebSocket.prototype = Native.prototype;
  Object.assign(window.WebSocket, {CONNECTING: 0, OPEN: 1, CLOSING: 2, CLOSED: 3});
})();"""


def measure(drags: int = 15) -> dict:
    """Latencies (ms) of ``drags`` drags.

    ``latency`` mouse-up to final frame, ``arrival`` mouse-up to the arrival of that frame's
    message, ``kernel`` the last update's synthesis and drawing (wall time), ``cpu`` its CPU
    time up to the frame (synthesis, drawing, frame encoding; the panel follows later),
    ``frames`` how many frames arrived after each mouse-up.
    """
    import servers
    from playwright.sync_api import sync_playwright

    latency, arrival, kernel, cpu, untrue, sent = [], [], [], [], 0, []
    parts = {"synthesis": [], "draw": [], "panel": []}
    with tempfile.TemporaryDirectory() as tmp, sync_playwright() as p:
        base = Path(tmp)
        (base / "lab").mkdir()
        with servers.lab_server(base / "lab") as (url, token, served), servers.chromium(p, base / "profile") as ctx:
            ctx.add_init_script(_FRAME_CLOCK)
            page = servers.StudioPage(ctx, url, token, served)
            for k in range(drags):
                i = (3, 6, 9, 1)[k % 4]
                start = page.position(i)
                sign = 1 if (k // 4) % 2 == 0 else -1
                # a few moves, a pause (the live updates catch up, as when a person aims), one more move, release
                page.page.mouse.move(*start)
                page.page.mouse.down()
                for j in range(1, 5):
                    page.page.mouse.move(start[0] + sign * 2 * j, start[1] + j)
                    page.page.wait_for_timeout(40)
                page.page.wait_for_timeout(300)
                page.page.evaluate("() => { window.__studioDraws.length = 0; window.__studioUps.length = 0;"
                                   " window.__studioFrames.length = 0; }")
                page.page.mouse.move(start[0] + sign * 10, start[1] + 6)
                page.page.mouse.up()
                page.page.wait_for_timeout(600)  # hands off the page while the frames come
                page.settled(page.digest, quiet=1.0)
                ups, draws, frames = page.page.evaluate(
                    "() => [window.__studioUps.slice(), window.__studioDraws.slice(), window.__studioFrames.slice()]")
                after = [t for t in draws if t > ups[-1]]
                if not after or page.differing_pixels() != 0:
                    untrue += 1
                    continue
                latency.append(after[-1] - ups[-1])
                came = [t for t in frames if t <= after[-1]]
                sent.append(sum(t > ups[-1] for t in frames))
                arrival.append(came[-1] - ups[-1] if came else float("nan"))
                timing = page.kernel_json("studio.timing")
                kernel.append(1e3 * (timing["synthesis"] + timing["draw"]))
                cpu.append(1e3 * timing["cpu"])
                for part in parts:
                    parts[part].append(1e3 * timing[part])
            page.page.close()
    return {"latency": latency, "arrival": arrival, "kernel": kernel, "cpu": cpu, "parts": parts, "untrue": untrue,
            "drags": drags, "frames": sent}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--drags", type=int, default=15)
    args = parser.parse_args(argv)
    m = measure(args.drags)
    lat, ker = m["latency"], m["kernel"]
    print(f"studio in JupyterLab (Chromium, headless), Example 1, {m['drags']} drags, "
          f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores:")
    if not lat:
        print("  no drag ended on a true frame")
        return 1
    med = statistics.median(lat)
    print(f"  mouse-up to final frame: median {med:.0f} ms, range {min(lat):.0f}-{max(lat):.0f} ms "
          f"(target <= {TARGET_MS:.0f} ms: {'met' if med <= TARGET_MS else 'NOT met'})")
    print(f"  mouse-up to the arrival of the final frame's message: median {statistics.median(m['arrival']):.0f} ms; "
          f"arrival to final frame drawn: median "
          f"{statistics.median([a - b for a, b in zip(lat, m['arrival'])]):.0f} ms")
    print(f"  kernel's part (release update: synthesis + drawing): median {statistics.median(ker):.0f} ms, "
          f"range {min(ker):.0f}-{max(ker):.0f} ms")
    print("  the last update's parts (wall, medians): " + ", ".join(
        f"{name} {statistics.median(v):.0f} ms" for name, v in m["parts"].items()) + " (draw: with the frame's PNG)")
    print(f"  kernel's CPU time for the last update up to its frame (synthesis, drawing, frame; the panel "
          f"follows it later): median {statistics.median(m['cpu']):.0f} ms")
    print(f"  final frame equal to the kernel's figure: {len(lat)} of {m['drags']} drags; frames arriving after "
          f"the mouse-up: {min(m['frames'])}-{max(m['frames'])}")
    return 0 if m["untrue"] == 0 else 1


if __name__ == "__main__":
    raise SystemExit(main())
