"""Physical units: conversions, scale invariance and input errors."""

import json
import math

import pytest

from axonbeading.cli import main
from axonbeading.model import ParameterError
from axonbeading import Axon
from axonbeading.linear import critical_point
from axonbeading.units import predict, ureg


def test_prediction_scales_with_the_radius_and_the_moduli():
    cp = critical_point(Axon(0.8, 0.5))
    r = predict("400nm", "80 nm", 0.5, mu_axoplasm="10 Pa", mu_cortex="5 kPa")
    assert r.rho == pytest.approx(0.8, abs=1e-15)
    assert r.mu_cr == pytest.approx(cp.mu_cr, rel=1e-12)
    assert r.bead_spacing_um == pytest.approx(2 * math.pi * 0.4 / cp.k_cr, rel=1e-12)  # 3.6343 um
    assert r.bead_spacing_um == pytest.approx(3.634296, rel=1e-6)
    assert r.mu == pytest.approx(500.0)
    assert r.critical_axoplasm_modulus_Pa == pytest.approx(5000 / cp.mu_cr, rel=1e-12)  # 13.83 Pa
    assert r.critical_cortex_modulus_Pa == pytest.approx(10 * cp.mu_cr, rel=1e-12)
    assert r.stable is False  # 500 > 361.49
    # same axon in other units: the same dimensionless problem
    s = predict(ureg.Quantity(0.4, "um"), "0.08um", 0.5, mu_ratio=300)
    assert s.bead_spacing_um == pytest.approx(r.bead_spacing_um, rel=1e-12)
    assert s.stable is True and s.critical_axoplasm_modulus_Pa is None
    # ratio + one modulus gives the other one
    t = predict("400nm", "80nm", 0.5, mu_cortex="5kPa", mu_ratio=500)
    assert t.critical_axoplasm_modulus_Pa == pytest.approx(r.critical_axoplasm_modulus_Pa, rel=1e-12)


def test_no_beading_without_contraction():
    r = predict("1um", "100nm", 1.0, mu_ratio=1e4)
    assert r.k_cr is None and r.bead_spacing_um is None and r.stable is True


@pytest.mark.parametrize("kwargs, words", [
    (dict(radius="400", cortex_thickness="80nm"), "needs a unit"),
    (dict(radius="400nm", cortex_thickness="0.5um"), "thinner than the radius"),
    (dict(radius="400nm", cortex_thickness="80 Pa"), "must be a length"),
    (dict(radius="400nm", cortex_thickness="nan nm"), "positive and finite"),
    (dict(radius="400nm", cortex_thickness="80nm", mu_axoplasm="-1 Pa"), "positive"),
    (dict(radius="400nm", cortex_thickness="80nm", mu_axoplasm="1 m"), "must be a pressure"),
    (dict(radius="400nm", cortex_thickness="80nm", mu_axoplasm="1Pa", mu_cortex="1kPa", mu_ratio=3), "inconsistent"),
    (dict(radius="4$$nm", cortex_thickness="80nm"), "cannot read"),
])
def test_inconsistent_input(kwargs, words):
    with pytest.raises(ParameterError, match=words):
        predict(lambda_a=0.5, **kwargs)


def test_units_cli(capsys):
    assert main(["units", "--radius", "0.4um", "--cortex", "80nm", "--lambda-a", "0.5", "--mu-ratio", "400", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["stable"] is False and out["bead_spacing_um"] == pytest.approx(3.634296, rel=1e-6)
    assert main(["units", "--radius", "400", "--cortex", "80nm", "--lambda-a", "0.5"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "needs a unit of length" in err[0]


def test_the_poroelastic_time_unit():
    """tau = eta Ro^2/(k_perm mu_i) of `poro`, by hand: 0.69e-3 Pa s (0.5e-6 m)^2 / (1e-17 m^2 10 Pa) = 1.725 s; it needs
    the axoplasm modulus, and a permeability is an area."""
    from axonbeading.units import poroelastic_time

    r = predict("0.5um", "50nm", 0.5, mu_axoplasm="10Pa", permeability="1e-17m^2")
    assert r.poroelastic_time_s == pytest.approx(0.69e-3 * 0.25e-12 / (1e-17 * 10.0), rel=1e-12)
    assert poroelastic_time("500nm", "1e-5um^2", "0.01kPa", "0.69mPa*s") == pytest.approx(1.725, rel=1e-12)
    assert predict("0.5um", "50nm", 0.5).poroelastic_time_s is None
    with pytest.raises(ParameterError, match="permeability needs the axoplasm modulus"):
        predict("0.5um", "50nm", 0.5, permeability="1e-17m^2")
    with pytest.raises(ParameterError, match="permeability must be a permeability"):
        predict("0.5um", "50nm", 0.5, mu_axoplasm="10Pa", permeability="1e-17m")
