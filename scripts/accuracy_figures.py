"""Print every accuracy target of issue 5, before (algebraic) and after (--refine).

    .venv/bin/python scripts/accuracy_figures.py [--count 20] [--seed 1234 99 7]

Examples 1-4 run through the CLI (``linkage-lab solve --json [--refine]``);
the seeded random problems are exact samples of random Grashof four-bars
(the harness of tests/test_synthesis.py); pure path synthesis at (0, 12) is
measured relative to the points' bounding-box diagonal, with the linkage's
size relative to that diagonal and whether it meets the points in order.
Times per random problem are CPU seconds of this process; the examples'
times are wall-clock seconds of a whole CLI run (start-up included).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from linkage_lab.mechanisms import random_problems
from linkage_lab.refine import diagonal, extent
from linkage_lab.synthesis import synthesize

ROOT = Path(__file__).resolve().parents[1]
PAPER = {"example1": (0.0694, 0.0736), "example2": (0.0226, 0.0106),
         "example3": (0.0948, 0.0389), "example4": (0.0026, 0.0005)}
TARGET = {"example1": (0.0069, 0.0074), "example2": (0.0023, 0.0011),
          "example3": (0.0948, 0.0389), "example4": (0.0026, 0.0005)}


def cli(example: str, refine: bool) -> tuple[dict, float]:
    args = [sys.executable, "-m", "linkage_lab", "solve", str(ROOT / "data" / "examples" / f"{example}.json"), "--json"]
    t = time.perf_counter()
    out = subprocess.run(args + (["--refine"] if refine else []), capture_output=True, text=True, check=True)
    return json.loads(out.stdout)["linkages"][0], time.perf_counter() - t


def random_figures(m: int, n: int, count: int, refine: bool, seed: int = 1234) -> dict:
    rng = np.random.default_rng(seed)
    path, angle, rel, sizes, times, failures, ordered, free = [], [], [], [], [], 0, 0, 0
    for _, p in random_problems(m, n, count, rng):
        t = time.process_time()  # CPU time: other work on the machine does not count
        result = synthesize(p, refine=refine)
        times.append(time.process_time() - t)
        if not result.linkages:
            failures += 1
            continue
        best = result.best
        path.append(best.mean_path_error)
        angle.append(best.max_angle_error or 0.0)
        rel.append(best.mean_path_error / diagonal(p.z))
        sizes.append(extent(best.fourbar) / diagonal(p.z))
        ordered += best.defects.in_order
        free += best.defects.defect_free
    return {"failures": failures, "path": np.median(path), "angle": np.median(angle), "rel": np.median(rel),
            "max_rel": np.max(rel), "size": np.median(sizes), "max_size": np.max(sizes),
            "in_order": ordered, "defect_free": free, "time": np.median(times), "mean_time": np.mean(times),
            "count": count, "rels": rel, "times": times, "sizes": sizes}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--count", type=int, default=20, help="random problems of each shape and seed")
    ap.add_argument("--seed", type=int, nargs="+", default=[1234], help="seeds of the random problems")
    args = ap.parse_args(argv)
    print("Paper examples through the CLI (best linkage; mean path error / max angle error in rad)")
    print(f"{'example':9} {'paper':>16} {'target':>16} {'before':>16} {'after':>16} {'t before':>8} {'t after':>8}")
    for ex in sorted(PAPER):
        b, tb = cli(ex, False)
        a, ta = cli(ex, True)
        f = lambda d: f"{d['mean_path_error']:.4f} / {d['max_angle_error']:.4f}"
        print(f"{ex:9} {PAPER[ex][0]:.4f} / {PAPER[ex][1]:.4f} {TARGET[ex][0]:.4f} / {TARGET[ex][1]:.4f} "
              f"{f(b):>16} {f(a):>16} {tb:7.2f}s {ta:7.2f}s")
    pooled: dict = {}
    for seed in args.seed:
        print()
        print(f"Seeded random exact problems ({args.count} each, seed {seed}); CPU seconds a problem, median and mean")
        print(f"{'(m, n)':8} {'':7} {'fail':>4} {'median path':>11} {'median angle':>12} {'path/diag':>9} "
              f"{'max p/diag':>10} {'size/diag':>9} {'max size':>8} {'in order':>8} {'no defect':>9} "
              f"{'s median':>9} {'s mean':>7}")
        for m, n in ((3, 5), (5, 7), (0, 12)):
            for refine in (False, True):
                r = random_figures(m, n, args.count, refine, seed)
                pool = pooled.setdefault((m, n, refine), {"rels": [], "times": [], "sizes": [], "in_order": 0,
                                                          "failures": 0, "count": 0})
                for k in ("rels", "times", "sizes"):
                    pool[k] += r[k]
                for k in ("in_order", "failures", "count"):
                    pool[k] += r[k]
                print(f"({m}, {n}){'':3} {'refine' if refine else 'before':7} {r['failures']:>4} {r['path']:11.2e} "
                      f"{r['angle']:12.2e} {r['rel']:9.2e} {r['max_rel']:10.2e} {r['size']:9.2f} "
                      f"{r['max_size']:8.2f} {r['in_order']:>5}/{r['count']:<2} {r['defect_free']:>6}/{r['count']:<2} "
                      f"{r['time']:9.3f} {r['mean_time']:7.3f}")

    if len(args.seed) > 1:
        print()
        print(f"Pooled over seeds {' '.join(map(str, args.seed))}: median and max path error / diagonal, "
              "median and max size / diagonal, in order, CPU seconds a problem (median, mean)")
        for (m, n, refine), r in pooled.items():
            print(f"({m}, {n}){'':3} {'refine' if refine else 'before':7} {np.median(r['rels']):9.2e} "
                  f"{np.max(r['rels']):10.2e} {np.median(r['sizes']):9.2f} {np.max(r['sizes']):8.2f} "
                  f"{r['in_order']:>5}/{r['count'] - r['failures']:<3} {np.median(r['times']):7.3f} "
                  f"{np.mean(r['times']):7.3f}")


if __name__ == "__main__":
    main()
