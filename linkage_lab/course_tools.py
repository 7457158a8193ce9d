"""The course's exercises in nbgrader's format, and the students' version of a chapter.

The committed chapters are the instructor's version: answers between
``### BEGIN SOLUTION`` and ``### END SOLUTION`` in *answer* cells, checks in *test*
cells of their own (with ``### BEGIN HIDDEN TESTS`` / ``### END HIDDEN TESTS`` around
checks that would give the answer away), derivations and critiques in manually graded
markdown cells. Every such cell carries nbgrader's cell metadata (schema version 3);
:func:`mark` writes it in one call.

:func:`student_version` runs nbgrader's own preprocessors, in the order of
``nbgrader generate_assignment`` (without its database): the answers become
``raise NotImplementedError()`` stubs, hidden tests and outputs go. :func:`stubbed_version`
is what the autograder executes for a student who answered nothing: stubs in place,
hidden tests kept. ``make student`` (or ``python -m linkage_lab.course_tools student
notebooks build/student``) writes every chapter's students' version.

nbgrader is imported only when a notebook is converted (``pip install
'linkage-lab[lab]'`` installs it).
"""

from __future__ import annotations

import argparse
import copy
import sys
from pathlib import Path

from .errors import LinkageLabError, ProblemError

__all__ = ["SCHEMA_VERSION", "KINDS", "nbgrader_metadata", "mark", "exercise_cells", "student_version",
           "stubbed_version", "write_student_versions", "main"]

SCHEMA_VERSION = 3

#: nbgrader's cell roles: (solution, grade, locked) and whether the role carries points.
KINDS = {
    "answer": dict(solution=True, grade=False, locked=False),  # autograded answer (code)
    "tests": dict(solution=False, grade=True, locked=True),  # autograder tests (code)
    "manual": dict(solution=True, grade=True, locked=False),  # manually graded answer (markdown or code)
    "readonly": dict(solution=False, grade=False, locked=True),  # statement the student cannot edit
}


def nbgrader_metadata(kind: str, grade_id: str, points: float | None = None) -> dict:
    """The ``metadata["nbgrader"]`` dictionary of one exercise cell.

    Parameters
    ----------
    kind : {"answer", "tests", "manual", "readonly"}
        ``answer``: the student's code (solution cell); ``tests``: autograded checks
        (grade cell, read-only); ``manual``: a derivation or critique graded by hand
        (solution and grade cell); ``readonly``: a locked statement.
    grade_id : str
        Unique in the notebook; letters, digits, ``-`` and ``_``, e.g. ``"e02-1-tests"``.
    points : float, optional
        Required for ``tests`` and ``manual`` cells, refused for the others.

    Returns
    -------
    dict

    Examples
    --------
    >>> nbgrader_metadata("tests", "e02-1-tests", points=2)
    {'grade': True, 'grade_id': 'e02-1-tests', 'locked': True, 'points': 2, 'schema_version': 3, 'solution': False, 'task': False}
    >>> nbgrader_metadata("tests", "e02-1-tests")
    Traceback (most recent call last):
    ...
    linkage_lab.errors.ProblemError: points of 'e02-1-tests' is missing: a tests cell is graded; give points=...
    """
    if kind not in KINDS:
        raise ProblemError("kind", f"{kind!r} is unknown", f"use one of {', '.join(KINDS)}")
    if not grade_id or not all(ch.isalnum() or ch in "-_" for ch in grade_id):
        raise ProblemError("grade_id", f"{grade_id!r} is not a valid nbgrader id",
                           "use letters, digits, '-' and '_' only, e.g. 'e02-1-tests'")
    role = KINDS[kind]
    if role["grade"] and points is None:
        raise ProblemError(f"points of {grade_id!r}", "is missing", f"a {kind} cell is graded; give points=...")
    if not role["grade"] and points is not None:
        raise ProblemError(f"points of {grade_id!r}", f"is given for a {kind} cell",
                           "only tests and manual cells carry points")
    meta = {"grade": role["grade"], "grade_id": grade_id, "locked": role["locked"]}
    if points is not None:
        meta["points"] = points
    meta.update(schema_version=SCHEMA_VERSION, solution=role["solution"], task=False)
    return meta


def mark(cell, kind: str, grade_id: str, points: float | None = None):
    """Mark one notebook cell (an nbformat node or a plain ``json`` dict) as an exercise cell.

    Parameters
    ----------
    cell : nbformat.NotebookNode or dict
        The cell, changed in place.
    kind, grade_id, points
        As :func:`nbgrader_metadata`.

    Returns
    -------
    cell
        The same cell, its ``metadata["nbgrader"]`` set by :func:`nbgrader_metadata`.

    Raises
    ------
    ProblemError
        A ``tests`` cell that is markdown, or what :func:`nbgrader_metadata` refuses.

    Examples
    --------
    >>> cell = {"cell_type": "code", "metadata": {}, "source": "x = 1"}
    >>> mark(cell, "answer", "e02-1-answer")["metadata"]["nbgrader"]["solution"]
    True
    """
    meta = nbgrader_metadata(kind, grade_id, points)
    if kind == "tests" and cell["cell_type"] != "code":
        raise ProblemError(f"cell {grade_id!r}", "is markdown", "tests cells hold code (asserts)")
    cell.setdefault("metadata", {})["nbgrader"] = meta
    return cell


def exercise_cells(nb) -> dict[str, list[int]]:
    """Indices of a notebook's answer, tests and manual cells.

    Parameters
    ----------
    nb : nbformat.NotebookNode or dict
        A notebook (its ``"cells"``).

    Returns
    -------
    dict of str to list of int
        ``answer``, ``tests`` and ``manual`` cells' indices.

    Examples
    --------
    >>> nb = {"cells": [mark({"cell_type": "code", "source": ""}, "answer", "a"),
    ...                 mark({"cell_type": "code", "source": ""}, "tests", "t", points=1)]}
    >>> exercise_cells(nb)
    {'answer': [0], 'tests': [1], 'manual': []}
    """
    found = {"answer": [], "tests": [], "manual": []}
    for i, cell in enumerate(nb["cells"]):
        meta = cell.get("metadata", {}).get("nbgrader")
        if not meta:
            continue
        if meta.get("solution") and meta.get("grade"):
            found["manual"].append(i)
        elif meta.get("solution"):
            found["answer"].append(i)
        elif meta.get("grade"):
            found["tests"].append(i)
    return found


def _run(nb, preprocessors):
    import nbformat
    from nbgrader.nbgraderformat import MetadataValidator

    nb = nbformat.from_dict(copy.deepcopy(dict(nb)))
    MetadataValidator().validate_nb(nb)  # CheckCellMetadata below would hide which rule failed
    resources: dict = {}
    for preprocessor in preprocessors:
        nb, resources = preprocessor.preprocess(nb, resources)
    return nb


def _nbgrader():
    try:
        from nbgrader import preprocessors
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError("the students' version needs nbgrader: pip install 'linkage-lab[lab]'") from exc
    return preprocessors


def student_version(nb):
    """The students' version of an instructor notebook, as ``nbgrader generate_assignment`` makes it.

    nbgrader's preprocessors in its own order (without the gradebook database):
    LockCells, ClearSolutions, ClearOutput, CheckCellMetadata, ComputeChecksums,
    ClearHiddenTests, ClearMarkScheme, ComputeChecksums, CheckCellMetadata.

    Parameters
    ----------
    nb : nbformat.NotebookNode or dict
        The instructor's notebook (not modified).

    Returns
    -------
    nbformat.NotebookNode

    Examples
    --------
    An answer cell loses its solution to nbgrader's stub; the test cell stays, locked:

    >>> import nbformat
    >>> cells = [nbformat.v4.new_code_cell("### BEGIN SOLUTION\\nr = 1 / abs(0.3 - 0.4j)\\n### END SOLUTION"),
    ...          nbformat.v4.new_code_cell("assert abs(r - 2.0) < 1e-9")]
    >>> nb = nbformat.v4.new_notebook(cells=[mark(cells[0], "answer", "e1-answer"),
    ...                                      mark(cells[1], "tests", "e1-tests", points=1)])
    >>> student = student_version(nb)
    >>> print(student.cells[0].source)
    # YOUR CODE HERE
    raise NotImplementedError()
    >>> student.cells[1].source, student.cells[1].metadata.nbgrader.locked
    ('assert abs(r - 2.0) < 1e-9', True)
    """
    pp = _nbgrader()
    return _run(nb, [pp.LockCells(), pp.ClearSolutions(), pp.ClearOutput(), pp.CheckCellMetadata(),
                     pp.ComputeChecksums(), pp.ClearHiddenTests(), pp.ClearMarkScheme(),
                     pp.ComputeChecksums(), pp.CheckCellMetadata()])


def stubbed_version(nb):
    """The notebook the autograder runs for a student who answered nothing.

    Answers replaced by nbgrader's stubs (ClearSolutions), outputs cleared, hidden tests
    kept: the autograder restores the test cells from the instructor's version, so this
    is what each test cell must fail on.

    Parameters
    ----------
    nb : nbformat.NotebookNode or dict
        The instructor's notebook (not modified).

    Returns
    -------
    nbformat.NotebookNode

    Examples
    --------
    >>> import nbformat
    >>> cells = [nbformat.v4.new_code_cell("### BEGIN SOLUTION\\nr = 1 / abs(0.3 - 0.4j)\\n### END SOLUTION"),
    ...          nbformat.v4.new_code_cell("assert abs(r - 2.0) < 1e-9")]
    >>> nb = nbformat.v4.new_notebook(cells=[mark(cells[0], "answer", "e1-answer"),
    ...                                      mark(cells[1], "tests", "e1-tests", points=1)])
    >>> stub = stubbed_version(nb)
    >>> stub.cells[0].source.splitlines()[-1], stub.cells[1].source
    ('raise NotImplementedError()', 'assert abs(r - 2.0) < 1e-9')
    """
    pp = _nbgrader()
    return _run(nb, [pp.ClearSolutions(), pp.ClearOutput(), pp.CheckCellMetadata()])


def write_student_versions(source: str | Path, dest: str | Path, pattern: str = "[0-9][0-9]-*.ipynb") -> list[Path]:
    """Write the students' version of every chapter in ``source`` into ``dest``.

    Parameters
    ----------
    source : str or Path
        The folder of the instructor's notebooks.
    dest : str or Path
        Where the students' versions go (created).
    pattern : str
        Which notebooks are chapters (a glob).

    Returns
    -------
    list of Path
        The written notebooks.

    Raises
    ------
    ProblemError
        Naming the notebook whose exercise metadata or solution regions are malformed,
        or a ``source`` with no chapter.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import nbformat
    >>> cells = [nbformat.v4.new_code_cell("### BEGIN SOLUTION\\nr = 1 / abs(0.3 - 0.4j)\\n### END SOLUTION"),
    ...          nbformat.v4.new_code_cell("assert abs(r - 2.0) < 1e-9")]
    >>> nb = nbformat.v4.new_notebook(cells=[mark(cells[0], "answer", "e1-answer"),
    ...                                      mark(cells[1], "tests", "e1-tests", points=1)])
    >>> source = Path(tempfile.mkdtemp())
    >>> nbformat.write(nb, source / "01-demo.ipynb")
    >>> [p.name for p in write_student_versions(source, source / "student")]
    ['01-demo.ipynb']
    """
    import nbformat

    _nbgrader()
    from nbgrader.nbgraderformat import ValidationError

    source, dest = Path(source), Path(dest)
    chapters = sorted(source.glob(pattern))
    if not chapters:
        raise ProblemError(str(source), f"holds no notebooks matching {pattern}", "give the notebooks folder")
    dest.mkdir(parents=True, exist_ok=True)
    written = []
    for path in chapters:
        nb = nbformat.read(path, as_version=4)
        try:
            student = student_version(nb)
        except (RuntimeError, ValueError, ValidationError) as exc:  # nbgrader's refusals
            raise ProblemError(path.name, f"cannot be converted ({str(exc).splitlines()[0]})",
                               "fix its nbgrader cells (see linkage_lab.course_tools)") from exc
        out = dest / path.name
        nbformat.write(student, out)
        written.append(out)
    return written


def main(argv=None) -> int:
    """``python -m linkage_lab.course_tools student SOURCE DEST``; returns the exit code.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (``sys.argv[1:]`` when None).

    Returns
    -------
    int
        0 when written, 2 when refused (the reason on standard error).

    Examples
    --------
    >>> import tempfile
    >>> empty = tempfile.mkdtemp()
    >>> main(["student", empty, empty + "/student"])
    2
    """
    parser = argparse.ArgumentParser(prog="python -m linkage_lab.course_tools",
                                     description="Write the students' version of the course (nbgrader).")
    sub = parser.add_subparsers(dest="command", required=True)
    student = sub.add_parser("student", help="students' version of every chapter")
    student.add_argument("source", nargs="?", default="notebooks")
    student.add_argument("dest", nargs="?", default="build/student")
    args = parser.parse_args(argv)
    try:
        written = write_student_versions(args.source, args.dest)
    except LinkageLabError as exc:
        print(f"course_tools: {exc}", file=sys.stderr)
        return 2
    print(f"students' version of {len(written)} chapters written to {args.dest}/")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
