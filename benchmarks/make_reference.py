"""Record synthesize() outputs as a reference for tests/test_perf_equivalence.py.

Run once on the code *before* an optimization (it was run on main at 07e032e):

    python benchmarks/make_reference.py tests/data/perf_reference.json

The test then checks that the optimized code gives the same dyads, the same
linkages in the same order and the same errors (to 1e-9).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from linkage_lab import load_problem
from linkage_lab.mechanisms import random_grashof_fourbar, sample_problem
from linkage_lab.synthesis import synthesize

ROOT = Path(__file__).resolve().parents[1]


def reference_problems():
    """The problems the reference covers: the paper's examples and random exact ones."""
    out = [(name, load_problem(ROOT / "data" / "examples" / f"{name}.json"))
           for name in ("example1", "example2", "example3", "example4")]
    rng = np.random.default_rng(6)
    for k, (m, n) in enumerate([(5, 0), (5, 0), (5, 7), (5, 7), (6, 3), (3, 6)]):
        fb = random_grashof_fourbar(rng)
        out.append((f"random{k}-{m}-{n}", sample_problem(fb, m, n, rng)))
    return out


def summary(result) -> dict:
    return {"dyads": [np.asarray(d.q).tolist() for d in result.dyads],
            "linkages": [{"dyads": list(l.dyads), "circuit": l.circuit, "grashof": l.grashof,
                          "mean_path_error": l.mean_path_error, "max_angle_error": l.max_angle_error,
                          "path_errors": np.asarray(l.errors.path_errors).tolist(), "score": l.score}
                         for l in result.linkages],
            "orientations": np.asarray(result.orientations).tolist()}


def main(path: str) -> None:
    ref = {name: summary(synthesize(p)) for name, p in reference_problems()}
    Path(path).write_text(json.dumps(ref, indent=1))


if __name__ == "__main__":
    main(sys.argv[1])
