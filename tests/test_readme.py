"""The README's Python example runs and its stated numbers hold."""

import re
from pathlib import Path

import pytest


def test_readme_python_example():
    text = (Path(__file__).parents[1] / "README.md").read_text()
    code = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    ns = {}
    exec(code, ns)
    assert ns["cp"].k_cr == pytest.approx(0.6915435833, abs=1e-10)
    assert ns["cp"].mu_cr == pytest.approx(361.4875317, abs=1e-7)
    assert ns["cm"].k_cr.shape == (2, 2)
