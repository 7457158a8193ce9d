"""The exercises' helpers: answers checked with a hint, numbers printed stably, a motor-drivable pick.
"""

from __future__ import annotations

import numpy as np

__all__ = ["best_crank_linkage", "check_answer", "fmt"]


def best_crank_linkage(result):
    """Index and linkage of the best-ranked linkage whose input turns fully (a motor can drive it).

    Parameters
    ----------
    result : SynthesisResult

    Returns
    -------
    index : int or None
        In ``result.linkages``; None when no candidate has a full-turn input.
    linkage : Linkage or None

    Examples
    --------
    >>> from linkage_lab import load_problem
    >>> from linkage_lab.synthesis import synthesize
    >>> i, lk = best_crank_linkage(synthesize(load_problem("data/examples/example2.json")))
    >>> i, lk.grashof
    (0, 'crank-rocker')
    """
    for i, lk in enumerate(result.linkages):
        if lk.fourbar.input_turns_fully():
            return i, lk
    return None, None


def check_answer(name: str, answer, expected, tol: float = 1e-3, hint: str = "") -> str:
    """Check an exercise answer against the value computed by the package.

    Numbers (or arrays) compare within ``tol``, anything else by equality.
    Returns a one-line verdict; raises AssertionError with the hint when wrong,
    so a notebook's checks stop at the first wrong answer.

    Parameters
    ----------
    name : str
        The exercise's name, in the verdict.
    answer
        The student's value (None or ``...``: not answered yet).
    expected
        The package's value.
    tol : float
        Largest accepted difference of numbers (complex too).
    hint : str
        Printed with a wrong answer.

    Returns
    -------
    str
        ``"name: correct"``.

    Raises
    ------
    AssertionError
        A wrong or missing answer, with the hint.

    Examples
    --------
    >>> check_answer("p", 3, 3)
    'p: correct'
    >>> check_answer("r", 2.0, 2.5, hint="r = 1 / |z1|")
    Traceback (most recent call last):
    ...
    AssertionError: r: 2.0 is not right (r = 1 / |z1|)
    """
    if answer is None or answer is Ellipsis:
        raise AssertionError(f"{name}: no answer yet" + (f" ({hint})" if hint else ""))
    if isinstance(expected, str) or isinstance(answer, str):
        ok = answer == expected
    else:
        try:
            a = np.asarray(answer, dtype=complex)
            e = np.asarray(expected, dtype=complex)
            ok = a.shape == e.shape and bool(np.all(np.abs(a - e) <= tol))
        except (TypeError, ValueError):
            ok = answer == expected
    if not ok:
        raise AssertionError(f"{name}: {answer} is not right" + (f" ({hint})" if hint else ""))
    return f"{name}: correct"


def fmt(value, digits: int = 4) -> str:
    """A number (real or complex) rounded for printing, with no "-0.0000" that noise could flip.

    Parameters
    ----------
    value : float or complex
    digits : int
        Digits after the decimal point.

    Returns
    -------
    str

    Examples
    --------
    >>> fmt(3 - 1e-17j), fmt(-1e-9), fmt(0.23077 + 0.15385j)
    ('3.0000+0.0000j', '0.0000', '0.2308+0.1538j')
    """
    def real(x):
        text = f"{x:.{digits}f}"
        return text[1:] if text.startswith("-") and float(text) == 0 else text

    if isinstance(value, (complex, np.complexfloating)):
        im = real(value.imag)
        return f"{real(value.real)}{'' if im.startswith('-') else '+'}{im}j"
    return real(float(value))
