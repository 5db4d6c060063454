"""The examples of docs/examples run and their assertions hold (each prints the number it checks)."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = sorted((Path(__file__).parents[1] / "docs" / "examples").glob("*.py"))


def test_examples_exist():
    assert len(EXAMPLES) >= 4


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_example(path):
    if "postbuckle" in path.stem:
        pytest.importorskip("dolfinx_solver")
    p = subprocess.run([sys.executable, str(path)], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    assert re.search(r"\d\.\d{3}", p.stdout), p.stdout
