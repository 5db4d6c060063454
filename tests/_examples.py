"""The example scripts of docs/examples as modules, for the tests that reuse their problems (test_examples.py runs them)."""

import importlib.util
from pathlib import Path

EXAMPLES = Path(__file__).parents[1] / "docs" / "examples"


def example(name: str):
    """``docs/examples/<name>.py`` imported as a module (its ``__main__`` part not run)."""
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
