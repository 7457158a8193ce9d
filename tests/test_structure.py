"""The package's structure: layering, size, ``__all__`` and the numpydoc form of its public names.

No module imports another that imports it back, directly or through others (inside functions too);
no module is over 600 lines; every module declares ``__all__``; every public name carries numpydoc
sections (read by numpydoc's own parser).
"""

import ast
from pathlib import Path

import pytest

import linkage_lab

ROOT = Path(linkage_lab.__file__).parent


def module_names() -> dict[str, Path]:
    out = {}
    for f in ROOT.rglob("*.py"):
        parts = list(f.relative_to(ROOT.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = f
    return out


def import_graph() -> dict[str, set[str]]:
    """Every module's imports of other modules of the package, at module level and inside functions.

    ``from . import x`` of a submodule x counts as an import of x, not of the package.
    """
    mods = module_names()
    graph = {}
    for name, f in mods.items():
        package = name if f.name == "__init__.py" else name.rsplit(".", 1)[0]
        deps = set()
        for node in ast.walk(ast.parse(f.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")[:len(package.split(".")) - node.level + 1]
                    target = ".".join(base + ([node.module] if node.module else []))
                else:
                    target = node.module or ""
                subs = [f"{target}.{a.name}" for a in node.names if f"{target}.{a.name}" in mods]
                targets = subs if len(subs) == len(node.names) else [target, *subs]
            elif isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            else:
                continue
            deps |= {t for t in targets if t in mods and t != name}
        graph[name] = deps
    # the package's names load their modules on first use (linkage_lab._HOME): those are its imports too
    graph["linkage_lab"] |= {f"linkage_lab.{home}" for home in linkage_lab._HOME.values()}
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in graph:
        if v not in index:
            visit(v)
    return out


def test_the_cycle_finder_finds_a_cycle():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_no_import_circle():
    graph = import_graph()
    assert "linkage_lab.refine.driver" in graph and "linkage_lab.results" in graph["linkage_lab.synthesis"]
    assert "linkage_lab.plotting" in graph["linkage_lab.cli"]  # imported inside _solve: function-level imports count
    assert "linkage_lab.synthesis" in graph["linkage_lab"]  # a lazy name of the package
    assert cycles(graph) == []


def test_refine_does_not_import_synthesis():
    graph = import_graph()
    for name, deps in graph.items():
        if name.startswith("linkage_lab.refine"):
            assert "linkage_lab.synthesis" not in deps, name


def test_importing_the_package_leaves_the_allocator_alone():
    """No module changes glibc's malloc at import (the allocator setting is the CLI's, opt-in)."""
    import subprocess
    import sys

    modules = sorted(m for m in module_names() if m not in ("linkage_lab.__main__",))
    code = "\n".join([
        "import ctypes",
        "calls = []",
        "class Spy(ctypes.CDLL):",
        "    def __getattr__(self, name):",
        "        calls.append(name)",
        "        return super().__getattr__(name)",
        "ctypes.CDLL = Spy",
        "import importlib",
        *[f"importlib.import_module({m!r})" for m in modules],
        "import linkage_lab.allocator as a",
        "print(calls, a.heap_slack())",
        "a.keep_heap_slack()",
        "print(calls)",
    ])
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={k: v for k, v in __import__("os").environ.items() if k != "LINKAGE_LAB_MALLOC_TOP_PAD"})
    imported, called = out.stdout.strip().splitlines()
    assert imported == "[] None"  # every module imported, no mallopt, keep_heap_slack never called
    if sys.platform.startswith("linux"):
        assert "mallopt" in called  # the spy sees the call when it is made (opt-in)


def test_importing_every_module_changes_no_process_state():
    """Numpy's error and print settings, warning filters, environment, sys.path, logging, signals, matplotlib's
    settings and backend: the same after importing every module of the package (the third-party libraries it
    imports at module level are imported first, their own filters are theirs)."""
    import subprocess
    import sys

    modules = sorted(m for m in module_names() if m not in ("linkage_lab.__main__",))
    code = "\n".join([
        "import importlib, logging, os, signal, sys, warnings",
        "import numpy as np, scipy.linalg, scipy.linalg.lapack, scipy.optimize, scipy.spatial, matplotlib",
        "def state():",
        "    return [np.geterr(), np.get_printoptions(), [repr(f) for f in warnings.filters], dict(os.environ),",
        "            list(sys.path), logging.getLogger().handlers[:], signal.getsignal(signal.SIGINT),",
        "            dict(matplotlib.rcParams), matplotlib.get_backend()]",
        "before = state()",
        *[f"importlib.import_module({m!r})" for m in modules],
        "after = state()",
        "print([i for i, (a, b) in enumerate(zip(before, after)) if a != b])",
    ])
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", "changed by an import (indices into state()): " + out.stdout


def test_the_command_line_keeps_the_heap_slack(tmp_path):
    import subprocess
    import sys

    code = ("import linkage_lab.cli as c, linkage_lab.allocator as a, sys; "
            "c.main(['solve', sys.argv[1], '--json']); print(a.heap_slack(), file=sys.stderr)")
    problem = Path(__file__).parents[1] / "data" / "examples" / "example2.json"
    out = subprocess.run([sys.executable, "-c", code, str(problem)], capture_output=True, text=True, check=True,
                         env={k: v for k, v in __import__("os").environ.items() if k != "LINKAGE_LAB_MALLOC_TOP_PAD"})
    assert int(out.stderr.strip().splitlines()[-1]) in (0, 32 << 20)  # 0 where the C library is not glibc


def private_imports() -> list[tuple[str, str, str]]:
    """(importing module, imported module, name) of every ``from .x import _name`` inside the package."""
    out = []
    for name, f in module_names().items():
        for node in ast.walk(ast.parse(f.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and (node.level or (node.module or "").startswith("linkage_lab")):
                out += [(name, node.module or ".", a.name) for a in node.names
                        if a.name.startswith("_") and not a.name.startswith("__")]
    return out


def test_no_private_name_is_imported_across_modules():
    assert private_imports() == []


# -- size, __all__ and the numpydoc form of every public name -----------------------------------------
# Each allowlist below names what is still pending and who owns it: the tests pass with it, fail on any
# new offender, and fail too when a listed entry is fixed, so that the list only shrinks.

MAX_LINES = 600

#: Modules over MAX_LINES lines today (module -> owner).
LONG_MODULES: dict[str, str] = {}

OWNERS = {
    "PIPELINE": ("synthesis", "batch", "fourier", "parameters", "gmanifold", "dyads", "closure", "circuits",
                 "fourbar", "metrics", "nearest", "quaternion", "input_link", "reach", "orientation", "pairing",
                 "_kernels"),
    "POSE": ("refine",),
    "PATH": ("defects", "refine.path"),
    "STUDIO": ("studio",),
}


def owner(module: str) -> str:
    """Who owns a module of the package (the session plan's table; the longest matching name wins); else DOCS."""
    name = module.removeprefix("linkage_lab.")
    matches = [(len(m), who) for who, mods in OWNERS.items() for m in mods if name == m or name.startswith(m + ".")]
    return max(matches)[1] if matches else "DOCS"


def module_lines() -> dict[str, int]:
    return {name: len(f.read_text(encoding="utf-8").splitlines()) for name, f in module_names().items()}


def test_the_line_counter_counts_lines(tmp_path):
    f = tmp_path / "m.py"
    f.write_text("a = 1\n\nb = 2\n", encoding="utf-8")
    assert len(f.read_text(encoding="utf-8").splitlines()) == 3
    assert module_lines()["linkage_lab.errors"] == len((ROOT / "errors.py").read_text().splitlines())


def test_no_module_over_600_lines():
    long = {name: n for name, n in module_lines().items() if n > MAX_LINES}
    new = {name: f"{n} lines ({owner(name)})" for name, n in long.items() if name not in LONG_MODULES}
    assert not new, f"split these by concept into modules of at most {MAX_LINES} lines: {new}"
    fixed = set(LONG_MODULES) - set(long)
    assert not fixed, f"now at most {MAX_LINES} lines: drop them from LONG_MODULES: {sorted(fixed)}"


def modules():
    """Every module of the package, imported (the command line's ``__main__`` runs on import: left out)."""
    import importlib

    return {name: importlib.import_module(name) for name in sorted(module_names()) if not name.endswith("__main__")}


def defined_here(module) -> dict[str, object]:
    """The functions and classes a module defines at top level under a public name."""
    import inspect

    return {n: o for n, o in vars(module).items() if not n.startswith("_") and (inspect.isfunction(o) or inspect.isclass(o))
            and o.__module__ == module.__name__}


def test_every_module_says_what_it_is():
    """A module docstring whose first line is a summary, in every module (``__main__`` included)."""
    bare = [name for name, f in module_names().items()
            if not (ast.get_docstring(ast.parse(f.read_text(encoding="utf-8"))) or "").strip()]
    assert not bare, f"give these modules a docstring: {bare}"


#: Modules without ``__all__`` today (module -> owner).
NO_ALL: dict[str, str] = {}

#: Public functions and classes left out of their module's ``__all__`` today: (module, name) -> owner.
NOT_EXPORTED: dict[tuple[str, str], str] = {}


def test_every_module_declares_all():
    mods = modules()
    missing = {name: owner(name) for name, m in mods.items() if not hasattr(m, "__all__") and name not in NO_ALL}
    assert not missing, f"declare __all__ in: {missing}"
    fixed = sorted(name for name in NO_ALL if hasattr(mods[name], "__all__"))
    assert not fixed, f"these declare __all__ now: drop them from NO_ALL: {fixed}"


def test_all_lists_names_that_exist_and_every_public_definition():
    absent, left_out = [], []
    for name, m in modules().items():
        if not hasattr(m, "__all__"):
            continue
        absent += [f"{name}.{n}" for n in m.__all__ if not hasattr(m, n)]
        left_out += [(name, n) for n in defined_here(m) if n not in m.__all__]
    assert not absent, f"__all__ names that do not exist: {absent}"
    new = {f"{m}.{n}": owner(m) for m, n in left_out if (m, n) not in NOT_EXPORTED}
    assert not new, f"public but not in __all__ (export them, or give them a leading underscore): {new}"
    fixed = sorted(set(NOT_EXPORTED) - set(left_out))
    assert not fixed, f"exported or private now: drop them from NOT_EXPORTED: {fixed}"


def test_the_package_exports_its_records_and_entry_points():
    import subprocess
    import sys

    main = {"synthesize", "classify", "solve_batch", "BatchResult", "load_problem", "save_problem",
            "load_result", "save_result", "format_report", "Problem", "Position", "MixedConstraints",
            "MotionConstraint", "Crank", "Coupler", "SynthesisResult", "Linkage", "Refinement", "FourBar", "Dyad",
            "LinkageLabError", "ProblemError", "UnderconstrainedError"}
    assert main <= set(linkage_lab.__all__) <= set(dir(linkage_lab))
    from linkage_lab.batch import solve_batch
    from linkage_lab.records import Position
    from linkage_lab.synthesis import synthesize

    assert (linkage_lab.synthesize, linkage_lab.solve_batch, linkage_lab.Position) == (synthesize, solve_batch, Position)
    # still lazy: a fresh interpreter that imports the package loads none of the method's modules
    code = "import sys, linkage_lab; print(sorted(m for m in sys.modules if m.startswith('linkage_lab.')))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "['linkage_lab.errors']"


def numpydoc_gaps(obj) -> list[str]:
    """What a public function's or class's docstring lacks, read by numpydoc's own parser.

    A summary; a Parameters section naming every parameter of the signature (for a class, of its
    constructor: Parameters or Attributes); a Returns (or Yields) section where a function returns
    something; an Examples section with at least one ``>>>`` line (pytest runs it as a doctest).
    """
    import inspect

    from numpydoc.docscrape import get_doc_object
    from numpydoc.validate import Validator

    try:
        doc = get_doc_object(obj)
        v = Validator(doc)
        gaps = [] if v.summary else ["summary"]
        documented = {p.strip().lstrip("*") for name in v.doc_all_parameters for p in name.split(",")}
        if inspect.isclass(obj):
            documented |= {p.strip() for a in doc["Attributes"] for p in a.name.split(",")}
        signature = [p.lstrip("*") for p in v.signature_parameters]
        missing = [p for p in signature if p not in documented]
        if missing:
            gaps.append("Parameters: " + ", ".join(missing))
        if not inspect.isclass(obj) and v.method_returns_something and not (v.returns or v.yields):
            gaps.append("Returns")
        if ">>>" not in "\n".join(v.examples):
            gaps.append("Examples")
    except (ValueError, TypeError) as exc:  # the parser refuses a malformed docstring
        gaps = [f"unparsable: {str(exc).splitlines()[0]}"]
    return gaps


def test_numpydoc_gaps_reads_the_sections():
    pytest.importorskip("numpydoc")
    from dataclasses import dataclass

    def documented(a, b=1):
        """Sum.

        Parameters
        ----------
        a, b : float

        Returns
        -------
        float

        Examples
        --------
        >>> documented(1)
        2
        """
        return a + b

    def bare(a):
        """Sum."""
        return a

    @dataclass
    class Record:
        """A record.

        Attributes
        ----------
        x, z : float

        Examples
        --------
        >>> Record(1.0).x
        1.0
        """

        x: float
        y: float = 0.0

    def twice(a):
        """Twice.

        Returns
        -------
        float

        Returns
        -------
        float
        """
        return 2 * a

    assert numpydoc_gaps(documented) == []
    assert numpydoc_gaps(bare) == ["Parameters: a", "Returns", "Examples"]
    assert numpydoc_gaps(Record) == ["Parameters: y"]
    assert numpydoc_gaps(twice)[0].startswith("unparsable: The section Returns appears twice")


#: Public names whose docstrings still lack numpydoc sections: module -> (owner, names).
PENDING_DOCS: dict[str, tuple[str, set[str]]] = {
}


def test_every_public_name_carries_numpydoc_sections():
    pytest.importorskip("numpydoc")
    gaps = {}
    for name, m in modules().items():
        for n in getattr(m, "__all__", ()):
            obj = getattr(m, n, None)
            if obj is None or getattr(obj, "__module__", None) != name or not callable(obj):
                continue  # constants, and names documented where they are defined
            g = numpydoc_gaps(obj)
            if g:
                gaps[(name, n)] = g
    pending = {(m, n) for m, (_, names) in PENDING_DOCS.items() for n in names}
    new = {f"{m}.{n} ({owner(m)})": g for (m, n), g in gaps.items() if (m, n) not in pending}
    assert not new, f"numpydoc sections missing: {new}"
    fixed = sorted(f"{m}.{n}" for m, n in pending - set(gaps))
    assert not fixed, f"documented now: drop them from PENDING_DOCS: {fixed}"



def public_methods() -> dict[tuple[str, str], object]:
    """(module, "Class.method") -> function, for every public method of every class in a module's ``__all__``."""
    import inspect

    out = {}
    for name, m in modules().items():
        for n in getattr(m, "__all__", ()):
            cls = getattr(m, n, None)
            if inspect.isclass(cls) and cls.__module__ == name:
                for a, f in vars(cls).items():
                    f = f.__func__ if isinstance(f, (classmethod, staticmethod)) else f
                    if not a.startswith("_") and inspect.isfunction(f):
                        out[(name, f"{n}.{a}")] = f
    return out


#: Public methods whose docstrings still lack numpydoc sections: module -> (owner, "Class.method" names).
PENDING_METHOD_DOCS: dict[str, tuple[str, set[str]]] = {
}


def test_every_public_method_carries_numpydoc_sections():
    pytest.importorskip("numpydoc")
    gaps = {key: g for key, f in public_methods().items() if (g := numpydoc_gaps(f))}
    pending = {(m, n) for m, (_, names) in PENDING_METHOD_DOCS.items() for n in names}
    new = {f"{m}.{n} ({owner(m)})": g for (m, n), g in gaps.items() if (m, n) not in pending}
    assert not new, f"numpydoc sections missing: {new}"
    fixed = sorted(f"{m}.{n}" for m, n in pending - set(gaps))
    assert not fixed, f"documented now: drop them from PENDING_METHOD_DOCS: {fixed}"

# -- the README's table of where each part of the method lives ----------------------------------------

def cited_equations(text: str) -> set[int]:
    """Every equation number a text cites: "Eq. 16", "Eqs. 13-15", "Eqs. 4-6 and 10-12", "Eqs. 13-17, 24-25"."""
    import re

    out: set[int] = set()
    for m in re.finditer(r"Eqs?\.\s*((?:\d+(?:\s*-\s*\d+)?(?:\s*(?:,|and)\s*(?=\d))?)+)", text):
        for part in re.split(r"\s*(?:,|and)\s*", m.group(1).strip()):
            a, _, b = part.partition("-")
            out |= set(range(int(a), int(b or a) + 1))
    return out


def test_cited_equations_reads_ranges_and_lists():
    assert cited_equations("Eq. 16 and Eqs. 4-6 and 10-12; Eqs. 13-15, 24-25 (Eq. 2)") == {
        2, 4, 5, 6, 10, 11, 12, 13, 14, 15, 16, 24, 25}
    assert cited_equations("Secs. 3, 4; Table 1, 2 equations") == set()


def readme_layout() -> dict[str, str]:
    """The README's "where it lives" table: each module cell (``io.py``, ``refine/``) -> its paper column."""
    readme = (ROOT.parent / "README.md").read_text(encoding="utf-8")
    table = readme.split("## The method, and where it lives", 1)[1].split("\n\n", 2)[1]
    rows = {}
    for line in table.splitlines()[2:]:
        module, _, paper = [c.strip() for c in line.strip().strip("|").split("|")]
        for name in module.replace("`", "").split(","):
            rows[name.strip()] = paper
    return rows


def test_the_readme_table_names_every_module_and_each_cites_its_equations():
    rows = readme_layout()
    assert len(rows) > 20 and rows["quaternion.py"] == "Eqs. 26-29"
    for name, paper in rows.items():
        path = ROOT / name
        assert path.exists(), f"README table: {name} is not in linkage_lab/"
        files = sorted(path.rglob("*.py")) if path.is_dir() else [path]
        cited = set().union(*(cited_equations(f.read_text(encoding="utf-8")) for f in files))
        missing = cited_equations(paper) - cited
        assert not missing, f"README table: {name} does not cite Eqs. {sorted(missing)} it is said to implement"
    listed = {name.rstrip("/") for name in rows}
    unlisted = [m for m in module_names() if m.count(".") >= 1 and m.split(".")[1].removesuffix("__main__")
                and not ({m.split(".")[1], m.split(".")[1] + ".py"} & listed)]
    assert not unlisted, f"add these modules to the README's table (README.md, 'The method, and where it lives'): {unlisted}"
