"""Exceptions raised by linkage_lab.

Two kinds of refusal exist, mirroring the paper's Table 1:

* :class:`ProblemError` -- the input itself is malformed (a key is missing, a
  number is not finite, a constraint has the wrong shape).
* :class:`UnderconstrainedError` -- the input is well formed but the problem
  cannot be solved as posed; the message names the constraint to add.

Both derive from :class:`LinkageLabError`, so a caller can catch one type.
"""

from __future__ import annotations

__all__ = ["LinkageLabError", "ProblemError", "UnderconstrainedError"]


class LinkageLabError(Exception):
    """Base class of every error this package raises on purpose.

    Examples
    --------
    >>> issubclass(ProblemError, LinkageLabError), issubclass(UnderconstrainedError, LinkageLabError)
    (True, True)
    """


class ProblemError(LinkageLabError, ValueError):
    """Bad input: names the offending field and how to fix it.

    Attributes
    ----------
    field : str
        The offending field, as the problem file names it (``positions[2].x``).
    problem : str
        What is wrong with it.
    fix : str
        What to do instead.

    Examples
    --------
    >>> raise ProblemError("positions[2].x", "is NaN", "give a finite number")
    Traceback (most recent call last):
    ...
    linkage_lab.errors.ProblemError: positions[2].x is NaN: give a finite number
    """

    def __init__(self, field: str, problem: str, fix: str = ""):
        self.field = field
        self.problem = problem
        self.fix = fix
        message = f"{field} {problem}" + (f": {fix}" if fix else "")
        super().__init__(message)

    def __reduce__(self):
        # rebuilt from its parts, so it survives pickling (multiprocessing workers, caches)
        return (type(self), (self.field, self.problem, self.fix))


class UnderconstrainedError(LinkageLabError):
    """A cell of Table 1 that needs more constraints (or cannot be solved).

    Attributes
    ----------
    message : str
        The refusal, naming what to add (``str(err)``).
    m, n : int
        Number of poses and of path points.
    needs : dict
        What would make the problem solvable, e.g. ``{"mixed": 1}`` or
        ``{"motion": 1}``; empty for a cell that no constraint can rescue.

    Examples
    --------
    >>> err = UnderconstrainedError("2 poses and 4 path points: add 1 mixed constraint", 2, 4, {"mixed": 1})
    >>> err.needs, str(err)
    ({'mixed': 1}, '2 poses and 4 path points: add 1 mixed constraint')
    """

    def __init__(self, message: str, m: int, n: int, needs: dict | None = None):
        self.m = m
        self.n = n
        self.needs = dict(needs or {})
        super().__init__(message)

    def __reduce__(self):
        return (type(self), (str(self), self.m, self.n, self.needs))
