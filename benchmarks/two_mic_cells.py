"""Table 1's two-MIC cells from known mechanisms: how often the best linkage is the source, and the cost.

Cells (1, 4), (1, 5) and (1, 6), with the crank MIC and either the fixed-pivot or the coupler MIC of the
source mechanism (its crank's length and direction at position 1, read off its own configuration there; its
input's fixed pivot; its coupler r and δ - α). Problems: ``random_problems(1, n, 6, default_rng(seed))``
for seeds 21 and 22, over 0.4-0.95 of a turn, every second one clockwise, the pose at position 1 and at
position 2 (24 problems a cell and MIC pair). Each is solved once, ranked as ``--rank-by`` says; printed per
cell: how many best linkages meet every position to 1e-9 (mean path error over the positions' RMS radius,
and max angle error), how many carry both MIC, the median, 90 % and largest error, and the CPU time a solve.

    python benchmarks/two_mic_cells.py --rank-by error
    PYTHONPATH=/path/to/before python benchmarks/two_mic_cells.py --rank-by error
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace

import numpy as np

from linkage_lab.mechanisms import random_problems
from linkage_lab.problem import Coupler, Crank, MixedConstraints
from linkage_lab.synthesis import synthesize

SPAN = (0.4, 0.95)
KINDS = (("fixed_pivot", "crank"), ("crank", "coupler"))
CELLS = ((1, 4), (1, 5), (1, 6))


def source_mic(fb, problem, kinds):
    """The MIC ``kinds`` of the source four-bar ``fb`` (its crank's direction where it meets position 1)."""
    circuit = fb.circuits()[0]
    phi, _ = circuit.parameters(circuit.nearest(problem.z[:1]))
    A0, a = fb.input.fixed_pivot, fb.input.moving_pivot
    return MixedConstraints(
        fixed_pivot=(A0.real, A0.imag) if "fixed_pivot" in kinds else None,
        crank=Crank(fb.input.length, 0.0, float(phi[0])),
        coupler=Coupler(abs(a), 0.0, float(np.angle(-1 / a))) if "coupler" in kinds else None)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rank-by", choices=("quality", "error"), default="error")
    args = parser.parse_args()
    for kinds in KINDS:
        for m, n in CELLS:
            errors, carried, cpu = [], 0, 0.0
            for first_pose in (True, False):
                poses = [0] if first_pose else [1]
                for seed in (21, 22):
                    for fb, p in random_problems(m, n, 6, np.random.default_rng(seed), span=SPAN,
                                                 pose_indices=poses):
                        q = replace(p, mixed_constraints=source_mic(fb, p, kinds))
                        size = np.sqrt(np.mean(np.abs(p.z - p.z.mean()) ** 2))
                        start = time.process_time()
                        result = synthesize(q, rank_by=args.rank_by)
                        cpu += time.process_time() - start
                        if not result.linkages:
                            errors.append(np.inf)
                            continue
                        best = result.best
                        errors.append(max(best.mean_path_error / size, best.max_angle_error or 0.0))
                        carried += set(kinds) <= set(best.mic)
            e = np.array(errors)
            print(f"{' + '.join(kinds):20s} ({m}, {n}): exact {int(np.sum(e < 1e-9))}/{len(e)}, best carries both "
                  f"{carried}, error median {np.median(e):.2e}, 90 % {np.quantile(e, 0.9):.2e}, largest "
                  f"{np.max(e):.2e}, CPU {cpu / len(e) * 1e3:.0f} ms a solve")


if __name__ == "__main__":
    main()
