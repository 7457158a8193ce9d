"""The package's layering: no module imports another that imports it back, directly or through others."""

import ast
from pathlib import Path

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
