"""Command line: ``linkage-lab solve FILE`` and ``linkage-lab export RESULT.json``.

Only :mod:`argparse` and the package's errors are imported to print the help;
numpy, scipy and matplotlib are imported when a command runs, so that
``linkage-lab --help`` answers about as fast as Python starts numpy.

Exit codes: 0 solved (at least one linkage), 2 refused or invalid input (bad
problem file, unwritable output path, unknown image format; one line on stderr
says what to fix), 3 the problem was solved but no linkage was found (the
report's notes say why).
"""

from __future__ import annotations

import argparse
import math
import os
import sys

from .allocator import keep_heap_slack
from .errors import LinkageLabError

__all__ = ["EPILOG", "EXIT_SOLVED", "EXIT_INVALID", "EXIT_NO_LINKAGE", "CommandError", "check_writable",
           "image_format", "animation_writer", "angle_warnings", "main"]

EXIT_SOLVED, EXIT_INVALID, EXIT_NO_LINKAGE = 0, 2, 3

EPILOG = """\
examples:
  linkage-lab solve data/examples/example1.json
  linkage-lab solve data/examples/example2.json --rank 2 --plot ex2.svg --animate ex2.gif
  linkage-lab solve data/examples/example2.json --out ex2.json
  linkage-lab export ex2.json --svg ex2-parts.svg --dxf ex2-parts.dxf

units: coordinates and lengths in the problem's own unit; angles in radians
(counter-clockwise from the x axis).

exit codes: 0 solved, 2 refused or invalid input (one line on stderr says what
to fix), 3 solved but no linkage found (the notes say why).
"""


class CommandError(Exception):
    """A command line that cannot be carried out; its message is the one line printed.

    Examples
    --------
    >>> image_format("figure")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    linkage_lab.cli.CommandError: --plot figure has no extension: add one to name the format (...png...)
    """


def _parser() -> argparse.ArgumentParser:
    from . import __version__

    parser = argparse.ArgumentParser(
        prog="linkage-lab", formatter_class=argparse.RawDescriptionHelpFormatter, epilog=EPILOG,
        description="Unified path, motion and mixed (Alt-Burmester) synthesis of planar four-bars.")
    parser.add_argument("--version", action="version", version=f"linkage-lab {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="{solve,export}")
    solve = sub.add_parser("solve", help="synthesize four-bars for a problem file (JSON)", epilog=EPILOG,
                           formatter_class=argparse.RawDescriptionHelpFormatter,
                           description="Synthesize four-bars for the poses and path points of a problem file "
                                       "and report them ranked, best first.")
    solve.add_argument("file", help="problem file (JSON), e.g. data/examples/example1.json")
    solve.add_argument("--json", action="store_true", help="print the result as one JSON object")
    solve.add_argument("--refine", action="store_true",
                       help="re-parametrize from the crank angles and refine the best candidates by nonlinear "
                            "least squares")
    solve.add_argument("--rank-by", choices=("quality", "error"), default="quality",
                       help="after defect-free first and keeping every given MIC, rank linkages by the design "
                            "score (errors, transmission angle, size) or by the errors alone")
    solve.add_argument("--rank", type=_positive_int, default=1, metavar="N",
                       help="report, draw and animate the N-th linkage of the ranking (default 1, the best)")
    solve.add_argument("--plot", metavar="OUT.png",
                       help="draw the positions and the chosen linkage; the format follows the extension "
                            "(png, svg, pdf, ... : any that matplotlib writes; 150 dpi)")
    solve.add_argument("--animate", metavar="OUT.gif",
                       help="the chosen linkage moving from position 1 to the last, as .gif (Pillow) "
                            "or .mp4 (needs ffmpeg)")
    solve.add_argument("--out", metavar="RESULT.json",
                       help="also write the --json result to a file (atomically: an existing file is never "
                            "truncated)")
    export = sub.add_parser("export", help="the linkage of a result file as parts to make (SVG, DXF)",
                            formatter_class=argparse.RawDescriptionHelpFormatter, epilog=EPILOG,
                            description="Each link of a linkage as an outline with pin holes at its joints, "
                                        "the ground as a base plate with its two fixed pivots: SVG for a laser "
                                        "cutter, DXF for CAD. Lengths in the problem's unit.")
    export.add_argument("result", help="result file written by `linkage-lab solve ... --out RESULT.json`")
    export.add_argument("--rank", type=_positive_int, default=1, metavar="N",
                        help="export the N-th linkage of the ranking (default 1, the best)")
    export.add_argument("--svg", metavar="FILE.svg", help="write the parts as SVG (outlines and holes, no fill)")
    export.add_argument("--dxf", metavar="FILE.dxf", help="write the parts as DXF (needs the `cad` extra: ezdxf)")
    export.add_argument("--width", type=_positive_float, metavar="W",
                        help="link width, in the problem's unit (default: a fifth of the shortest link)")
    export.add_argument("--hole", type=_positive_float, metavar="D",
                        help="pin-hole diameter, in the problem's unit (default: half the link width)")
    export.add_argument("--unit", choices=("mm", "cm", "in"), default="mm",
                        help="what one unit of the problem is in the files (default mm)")
    return parser


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number: give 1, 2, ...") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value} is not a rank: ranks start at 1 (the best)")
    return value


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"{text} is not a positive length")
    return value


# -- output paths, checked before any work --------------------------------------------
def check_writable(path: str, option: str) -> None:
    """Refuse an output path whose folder is missing or not writable (before solving).

    Parameters
    ----------
    path : str
        The output file.
    option : str
        The option that gave it (``--plot``, ``--out``, ...), named in the message.

    Raises
    ------
    CommandError
        Naming the option, the path and the fix.

    Examples
    --------
    >>> check_writable("no-such-folder/result.json", "--out")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    linkage_lab.cli.CommandError: --out no-such-folder/result.json cannot be written: folder .../no-such-folder does not exist; ...
    """
    folder = os.path.dirname(os.path.abspath(path))
    if os.path.isdir(path):
        raise CommandError(f"{option} {path} is a folder: give a file name")
    if not os.path.isdir(folder):
        raise CommandError(f"{option} {path} cannot be written: folder {folder} does not exist; "
                           "create it or choose another path")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise CommandError(f"{option} {path} cannot be written: folder {folder} is not writable; "
                           "choose another path")
    if os.path.exists(path) and not os.access(path, os.W_OK):
        raise CommandError(f"{option} {path} cannot be written: the file is read-only; choose another path")


def image_format(path: str) -> str:
    """The image format of ``path`` by its extension, one that matplotlib writes.

    Parameters
    ----------
    path : str
        The ``--plot`` file.

    Returns
    -------
    str
        The format, lower case.

    Raises
    ------
    CommandError
        Without an extension or with one matplotlib cannot write; lists those it can.

    Examples
    --------
    >>> image_format("example2.PNG"), image_format("example2.svg")
    ('png', 'svg')
    """
    from matplotlib.backend_bases import FigureCanvasBase

    supported = FigureCanvasBase.get_supported_filetypes()
    ext = os.path.splitext(path)[1].lower().lstrip(".")
    known = ", ".join(sorted(supported))
    if not ext:
        raise CommandError(f"--plot {path} has no extension: add one to name the format ({known})")
    if ext not in supported:
        raise CommandError(f"--plot {path}: matplotlib cannot write .{ext}; use one of {known}")
    return ext


def animation_writer(path: str) -> str:
    """The matplotlib animation writer for ``path``: "pillow" for .gif, "ffmpeg" for .mp4.

    Parameters
    ----------
    path : str
        The ``--animate`` file.

    Returns
    -------
    str
        The writer's name.

    Raises
    ------
    CommandError
        For another extension, or .mp4 without ffmpeg on the PATH.

    Examples
    --------
    >>> animation_writer("motion.gif")
    'pillow'
    >>> animation_writer("motion.avi")
    Traceback (most recent call last):
    ...
    linkage_lab.cli.CommandError: --animate motion.avi: give a .gif (or .mp4, with ffmpeg) file
    """
    ext = os.path.splitext(path)[1].lower()
    if ext == ".gif":
        return "pillow"
    if ext == ".mp4":
        from matplotlib.animation import writers

        if not writers.is_available("ffmpeg"):
            raise CommandError(f"--animate {path}: writing .mp4 needs ffmpeg on the PATH; install it or write .gif")
        return "ffmpeg"
    raise CommandError(f"--animate {path}: give a .gif (or .mp4, with ffmpeg) file")


# -- warnings about likely mistakes -----------------------------------------------------
def angle_warnings(problem) -> list[str]:
    """Angles outside [-2π, 2π]: most likely degrees given where radians are meant.

    Parameters
    ----------
    problem : Problem

    Returns
    -------
    list of str
        One warning a suspicious angle (pose angles, the crank and coupler MIC's angles).

    Examples
    --------
    >>> from linkage_lab import Problem
    >>> p = Problem.from_dict({"positions": [{"x": 0, "y": 0, "angle": 50}, {"x": 1, "y": 1}]})
    >>> angle_warnings(p)
    ['positions[0].angle is 50 rad (2865 degrees); angles are in radians: did you mean 0.8727 (50 degrees)?']
    """
    named = [(f"positions[{i}].angle", p.angle) for i, p in enumerate(problem.positions) if p.angle is not None]
    mic = problem.mixed_constraints
    if mic.crank is not None:
        named += [("mixed_constraints.crank.theta1", mic.crank.theta1), ("mixed_constraints.crank.phi0", mic.crank.phi0)]
    if mic.coupler is not None:
        named += [("mixed_constraints.coupler.alpha", mic.coupler.alpha),
                  ("mixed_constraints.coupler.delta", mic.coupler.delta)]
    return [f"{name} is {value:g} rad ({math.degrees(value):.0f} degrees); angles are in radians: "
            f"did you mean {math.radians(value):.4f} ({value:g} degrees)?"
            for name, value in named if abs(value) > 2 * math.pi]


# -- the commands ---------------------------------------------------------------------------
def _solve(args, say) -> int:
    for option in ("plot", "animate", "out"):
        path = getattr(args, option)
        if path is not None:
            check_writable(path, f"--{option}")
    if args.plot:
        image_format(args.plot)
    if args.animate:
        writer = animation_writer(args.animate)
    from .io import load_problem, save_result
    from .synthesis import synthesize

    problem = load_problem(args.file)
    for warning in angle_warnings(problem):
        print(f"linkage-lab: warning: {warning}", file=sys.stderr)
    result = synthesize(problem, refine=args.refine, rank_by=args.rank_by)
    found = len(result.linkages)
    if found and args.rank > found:
        raise CommandError(f"--rank {args.rank}: only {found} linkage{'s' if found > 1 else ''} found; "
                           f"choose 1 to {found}")
    rank = args.rank - 1
    written = []
    if args.out:
        try:
            save_result(result, args.out)
        except OSError as exc:
            raise CommandError(f"--out {args.out} cannot be written ({exc.strerror or type(exc).__name__}); "
                               "check the path") from None
        written.append(f"Result written to {args.out}")
    if args.plot:
        from .plotting import save_result_plot

        save_result_plot(result, args.plot, linkage=rank if found else 0)
        written.append(f"Plot written to {args.plot}" + ("" if found else " (positions only: no linkage)"))
    if args.animate:
        if found:
            from .plotting import save_animation

            frames = save_animation(result, args.animate, linkage=rank, writer=writer)
            written.append(f"Animation written to {args.animate} ({frames} frames)")
        else:
            written.append(f"No animation written to {args.animate}: no linkage")
    if args.json:
        import json

        say(json.dumps(result.to_dict(), indent=1))
        for line in written:
            print(f"linkage-lab: {line[0].lower()}{line[1:]}", file=sys.stderr)
    else:
        from .report import format_report

        say(format_report(result, chosen=rank))
        if written:
            say("\n" + "\n".join(written))
    return EXIT_SOLVED if found else EXIT_NO_LINKAGE


def _export(args, say) -> int:
    if not (args.svg or args.dxf):
        raise CommandError("export: nothing to write; give --svg FILE.svg and/or --dxf FILE.dxf")
    for option in ("svg", "dxf"):
        path = getattr(args, option)
        if path is not None:
            check_writable(path, f"--{option}")
    from . import export

    if args.dxf:
        export.require_ezdxf()
    from .io import load_result

    data = load_result(args.result)
    parts = export.linkage_parts(data, rank=args.rank, width=args.width, hole=args.hole)
    if args.svg:
        export.write_svg(parts, args.svg, unit=args.unit)
        say(f"Parts written to {args.svg} (SVG, {len(parts.links)} links and a base plate, unit {args.unit})")
    if args.dxf:
        export.write_dxf(parts, args.dxf, unit=args.unit)
        say(f"Parts written to {args.dxf} (DXF, {len(parts.links)} links and a base plate, unit {args.unit})")
    say(f"link width {parts.width:.4g}, pin holes {parts.hole:.4g} across")
    return EXIT_SOLVED


def _say(text: str) -> None:
    print(text, flush=True)


def main(argv=None) -> int:
    """Entry point; returns the exit code (0 solved, 2 refused or invalid input, 3 no linkage found).

    Parameters
    ----------
    argv : list of str, optional
        The arguments (``sys.argv[1:]`` when None).

    Returns
    -------
    int
        The exit code.

    Examples
    --------
    Example 2 solved, the report's first line; a missing file is refused in one line
    on standard error, with exit code 2:

    >>> import contextlib, io
    >>> out = io.StringIO()
    >>> with contextlib.redirect_stdout(out):
    ...     code = main(["solve", "data/examples/example2.json"])
    >>> code, out.getvalue().splitlines()[0]
    (0, 'Example 2: 3 poses, 5 path points; Table 1 cell (3, 5): FD')
    >>> main(["solve", "no-such-problem.json"])
    2
    """
    args = _parser().parse_args(argv)
    keep_heap_slack()  # a program's allocator setting, not the library's (linkage_lab.allocator)
    try:
        return (_solve if args.command == "solve" else _export)(args, _say)
    except (LinkageLabError, CommandError) as exc:
        print(f"linkage-lab: {exc}", file=sys.stderr)
        return EXIT_INVALID
    except BrokenPipeError:
        # the reader has gone (`linkage-lab solve ... --json | head`): stop quietly; point
        # stdout at /dev/null so that the interpreter's final flush does not fail again
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_SOLVED


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
