"""A bounded fuzz run of the loader: byte strings and JSON-ish documents into load_problem.

Only LinkageLabError (a ProblemError naming the field) may come out, never another
exception, and whatever loads is a valid problem that saves and loads back equal.
About 15 s on the 2-core reference machine.
"""

import json
import os

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from linkage_lab import LinkageLabError, Problem, load_problem
from linkage_lab.problem import PROBLEM_KEYS, validate_problem

# LINKAGE_LAB_FUZZ_SCALE=N runs N times the examples, from fresh random seeds (CI: 1, fixed seeds)
SCALE = int(os.environ.get("LINKAGE_LAB_FUZZ_SCALE", "1"))
SETTINGS = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
                derandomize=SCALE == 1, database=None)

KEYS = list(PROBLEM_KEYS) + ["x", "y", "angle", "type", "through", "point", "frame", "fixed_pivot", "crank",
                             "coupler", "length", "theta1", "phi0", "r", "alpha", "delta",
                             "fixed_pivot_on_line", "fixed_pivot_at", "moving_pivot_on_line", "moving_pivot_at",
                             "moving", "fixed"]
scalars = st.one_of(st.none(), st.booleans(), st.integers(-2**70, 2**70), st.floats(), st.text(max_size=6),
                    st.sampled_from(KEYS))
documents = st.recursive(scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=5), st.dictionaries(st.one_of(st.sampled_from(KEYS), st.text(max_size=3)), inner, max_size=5)),
    max_leaves=40)


def load_bytes(raw: bytes):
    try:
        problem = load_problem(raw)
    except LinkageLabError as exc:
        assert str(exc) and "\n" not in str(exc)
        return None
    assert isinstance(problem, Problem) and validate_problem(problem) is problem
    assert load_problem(json.dumps(problem.to_dict()).encode()) == problem  # what loads, round-trips
    return problem


@settings(max_examples=400 * SCALE, **SETTINGS)
@given(raw=st.binary(max_size=300))
def test_fuzz_bytes(raw):
    load_bytes(raw)


@settings(max_examples=400 * SCALE, **SETTINGS)
@given(doc=documents)
def test_fuzz_json_documents(doc):
    load_bytes(json.dumps(doc).encode())


@settings(max_examples=300 * SCALE, **SETTINGS)
@given(doc=documents, cut=st.integers(0, 400), flip=st.integers(0, 255))
def test_fuzz_damaged_problem_files(doc, cut, flip):
    """A real-looking problem, truncated or with one byte changed, as happens to files."""
    base = {"name": "x", "positions": [{"x": 4.962, "y": -0.514, "angle": 0.134}, {"x": 3.85, "y": -1.48},
                                       {"x": 1.92, "y": -0.74}, {"x": 0.85, "y": 0.76, "angle": doc}],
            "mixed_constraints": {"fixed_pivot": [1.0, 3.0]},
            "motion_constraints": [{"type": "fixed_pivot_on_line", "through": [[-4, 1], [1, 4]]}]}
    raw = bytearray(json.dumps(base).encode())
    load_bytes(bytes(raw))
    if raw:
        raw[cut % len(raw)] = flip
    load_bytes(bytes(raw))
    load_bytes(bytes(raw[: cut % (len(raw) + 1)]))
