"""The examples of docs/examples run, and the numbers they print are the expected ones.

Each example asserts its own result; this test also reads what it printed and checks it
against the reference values here (literature values where there are some).
"""

import re
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = {p.stem: p for p in sorted((Path(__file__).parents[1] / "docs" / "examples").glob("*.py"))}

# example -> (regular expression with groups, check of the groups as floats)
EXPECTED = {
    "critical_point": (r"k_cr = (\S+), mu_cr = (\S+),",
                       lambda k, mu: k == pytest.approx(0.6915435833, rel=1e-9) and mu == pytest.approx(361.4875317, rel=1e-9)),
    "independent_check": (r"= (\S+) \(Riccati\), (\S+) \(collocation\)",
                          lambda a, b: a == pytest.approx(b, rel=1e-8) and a == pytest.approx(101.27373761, rel=1e-9)),
    "bead_spacing": (r"beads (\S+) um apart once the axoplasm is softer than (\S+) Pa",
                     lambda s, m: s == pytest.approx(3.6343, abs=1e-4) and m == pytest.approx(13.8317, abs=1e-4)),
    "postbuckle_coarse": (r"onset mu = (\S+) .* vs (\S+) \(linear\).*Delta r/Ro\(600\) = (\S+)",
                          lambda fem, lin, dr: abs(fem / lin - 1) < 5e-3 and lin == pytest.approx(361.48753, rel=1e-6) and 0.3 < dr < 0.4),
    # the fold of the 1-D Bratu problem, lambda* = 3.51383071912516 (e.g. Boyd, Appl. Math. Comput. 1986)
    "bratu_fold": (r"fold at lambda = (\S+) \(exact (\S+),",
                   lambda fold, exact: exact == pytest.approx(3.51383071912516, rel=1e-9) and abs(fold / 3.51383071912516 - 1) < 1e-6),
    # the cusp of the Gelfand problem (finite differences, N = 400) against the quadrature of its first integral
    "gelfand_cusp": (r"cusp at eps = (\S+), lambda = (\S+); at eps = 0.2 the folds at lambda = (\S+) and (\S+)\n"
                     r"quadrature of the first integral: cusp at eps = (\S+), lambda = (\S+); at eps = 0.2 the folds at lambda = (\S+) and (\S+)",
                     lambda e, lc, l1, l2, qe, qlc, q1, q2: (e == pytest.approx(qe, rel=1e-5) and lc == pytest.approx(qlc, rel=1e-5)
                                                              and l1 == pytest.approx(q1, rel=1e-5) and l2 == pytest.approx(q2, rel=1e-5)
                                                              and qe == pytest.approx(0.24578, abs=1e-5) and l2 < l1 < lc)),
    # the pitchfork of u'' + lambda (u + mu u^3 - u^5)/(1 + mu^2) = 0 continued in mu, against its closed forms
    "pitchfork_curve": (r"largest relative difference (\S+); a against .*: (\S+); b against .*: (\S+) \(of its value at mu = 1\)\n"
                        r"the pitchfork turns subcritical at mu = (\S+) \(exact 0\), lambda = .*; at mu = 0.25: b = (\S+) \(exact (\S+)\)",
                        lambda curve, a, b, mu0, b25, exact: (curve < 1e-9 and a < 1e-8 and b < 1e-8 and abs(mu0) < 1e-8
                                                              and b25 == pytest.approx(exact, rel=1e-8)
                                                              and exact == pytest.approx(-1.5 * 0.995**2 * 9.8694014672 / 4, rel=1e-9))),
    # deflation at lambda = 2 of the Bratu problem: two solutions, against the closed form u(1/2) = 2 log cosh(theta/4)
    "bratu_deflation": (r"finds (\d+) solutions at lambda = 2 .*\n.*largest relative difference (\S+)",
                        lambda n, diff: n == 2 and diff < 1e-10),
}


def test_every_example_is_checked():
    assert set(EXAMPLES) == set(EXPECTED)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_example(name):
    if "postbuckle" in name:
        pytest.importorskip("dolfinx_solver")
    p = subprocess.run([sys.executable, str(EXAMPLES[name])], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    pattern, check = EXPECTED[name]
    match = re.search(pattern, p.stdout)
    assert match, p.stdout
    assert check(*(float(g) for g in match.groups())), p.stdout
