import json
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "data" / "examples"


@pytest.fixture
def examples_dir():
    return EXAMPLES


@pytest.fixture
def paper_tables():
    return json.loads((EXAMPLES / "paper_tables.json").read_text())


@pytest.fixture
def rng():
    return np.random.default_rng(20190101)
