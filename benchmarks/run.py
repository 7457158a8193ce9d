"""Benchmarks of linkage-lab: prints a table of medians over repeated runs, with the machine.

    python benchmarks/run.py            # everything (about a minute)
    python benchmarks/run.py --quick    # fewer repeats and smaller batches
    python benchmarks/run.py --profile  # also where the time of one Example 1 synthesis goes

Rows (targets from issue 6):
  a. one full synthesis of Example 1, and its algebraic part alone (fit, MSP, SVD, pencil, dyads);
  b. ``synthesize(..., refine=True)`` on Example 1 (if refinement is available), and on pure path
     problems of 40 exact points of random crank-rockers (8 of each of seeds 7, 11, 19; the median,
     90 % and largest of each one's time, and the median error over the points' diagonal);
  c. one studio update (``benchmarks/studio_latency.py``, if the studio is available);
  d. batch throughput of :func:`linkage_lab.batch.solve_batch`, on one core;
  e. the same problems solved as a user otherwise would: generic nonlinear least squares on
     the four-bar's parameters from random starts (scipy), and pylinkage's motion and path
     synthesis (``pip install -e '.[bench]'``), time and error side by side with the ratio.

These are measurements, not tests: nothing here fails on a slow machine.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))  # studio_latency.py beside this file

from linkage_lab import load_problem  # noqa: E402
from linkage_lab.allocator import keep_heap_slack  # noqa: E402
from linkage_lab.batch import solve_batch, stack_problems  # noqa: E402
from linkage_lab.dyads import motion_constraint_rows  # noqa: E402
from linkage_lab.fourbar import FourBar  # noqa: E402
from linkage_lab.gmanifold import fit_manifold, manifold_rows  # noqa: E402
from linkage_lab.mechanisms import fourbar_from_points, random_problems  # noqa: E402
from linkage_lab.metrics import circuit_errors_many, wrap_angle  # noqa: E402
from linkage_lab.quaternion import to_quaternion  # noqa: E402
from linkage_lab.synthesis import Frame, _dyads_of_set, _poses, classify, synthesize  # noqa: E402

EXAMPLE1 = ROOT / "data" / "examples" / "example1.json"


# -- timing ------------------------------------------------------------------------------------
class Timing(float):
    """Median wall time over the repeats (the float), with the median CPU time of the process as ``cpu``.

    On a shared machine wall time includes waiting for a core; CPU time does not.
    """

    cpu: float


def median_seconds(fn, repeats: int, warmup: int = 2) -> Timing:
    """Median wall and CPU time of ``fn()`` over ``repeats`` runs."""
    for _ in range(warmup):
        fn()
    wall, cpu = [], []
    for _ in range(repeats):
        t, c = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
    out = Timing(np.median(wall))
    out.cpu = float(np.median(cpu))
    return out


def fmt_time(seconds: float) -> str:
    if seconds < 1e-3:
        return f"{seconds * 1e6:.0f} us"
    if seconds < 1:
        return f"{seconds * 1e3:.2f} ms"
    return f"{seconds:.2f} s"


def machine() -> list[str]:
    """What the numbers were measured on."""
    cpu = platform.processor() or "?"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import scipy

    from linkage_lab.allocator import heap_slack

    lines = [f"machine: {cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()}",
             f"python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}"]
    try:
        from threadpoolctl import threadpool_info

        blas = [f"{i['internal_api']} {i.get('version')} ({i.get('architecture')}, {i['num_threads']} threads)"
                for i in threadpool_info() if i.get("user_api") == "blas"]
        lines.append("BLAS: " + (", ".join(blas) or "?"))
    except ImportError:
        lines.append("BLAS: ? (pip install threadpoolctl to see it)")
    env = {k: os.environ[k] for k in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE") if k in os.environ}
    lines.append(f"OpenBLAS variables: {env or 'not set'}; heap slack kept: {(heap_slack() or 0) >> 20} MiB; "
                 f"load average at start: {os.getloadavg()[0]:.2f}")
    return lines


def one_core():
    """A context limiting BLAS to one thread (throughput 'on one core')."""
    try:
        from threadpoolctl import threadpool_limits

        return threadpool_limits(1)
    except ImportError:
        import contextlib

        return contextlib.nullcontext()


# -- a: Example 1 ---------------------------------------------------------------------------------
def algebraic_part(problem):
    """The algebraic stages of synthesize(): fit, MSP, G-manifold SVD, pencil, dyads (no pairing)."""
    classify(problem)
    frame = Frame.of(problem.z)
    local = frame.problem_in(problem)
    C = motion_constraint_rows(local.motion_constraints)
    notes: list[str] = []
    dyads = []
    for sense in (("ccw", "cw") if problem.n > 0 else (None,)):
        for s_, curve, msp, zeta, modulus, fit_z, fit_zeta in _poses(local, sense, local.mixed_constraints, notes):
            fit = fit_manifold(manifold_rows(to_quaternion(fit_z.real, fit_z.imag, fit_zeta)), C)
            dyads += [frame.dyad_out(d) for d in _dyads_of_set(fit, local, notes, str(s_))]
    return dyads


def refine_time(problem, repeats):
    try:
        synthesize(problem, refine=True)
    except (NotImplementedError, TypeError) as exc:
        return None, f"not available ({type(exc).__name__}: {str(exc)[:60]})"
    return median_seconds(lambda: synthesize(problem, refine=True), repeats, warmup=1), ""


def path_refine_time(count: int):
    """Pure path synthesis of 40 exact points, ``refine=True``: ``count`` problems of each of seeds 7, 11 and 19
    (each run once: the refinement is deterministic). Returns the median wall time (with the median CPU time),
    the 90 % quantile and the largest CPU time a problem, and the median mean path error over the diagonal."""
    problems = [p for seed in (7, 11, 19) for _, p in random_problems(0, 40, count, np.random.default_rng(seed))]
    synthesize(problems[0])  # warm up
    wall, cpu, errors = [], [], []
    for p in problems:
        t, c = time.perf_counter(), time.process_time()
        best = synthesize(p, refine=True, rank_by="error").best
        wall.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
        diagonal = abs(complex(np.ptp(p.z.real), np.ptp(p.z.imag)))
        errors.append(best.mean_path_error / diagonal)
    out = Timing(np.median(wall))
    out.cpu = float(np.median(cpu))
    return out, float(np.quantile(cpu, 0.9)), float(np.max(cpu)), float(np.median(errors))


def studio_time(repeats):
    try:
        from studio_latency import measure_update_latency
    except Exception as exc:  # noqa: BLE001 - any import failure means: not built here yet
        return None, f"not available ({type(exc).__name__})"
    return float(measure_update_latency(repeats)), ""


# -- d: batch -------------------------------------------------------------------------------------
SHAPE_POSES = {(5, 0): list(range(5)), (5, 7): [0, 3, 5, 8, 11]}


def shape_problems(m, n, count, rng, noise=0.0):
    return list(random_problems(m, n, count, rng, alternate_sense=False, pose_indices=SHAPE_POSES[(m, n)],
                                noise=noise))


def batch_rows(quick: bool):
    rng = np.random.default_rng(6)
    rows = []
    unique, copies = (500, 4) if quick else (2000, 10)
    for shape, target in (((5, 0), 20000), ((5, 7), 5000)):
        z, a = stack_problems([p for _, p in shape_problems(*shape, unique, rng, noise=0.01)])
        z, a = np.tile(z, (copies, 1)), np.tile(a, (copies, 1))
        with one_core():
            t = median_seconds(lambda: solve_batch(z, a), 3 if quick else 5, warmup=1)
        rate, crate = len(z) / t, len(z) / t.cpu
        rows.append((f"d. batch solve_batch {shape}, {len(z)} problems, 1 core", f"{rate:,.0f}/s", f"{crate:,.0f}/s",
                     f">= {target:,}/s", rate >= target, crate >= target))
        small = solve_batch(z[:100], a[:100])
        with one_core():
            te = median_seconds(lambda: small.evaluate(), 1 if quick else 3, warmup=1)
        rows.append((f"   + evaluate (pairs, circuits, errors) {shape}", f"{100 / te:,.0f}/s", f"{100 / te.cpu:,.0f}/s",
                     "", None, None))
        with one_core():
            td = median_seconds(lambda: small.evaluate(defects=True), 1 if quick else 3, warmup=1)
        rows.append((f"   + evaluate(defects=True) {shape}", f"{100 / td:,.0f}/s", f"{100 / td.cpu:,.0f}/s",
                     "", None, None))
    return rows


# -- e: what a user would otherwise do ---------------------------------------------------------------
def best_errors(fourbars, z, angles):
    """Best (mean path error, max angle error, score) over the circuits of candidate four-bars."""
    size = float(np.sqrt(np.mean(np.abs(z - z.mean()) ** 2)))
    circuits = [c for fb in fourbars for c in fb.circuits()]
    if not circuits:
        return np.inf, np.inf, np.inf
    errs = circuit_errors_many(circuits, z, angles)
    scores = [e.mean_path_error / size + (e.max_angle_error or 0.0) for e in errs]
    e = errs[int(np.argmin(scores))]
    return e.mean_path_error, (e.max_angle_error if e.max_angle_error is not None else np.nan), min(scores)


def scipy_least_squares(problem, starts: int, rng, max_nfev: int = 300):
    """Generic approach: nonlinear least squares on all four-bar parameters and input angles, random starts."""
    from scipy.optimize import least_squares

    from linkage_lab.dyads import Dyad

    z, angles = problem.z, problem.angles
    pose = ~np.isnan(angles)
    center, size = z.mean(), float(np.sqrt(np.mean(np.abs(z - z.mean()) ** 2)))
    N = len(z)

    def build(x):
        A0, am, B0, bm = complex(x[0], x[1]), complex(x[3], x[4]), complex(x[5], x[6]), complex(x[8], x[9])
        return FourBar(Dyad("RR", None, A0, am, abs(x[2])), Dyad("RR", None, B0, bm, abs(x[7])))

    def residuals(x, sign):
        fb = build(x)
        point, zeta = fb.coupler_pose(x[10:], sign)
        r = [(point.real - z.real) / size, (point.imag - z.imag) / size]
        d = wrap_angle(zeta[pose] - angles[pose])
        return np.concatenate(r + [d, np.minimum(fb.discriminant(x[10:]), 0.0)])

    candidates = []
    for _ in range(starts):
        x0 = np.concatenate([
            [center.real + rng.normal() * size, center.imag + rng.normal() * size, rng.uniform(0.2, 1.0) * size],
            rng.normal(size=2) * size,
            [center.real + rng.normal() * size, center.imag + rng.normal() * size, rng.uniform(0.5, 2.0) * size],
            rng.normal(size=2) * size,
            rng.uniform(0, 2 * np.pi) + np.linspace(0, 1.6 * np.pi, N) * rng.choice([-1, 1])])
        sign = rng.choice([-1, 1])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            out = least_squares(residuals, x0, args=(sign,), max_nfev=max_nfev)
        candidates.append(build(out.x))
    return best_errors(candidates, z, angles)


def pylinkage_motion(problem):
    """pylinkage's motion generation on the poses (pylinkage uses at most five); None if not installed."""
    try:
        from pylinkage.synthesis import Pose, motion_generation
    except ImportError:
        return None
    poses = [Pose(p.x, p.y, p.angle) for p in problem.positions if p.angle is not None]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = motion_generation(poses, require_grashof=False, max_solutions=None)
    fbs = [fourbar_from_points(s.ground_pivot_a, s.crank_pivot_b, s.ground_pivot_d, s.coupler_pivot_c,
                               s.coupler_point, poses[0].angle) for s in result.raw_solutions]
    return best_errors(fbs, problem.z, problem.angles)


def pylinkage_path(problem):
    """pylinkage's path generation on the points (no orientations); None if not installed."""
    try:
        from pylinkage.synthesis import path_generation
    except ImportError:
        return None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = path_generation([(p.x, p.y) for p in problem.positions], max_solutions=3)
    fbs = [fourbar_from_points(s.ground_pivot_a, s.crank_pivot_b, s.ground_pivot_d, s.coupler_pivot_c,
                               s.coupler_point or s.coupler_pivot_c, 0.0) for s in result.raw_solutions]
    return best_errors(fbs, problem.z, problem.angles)


def ours(problem, refine=False):
    best = synthesize(problem, refine=refine).best
    if best is None:
        return np.inf, np.inf, np.inf
    return best.mean_path_error, (best.max_angle_error if best.max_angle_error is not None else np.nan), best.score


def ours_batch(problems, kind, rng, batch: int):
    """Per-problem CPU time of solve_batch + evaluate on ``batch`` problems of one kind, and the errors
    of the given ``problems`` (the first rows of the batch; the rest are more seeded problems of the kind).

    The batch ranks by score alone (no defect ranking), as :meth:`BatchResult.evaluate` does.
    """
    m, n, noise = kind
    more = [p for _, p in shape_problems(m, n, max(batch - len(problems), 0), rng, noise=noise)]
    z, a = stack_problems(list(problems) + more)
    with one_core():
        t = median_seconds(lambda: solve_batch(z, a).evaluate(), 3, warmup=1)
    ev = solve_batch(z[:len(problems)], a[:len(problems)]).evaluate()
    errs = np.column_stack([ev.mean_path_error, ev.max_angle_error, ev.score])
    return t.cpu / len(z), np.where(np.isnan(errs[:, :1]), np.inf, errs)


def comparison_rows(quick: bool):
    """(problem, method, CPU seconds per problem, mean path error, max angle error, score, note) rows."""
    rng = np.random.default_rng(19)
    count = 3 if quick else 6
    kinds = {"(5, 0) exact": (5, 0, 0.0), "(5, 0) perturbed": (5, 0, 0.02), "(5, 7) noisy": (5, 7, 0.02)}
    sets = {name: [p for _, p in shape_problems(m, n, count, rng, noise=noise)] for name, (m, n, noise) in kinds.items()}
    sets["Example 1"] = [load_problem(EXAMPLE1)]
    starts = 10 if quick else 20
    methods = [("linkage-lab synthesize", ours, 20),
               ("linkage-lab synthesize(refine=True)", lambda p: ours(p, refine=True), 3),
               (f"scipy least_squares, {starts} random starts", lambda p: scipy_least_squares(p, starts, rng), 1),
               ("pylinkage motion_generation", pylinkage_motion, 1)]
    batch = 200 if quick else 1000

    def row(name, label, t, errs, total):
        missing = int(np.isinf(errs[:, 0]).sum())
        return (name, label, t, np.median(errs[:, 0]), np.median(errs[:, 1]), np.median(errs[:, 2]),
                f"no linkage in {missing} of {total}" if missing else "")

    rows = []
    for name, problems in sets.items():
        for label, fn, repeats in methods:
            if fn(problems[0]) is None:
                rows.append((name, label, None, None, None, None, "not installed (pip install -e '.[bench]')"))
                continue
            t = np.median([median_seconds(lambda: fn(p), repeats, warmup=0).cpu for p in problems])
            rows.append(row(name, label, t, np.array([fn(p)[:3] for p in problems], dtype=float), len(problems)))
        if name in kinds:
            t, errs = ours_batch(problems, kinds[name], rng, batch)
            rows.append(row(name, f"linkage-lab solve_batch, batch of {batch}", t, errs, len(problems)))
    # path synthesis on four points: the practical range of pylinkage's path generation
    path = [replace(p, positions=tuple(replace(q, angle=None) for q in p.positions[:4]))
            for _, p in shape_problems(5, 0, 2 if quick else 3, rng)]
    for label, fn in (("linkage-lab synthesize", ours), ("linkage-lab synthesize(refine=True)",
                                                          lambda p: ours(p, refine=True)),
                      ("pylinkage path_generation", pylinkage_path)):
        if fn(path[0]) is None:
            rows.append(("(0, 4) path", label, None, None, None, None, "not installed (pip install -e '.[bench]')"))
            continue
        t = np.median([median_seconds(lambda: fn(p), 1, warmup=0).cpu for p in path])
        rows.append(row("(0, 4) path", label, t, np.array([fn(p)[:3] for p in path], dtype=float), len(path)))
    return rows


# -- profile --------------------------------------------------------------------------------------
def profile_example1(runs: int = 200) -> str:
    """Where the time of one Example 1 synthesis goes (pyinstrument if installed, else cProfile)."""
    problem = load_problem(EXAMPLE1)
    synthesize(problem)
    try:
        from pyinstrument import Profiler
    except ImportError:
        import cProfile
        import io
        import pstats

        pr = cProfile.Profile()
        pr.enable()
        for _ in range(runs):
            synthesize(problem)
        pr.disable()
        out = io.StringIO()
        pstats.Stats(pr, stream=out).sort_stats("cumulative").print_stats(25)
        return out.getvalue()
    prof = Profiler(interval=0.0002)
    prof.start()
    for _ in range(runs):
        synthesize(problem)
    prof.stop()
    return prof.output_text(unicode=False, color=False)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats, smaller batches")
    parser.add_argument("--profile", action="store_true", help="print a profile of one Example 1 synthesis")
    parser.add_argument("--skip-compare", action="store_true", help="leave out (e), the slow alternatives")
    args = parser.parse_args(argv)
    keep_heap_slack()  # as the command line does (linkage_lab.allocator)
    repeats = 30 if args.quick else 200
    print("\n".join(machine()))
    print()
    problem = load_problem(EXAMPLE1)
    rows = []

    def timed(name, t, target, limit):
        if t is None:
            return (name, "", "", target, None, None)
        return (name, fmt_time(t), fmt_time(t.cpu), target, t <= limit, t.cpu <= limit)

    rows.append(timed("a. Example 1, full synthesis", median_seconds(lambda: synthesize(problem), repeats),
                      "<= 2 ms", 2e-3))
    rows.append(timed("a. Example 1, algebraic part (fit, MSP, SVD, pencil, dyads)",
                      median_seconds(lambda: algebraic_part(problem), repeats), "<= 300 us", 300e-6))
    t, why = refine_time(problem, 5 if args.quick else 20)
    rows.append(timed("b. Example 1, refine=True", t, "<= 50 ms", 50e-3) if t is not None else
                ("b. Example 1, refine=True", why, "", "<= 50 ms", None, None))
    t, cpu90, cpu_max, error = path_refine_time(2 if args.quick else 8)
    rows.append(timed(f"b. pure path (0, 40), refine=True, median of {6 if args.quick else 24} (median error "
                      f"{error:.1e} diagonals)", t, "<= 500 ms", 0.5))
    for label, c in (("90 %", cpu90), ("largest", cpu_max)):
        rows.append((f"b. pure path (0, 40), refine=True, {label} (CPU)", "", fmt_time(c), "<= 500 ms", None,
                     c <= 0.5))
    t, why = studio_time(10 if args.quick else 40)
    rows.append(("c. studio update (re-synthesis + redraw)", fmt_time(t), "", "<= 50 ms", t <= 50e-3, None)
                if t is not None else ("c. studio update (re-synthesis + redraw)", why, "", "<= 50 ms", None, None))
    rows += batch_rows(args.quick)
    width = max(len(r[0]) for r in rows)
    flag = lambda met: "" if met is None else ("yes" if met else "NO")
    print(f"{'task':<{width}}  {'wall median':>14}  {'CPU median':>11}  {'target':>12}  met (wall / CPU)")
    for name, wall, cpu, target, met, cmet in rows:
        if cpu == "" and wall and not wall[0].isdigit():  # a 'not available' note
            print(f"{name:<{width}}  {wall}")
            continue
        print(f"{name:<{width}}  {wall:>14}  {cpu:>11}  {target:>12}  {flag(met)} / {flag(cmet)}")
    if not args.skip_compare:
        print()
        print("e. the same problems solved otherwise: median CPU time per problem, and the median over the "
              "problems of each method's best linkage (same score: mean path error / RMS radius + max angle error)")
        crow = comparison_rows(args.quick)
        print(f"{'problems':<16} {'method':<38} {'CPU time':>10} {'ratio':>8} {'mean path err':>14} "
              f"{'max angle err':>14} {'score':>10}  note")
        base = {name: t for name, label, t, *_ in crow if label == "linkage-lab synthesize" and t is not None}
        for name, label, t, e1, e2, sc, note in crow:
            if t is None:
                print(f"{name:<16} {label:<38} {'-':>10} {'-':>8} {'-':>14} {'-':>14} {'-':>10}  {note}")
                continue
            ratio = t / base[name] if name in base else float("nan")
            print(f"{name:<16} {label:<38} {fmt_time(t):>10} {ratio:>7.2g}x {e1:>14.3g} {e2:>14.3g} {sc:>10.3g}  {note}")
        print()
        print("speed-up at equal or lower error: each alternative's time over the fastest linkage-lab method whose "
              "median score is at most the alternative's and that found a linkage for every problem")
        for name, label, t, _, _, sc, note in crow:
            if label.startswith("linkage-lab") or t is None:
                continue
            ours_ok = [(tl, ll) for n_, ll, tl, _, _, sl, nl in crow if n_ == name and ll.startswith("linkage-lab")
                       and tl is not None and not nl and (sc is None or not np.isfinite(sc) or sl <= sc)]
            if not ours_ok:
                print(f"  {name:<16} {label:<38} none of ours reaches its median score {sc:.3g}")
                continue
            tl, ll = min(ours_ok)
            print(f"  {name:<16} {label:<38} {t / tl:>8.0f}x  (against {ll}){'  [' + note + ']' if note else ''}")
    if args.profile:
        print()
        print(profile_example1())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
