"""The exact base state (paper Sec. II): equilibrium, free surface, interface continuity."""

import math

import numpy as np
import pytest

from axonbeading.model import (
    C1,
    C2,
    Axon,
    ParameterError,
    base_pressure,
    check_k,
    check_m,
    energy_density,
    nominal_stress,
    reference_energy,
)

PARAMS = [(0.8, 0.5, 300.0), (0.3, 0.9, 2.0), (0.95, 0.2, 40.0)]


@pytest.mark.parametrize("rho, la, mu", PARAMS)
def test_radial_equilibrium(rho, la, mu):
    """dP_RR/dR + (P_RR - P_TT)/R = 0 in both layers, by central differences."""
    for R in (0.3 * rho, 0.9 * rho, rho + 0.3 * (1 - rho), 0.999):
        h = 1e-6
        dP = (nominal_stress(R + h, rho, la, mu)[0] - nominal_stress(R - h, rho, la, mu)[0]) / (2 * h)
        P_RR, P_TT, _ = nominal_stress(R, rho, la, mu)
        assert abs(dP + (P_RR - P_TT) / R) < 1e-6 * mu


@pytest.mark.parametrize("rho, la, mu", PARAMS)
def test_free_surface_and_interface(rho, la, mu):
    assert abs(nominal_stress(1.0, rho, la, mu)[0]) < 1e-12 * mu
    inner = nominal_stress(rho * (1 - 1e-14), rho, la, mu)[0]
    outer = nominal_stress(rho, rho, la, mu)[0]
    assert abs(inner - outer) < 1e-10 * mu
    # printed constants (after eq. 9), with Ro = 1
    assert C2(la, mu) == pytest.approx(mu * (la**6 - la**6 * math.log(1) + math.log(1)) / la**2 * 1 + mu * la**4 - mu * la**6 / la**2)
    assert C1(rho, la, mu) == pytest.approx(1 + (la**6 - 1) * mu * math.log(rho) / la**2)
    assert base_pressure(0.5 * rho, rho, la, mu) == pytest.approx(C1(rho, la, mu))


def test_axoplasm_is_compressed_and_cortex_in_tension():
    rho, la, mu = 0.8, 0.5, 300.0
    P_RR, P_TT, P_ZZ = nominal_stress(0.4, rho, la, mu)
    assert P_RR == pytest.approx(P_TT) and P_RR < 0
    P_RR, P_TT, P_ZZ = nominal_stress(0.95, rho, la, mu)
    assert P_TT > 0 and P_ZZ > 0


def test_reference_energy_is_integral_of_density():
    rho, la, mu, L = 0.8, 0.5, 300.0, 9.0
    R = np.linspace(0, 1, 200001)
    integral = np.trapezoid(energy_density(R, rho, la, mu) * R, R) * L
    assert integral == pytest.approx(reference_energy(rho, la, mu, L), rel=1e-4)
    assert reference_energy(rho, 1.0, mu, L) == 0.0


@pytest.mark.parametrize(
    "kwargs, word",
    [({"rho": 1.0, "lambda_a": 0.5}, "rho"), ({"rho": 0.0, "lambda_a": 0.5}, "rho"), ({"rho": 0.5, "lambda_a": 0.0}, "lambda_a"),
     ({"rho": 0.5, "lambda_a": 1.01}, "lambda_a"), ({"rho": float("nan"), "lambda_a": 0.5}, "rho"), ({"rho": "x", "lambda_a": 0.5}, "rho")],
)
def test_validation(kwargs, word):
    with pytest.raises(ParameterError, match=word):
        Axon(**kwargs)
    assert Axon(0.5, 1.0).lambda_a == 1.0


def test_k_and_m_validation():
    with pytest.raises(ParameterError, match="k"):
        check_k([0.5, -1.0])
    with pytest.raises(ParameterError, match="k"):
        check_k([np.inf])
    with pytest.raises(ParameterError, match="m"):
        check_m(1.5)
    with pytest.raises(ParameterError, match="m"):
        check_m(-1)
    assert check_m(2.0) == 2
