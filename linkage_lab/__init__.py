"""linkage_lab: unified path, motion and mixed synthesis of planar four-bars.

Implements Sharma, Purwar and Ge, "A Motion Synthesis Approach to Solving
Alt-Burmester Problem by Exploiting Fourier Descriptor Relationship Between
Path and Orientation Data", ASME J. Mechanisms Robotics 11 (2019).

The names below are loaded on first use (PEP 562), so that ``import
linkage_lab`` (and the command line's ``--help``) stays light: only the
exceptions are imported eagerly.

Examples
--------
Example 2 of the paper (3 poses, 5 path points) solved: the best linkage, its
mean path error (in the positions' units) and its largest angle error (rad):

>>> import linkage_lab
>>> problem = linkage_lab.load_problem("data/examples/example2.json")
>>> problem.m, problem.n
(3, 5)
>>> best = linkage_lab.synthesize(problem).best
>>> best.grashof, round(best.mean_path_error, 3), round(best.max_angle_error, 3)
('crank-rocker', 0.019, 0.013)
"""

import importlib

from .errors import LinkageLabError, ProblemError, UnderconstrainedError

__version__ = "0.1.0"

#: Public name -> the module that defines it: the records of a task and of its answer, and the entry points.
_HOME = {"Problem": "problem", "validate_problem": "problem", "Position": "records", "MixedConstraints": "records", "MotionConstraint": "records",
         "Crank": "records", "Coupler": "records",
         "load_problem": "io", "save_problem": "io", "load_result": "io", "save_result": "io",
         "Linkage": "results", "SynthesisResult": "results", "Refinement": "results",
         "synthesize": "synthesis", "classify": "synthesis",
         "solve_batch": "batch", "BatchResult": "batch",
         "FourBar": "fourbar", "Dyad": "dyads", "format_report": "report"}

__all__ = ["LinkageLabError", "ProblemError", "UnderconstrainedError", *_HOME, "__version__"]


def __getattr__(name: str):
    home = _HOME.get(name)
    if home is None:
        raise AttributeError(f"module 'linkage_lab' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{home}", __name__), name)
    globals()[name] = value  # found once, then an ordinary attribute
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_HOME))
