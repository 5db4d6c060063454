"""The examples in the docstrings (``Examples`` sections and ``>>>`` lines) run and give the numbers they show."""

import doctest
import importlib

import pytest

MODULES = ["axonbeading.parameters", "axonbeading.model", "axonbeading.constitutive", "axonbeading.damage",
           "axonbeading.units", "axonbeading.linear.critical", "axonbeading.linear.marginal"]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0, result
