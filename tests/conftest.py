"""Expensive results shared by several test modules (session-scoped: computed once per test run)."""

import pytest

#: The README's damage example on a coarse mesh: a front of width 2 at mid-length of a 36-Ro axon, mu_d 100 -> 600.
README_DAMAGE = ["damage", "--rho", "0.8", "--lambda-a", "0.5", "--profile", "front", "--mu-healthy", "100", "--mu-damaged", "600",
                 "--front", "18", "--width", "2", "--length", "36", "--h", "0.3", "--json"]


@pytest.fixture(scope="session")
def readme_damage(tmp_path_factory):
    """The README's damage example (h = 0.3) run once by the command line: its folder and JSON summary."""
    pytest.importorskip("dolfinx_solver")
    import contextlib
    import io
    import json

    from axonbeading.cli import main

    out = tmp_path_factory.mktemp("readme_damage")
    text = io.StringIO()
    with contextlib.redirect_stdout(text):
        assert main([*README_DAMAGE, "--out", str(out)]) == 0
    return out, json.loads(text.getvalue())
