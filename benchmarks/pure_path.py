"""Pure path refinement over a wide set: errors, defects and CPU time per problem, for before/after comparisons.

Pure path refinement is chaotic (a change at round-off can send a seeded problem to another linkage), so a
change to it is judged by distributions over many problems, not by single seeds. Each problem is solved once
with ``synthesize(p, refine=True, rank_by="error")`` and one JSON line is printed per problem:

- ``set``: ``"random n s"`` (``random_problems(0, n, 8, default_rng(s))``: exact points of random crank-rockers
  over 0.8 of a turn) or ``"digitized n s"`` (the noisy digitized curve of ``tests/test_refine_digitized.py``,
  25 or 35 points with a near-coincident pair),
- ``error``: the best linkage's mean path error over the points' diagonal, ``score`` its score,
- ``defect_free``, ``in_order``, ``good`` (defect-free, in order and sane: ``refine.ranking.good``),
- ``cpu``: CPU time of the call (``time.process_time``, BLAS on one thread),
- ``linkage``: the best four-bar (input then output dyad: fixed pivot x, y, moving pivot x, y, length) and
  ``diagonal`` the points' diagonal, so that ``--summary`` can say where two versions' best linkages differ.

Run one version with it first on ``PYTHONPATH``, the other version alternately, on the same machine at the
same load; ``--summary A.jsonl B.jsonl`` prints the paired table (median, 90 % and largest error; counts of
defective / out-of-order best linkages; median, 90 % and largest CPU time).

    PYTHONPATH=/path/to/before python benchmarks/pure_path.py > before.jsonl
    python benchmarks/pure_path.py > after.jsonl
    python benchmarks/pure_path.py --summary before.jsonl after.jsonl
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

RANDOM = [(n, seed) for n in (8, 12, 25, 40) for seed in (7, 11, 19)]
TIMING = [(40, seed) for seed in (7, 11, 19)]  # at least 24 (0, 40) problems from 3 seeds
DIGITIZED = [(seed, n) for seed in range(1, 9) for n in (25, 35)]


def digitized_curve(seed: int, n: int = 25, gap: float = 0.02, noise: float = 0.003):
    """The noisy digitized curve of tests/test_refine_digitized.py (a copy: benchmarks do not import tests)."""
    from linkage_lab.mechanisms import random_grashof_fourbar
    from linkage_lab.problem import Position, Problem

    rng = np.random.default_rng(seed)
    fb = random_grashof_fourbar(rng)
    c = fb.circuits()[0]
    sense = 1 if seed % 2 else -1
    phi = rng.uniform(0, 2 * np.pi) + sense * np.linspace(0, 0.8 * 2 * np.pi, n)
    z, _ = fb.coupler_pose(phi, c.sign)
    z = z + rng.normal(0, noise, n) + 1j * rng.normal(0, noise, n)
    k = n // 2
    behind, _ = fb.coupler_pose(phi[k] - sense * np.linspace(0, 0.1, 2000), c.sign)
    z[k], z[k + 1] = behind[0], behind[np.argmin(np.abs(np.abs(behind - behind[0]) - gap))]
    return Problem(tuple(Position(float(w.real), float(w.imag)) for w in z))


def problems(which: str):
    from linkage_lab.mechanisms import random_problems

    sets = {"all": RANDOM, "timing": TIMING, "random": RANDOM, "digitized": []}[which]
    for n, seed in sets:
        for i, (_, p) in enumerate(random_problems(0, n, 8, np.random.default_rng(seed))):
            yield f"random {n} {seed}", i, p
    if which in ("all", "digitized"):
        for seed, n in DIGITIZED:
            yield f"digitized {n} {seed}", 0, digitized_curve(seed, n)


def run(which: str) -> None:
    from linkage_lab.refine.ranking import diagonal, good
    from linkage_lab.synthesis import synthesize

    for name, i, p in problems(which):
        c = time.process_time()
        best = synthesize(p, refine=True, rank_by="error").best
        cpu = time.process_time() - c
        d = best.defects
        fb = best.fourbar
        link = [v for dyad in (fb.input, fb.output)
                for v in (dyad.fixed_pivot.real, dyad.fixed_pivot.imag, dyad.moving_pivot.real, dyad.moving_pivot.imag,
                          dyad.length)]
        print(json.dumps({"set": name, "i": i, "error": best.mean_path_error / diagonal(p.z), "score": best.score,
                          "defect_free": bool(d.defect_free), "in_order": bool(d.in_order), "good": good(best, p),
                          "cpu": cpu, "linkage": link, "diagonal": diagonal(p.z)}), flush=True)


def summary(paths) -> None:
    runs = [[json.loads(line) for line in open(path) if line.startswith("{")] for path in paths]
    groups = [("(0, 8)", "random 8 "), ("(0, 12)", "random 12 "), ("(0, 25)", "random 25 "), ("(0, 40)", "random 40 "),
              ("digitized", "digitized ")]
    print("| set | version | problems | median error | 90 % error | largest error | defective | out of order | "
          "not good | CPU median | CPU 90 % | CPU largest |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for label, prefix in groups:
        for path, rows in zip(paths, runs):
            rows = [r for r in rows if r["set"].startswith(prefix)]
            if not rows:
                continue
            e, t = np.array([r["error"] for r in rows]), np.array([r["cpu"] for r in rows])
            count = lambda key: sum(not r[key] for r in rows)
            print(f"| {label} | {os.path.basename(path)} | {len(rows)} | {np.median(e):.2e} | {np.quantile(e, 0.9):.2e} | "
                  f"{e.max():.2e} | {count('defect_free')} | {count('in_order')} | {count('good')} | "
                  f"{np.median(t):.2f} s | {np.quantile(t, 0.9):.2f} s | {t.max():.2f} s |")
    first = {(r["set"], r["i"]): r for r in runs[0]}
    for path, rows in zip(paths[1:], runs[1:]):  # the best linkages against the first file's
        pairs = [(first[(r["set"], r["i"])], r) for r in rows if (r["set"], r["i"]) in first and "linkage" in r]
        pairs = [(a, b) for a, b in pairs if "linkage" in a]
        if pairs:
            gap = [np.abs(np.subtract(a["linkage"], b["linkage"])).max() / a["diagonal"] for a, b in pairs]
            print(f"{os.path.basename(path)}: best linkage as {os.path.basename(paths[0])}'s to 1e-6 of the points' "
                  f"diagonal in {sum(g < 1e-6 for g in gap)} of {len(pairs)}, to 1e-9 in {sum(g < 1e-9 for g in gap)}"
                  + "".join(f"; {b['set']} #{b['i']}: {g:.1e}" for (a, b), g in zip(pairs, gap) if g >= 1e-6))


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--set", default="all", choices=["all", "random", "digitized", "timing"])
    parser.add_argument("--summary", nargs="+", metavar="JSONL")
    args = parser.parse_args()
    if args.summary:
        summary(args.summary)
    else:
        run(args.set)
    sys.exit(0)
