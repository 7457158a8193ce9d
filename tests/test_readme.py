"""The README, true line by line where a test can say so: its JSON examples and its commands."""

import importlib.util
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from linkage_lab import Problem, synthesize

ROOT = Path(__file__).resolve().parents[1]
spec = importlib.util.spec_from_file_location("readme_examples", ROOT / "scripts" / "readme_examples.py")
readme_examples = importlib.util.module_from_spec(spec)
spec.loader.exec_module(readme_examples)
TEXT = (ROOT / "README.md").read_text(encoding="utf-8")
PROBLEMS = readme_examples.json_blocks(TEXT, readme_examples.PROBLEMS)


def test_the_readme_shows_problem_files():
    assert len(PROBLEMS) >= 2


@pytest.mark.parametrize("block", PROBLEMS, ids=[json.loads(b)["name"] for b in PROBLEMS])
def test_every_problem_file_of_the_readme_is_solved(block, tmp_path):
    problem = Problem.from_dict(json.loads(block))
    result = synthesize(problem)
    assert result.linkages, result.notes
    best = result.best
    # the examples are taken from simulated mechanisms and the paper: small errors, not just any linkage
    assert best.mean_path_error < 0.05 and (best.max_angle_error or 0) < 0.05
    f = tmp_path / "problem.json"
    f.write_text(block)
    out = subprocess.run([sys.executable, "-m", "linkage_lab", "solve", str(f)], capture_output=True, text=True)
    assert out.returncode == 0 and out.stderr == "", out.stderr


def _numbers_with_digits(text):
    """JSON with each float kept as (value, decimals printed)."""
    return json.loads(text, parse_float=lambda s: (float(s), len(s.split(".")[1]) if "." in s else 0))


def _agree(shown, real, where="result"):
    if isinstance(shown, tuple):  # a printed float: equal to the printed digits (half a unit of the last, and a unit)
        value, digits = shown
        assert real == pytest.approx(value, abs=1.5 * 10 ** -digits), where
    elif isinstance(shown, dict):
        for k, v in shown.items():
            _agree(v, real[k], f"{where}.{k}")
    elif isinstance(shown, list):
        assert len(shown) <= len(real), where
        for i, v in enumerate(shown):
            _agree(v, real[i], f"{where}[{i}]")
    else:
        assert shown == real, where


def test_result_example_is_the_tools_own_output():
    (block,) = readme_examples.json_blocks(TEXT, readme_examples.RESULT)
    real = synthesize(Problem.from_dict(json.loads(PROBLEMS[0]))).to_dict()
    # a failure here: run `python scripts/readme_examples.py --write` and commit README.md
    _agree(_numbers_with_digits(block), real)
    _agree(_numbers_with_digits(block), readme_examples.result_excerpt(real))
    assert set(json.loads(block)) == set(readme_examples.result_excerpt(real))


def test_refined_is_described_with_the_linkages_not_the_defects():
    fmt = readme_examples.section(TEXT, readme_examples.RESULT)
    defects = next(p for p in fmt.split("\n* ") if p.startswith("`defects`"))
    linkages = next(p for p in fmt.split("\n* ") if p.startswith("`linkages`"))
    assert "`refined`" not in defects and "`refined`" in linkages


def test_make_test_shows_why_tests_skip():
    make = (ROOT / "Makefile").read_text()
    test_rule = make[make.index("\ntest:"):].split("\n\n")[0]
    assert "pytest -rs" in test_rule


def test_readme_commands_exist():
    """Every `linkage-lab` option the README names is one the parser knows."""
    import re

    from linkage_lab.cli import _parser

    parser = _parser()
    known = set()
    for action in parser._actions:
        known.update(action.option_strings)
        for sub in getattr(action, "choices", None) or {}:
            known.update(o for a in action.choices[sub]._actions for o in a.option_strings)
    named = set(re.findall(r"linkage-lab (?:solve|export)[^\n`]*", TEXT))
    options = {o for line in named for o in re.findall(r"(--[a-z-]+)", line)}
    assert options and options <= known, options - known


def test_the_course_list_names_every_chapter_in_order():
    """The README's Course section lists every numbered notebook, in order, and no other."""
    course = TEXT.split("## Course", 1)[1].split("\n## ", 1)[0]
    listed = re.findall(r"^\d+\. `(\d\d-[\w-]+\.ipynb)`", course, flags=re.M)
    chapters = sorted(p.name for p in (ROOT / "notebooks").glob("[0-9][0-9]-*.ipynb"))
    assert listed == chapters
