"""The model object and the exact base state (paper Sec. II): equilibrium, free surface, interface continuity."""

import math

import numpy as np
import pytest

from axonbeading import Axon, Mode, ParameterError
from axonbeading.basestate import BaseState
from axonbeading.model import check_k, check_m

# (rho, lambda_theta, lambda_z, mu, gamma): the paper's model and beyond it
PARAMS = [(0.8, 0.5, 0.5, 300.0, 0.0), (0.3, 0.9, 0.9, 2.0, 0.0), (0.95, 0.2, 0.2, 40.0, 0.0), (0.7, 0.35, 0.8, 120.0, 0.0),
          (0.6, 0.5, 0.5, 80.0, 3.0)]


def base(rho, lt, lz, mu, gamma):
    return BaseState.of(Axon(rho, lambda_theta=lt, lambda_z=lz, mu=mu, gamma=gamma))


@pytest.mark.parametrize("p", PARAMS)
def test_radial_equilibrium(p):
    """dP_RR/dR + (P_RR - P_TT)/R = 0 in both layers, by central differences."""
    st, rho = base(*p), p[0]
    for R in (0.3 * rho, 0.9 * rho, rho + 0.3 * (1 - rho), 0.999):
        h = 1e-6
        dP = (st.nominal_stress(R + h)[0] - st.nominal_stress(R - h)[0]) / (2 * h)
        P_RR, P_TT, _ = st.nominal_stress(R)
        assert abs(dP + (P_RR - P_TT) / R) < 1e-6 * p[3]


@pytest.mark.parametrize("p", PARAMS)
def test_free_surface_and_interface(p):
    """P_RR(1) = -Gamma (the surface tension's normal traction on the unit cylinder); P_RR continuous at rho."""
    st, rho, mu, gamma = base(*p), p[0], p[3], p[4]
    assert st.nominal_stress(1.0)[0] == pytest.approx(-gamma, abs=1e-12 * mu)
    inner = st.nominal_stress(rho * (1 - 1e-14))[0]
    outer = st.nominal_stress(rho)[0]
    assert abs(inner - outer) < 1e-10 * mu
    assert st.pressure(0.5 * rho) == pytest.approx(st.axoplasm_pressure())


@pytest.mark.parametrize("rho, la, mu, Ro", [(0.8, 0.5, 300.0, 2.3), (0.45, 0.3, 17.0, 0.37)])
def test_printed_constants_with_a_dimensional_radius(rho, la, mu, Ro):
    """Eq. (9) and the printed C1, C2 (written for any Ro, mu_i = 1) give, at R = Ro X, the dimensionless pressure at X."""
    A = (la**6 - 1) / la**2
    C2 = mu * (la**6 - la**6 * math.log(Ro) + math.log(Ro)) / la**2  # printed, after eq. (9)
    C1 = 1 + (la**6 - 1) * mu * (math.log(rho * Ro) - math.log(Ro)) / la**2  # printed: log(Ri) - log(Ro)
    st = BaseState.of(Axon(rho, la, mu=mu))
    for X in (rho + 0.1 * (1 - rho), 0.7 * rho + 0.3, 1.0):
        assert mu * A * math.log(X * Ro) + C2 == pytest.approx(float(st.pressure(X)), rel=1e-13)
    assert C1 == pytest.approx(st.axoplasm_pressure(), rel=1e-13)


def test_axoplasm_is_compressed_and_cortex_in_tension():
    st = base(0.8, 0.5, 0.5, 300.0, 0.0)
    P_RR, P_TT, P_ZZ = st.nominal_stress(0.4)
    assert P_RR == pytest.approx(P_TT) and P_RR < 0
    P_RR, P_TT, P_ZZ = st.nominal_stress(0.95)
    assert P_TT > 0 and P_ZZ > 0
    # hoop-dominated contraction: the hoop stress exceeds the axial one
    P_RR, P_TT, P_ZZ = base(0.8, 0.4, 0.8, 300.0, 0.0).nominal_stress(0.95)
    assert P_TT > P_ZZ


def test_reference_energy_is_integral_of_density():
    st, L = base(0.8, 0.4, 0.6, 300.0, 0.0), 9.0
    R = np.linspace(0, 1, 200001)
    integral = np.trapezoid(st.energy_density(R) * R, R) * L
    assert integral == pytest.approx(st.reference_energy(L), rel=1e-4)
    assert BaseState.of(Axon(0.8, 1.0, mu=300.0)).reference_energy(L) == 0.0


def test_batch_state_broadcasts_rho():
    axons = [Axon(r, 0.4) for r in (0.6, 0.7, 0.9)]
    batch = BaseState.batch(axons, mu=5.0)
    for a, p in zip(axons, batch.axoplasm_pressure()):
        assert p == pytest.approx(BaseState.of(a, mu=5.0).axoplasm_pressure(), rel=1e-15)
    with pytest.raises(ValueError, match="share"):
        BaseState.batch([Axon(0.6, 0.4), Axon(0.6, 0.5)])


@pytest.mark.parametrize(
    "kwargs, word",
    [({"rho": 1.0, "lambda_a": 0.5}, "rho"), ({"rho": 0.0, "lambda_a": 0.5}, "rho"), ({"rho": 0.5, "lambda_a": 0.0}, "lambda_a"),
     ({"rho": 0.5, "lambda_a": 1.01}, "lambda_a"), ({"rho": float("nan"), "lambda_a": 0.5}, "rho"), ({"rho": "x", "lambda_a": 0.5}, "rho"),
     ({"rho": 0.5, "lambda_theta": 0.5}, "lambda_z"), ({"rho": 0.5, "lambda_a": 0.5, "lambda_theta": 0.4, "lambda_z": 0.3}, "not all three"),
     ({"rho": 0.5, "lambda_a": 0.5, "lambda_z": 1.5}, "lambda_z"), ({"rho": 0.5, "lambda_a": 0.5, "mu": -1}, "mu"),
     ({"rho": 0.5, "lambda_a": 0.5, "gamma": -0.1}, "gamma"), ({"rho": 0.5, "lambda_a": 0.5, "gamma": float("inf")}, "gamma")],
)
def test_validation(kwargs, word):
    with pytest.raises(ParameterError, match=word):
        Axon(**kwargs)


def test_model_object():
    a = Axon(0.5, 1.0)
    assert a.lambda_a == 1.0 and a.isotropic and a.mu is None and a.gamma == 0.0 and a.affine_in("mu")
    b = Axon(0.5, 0.6, lambda_z=0.9)  # lambda_theta defaults to lambda_a
    assert (b.lambda_theta, b.lambda_z) == (0.6, 0.9) and not b.isotropic
    with pytest.raises(ParameterError, match="anisotropic"):
        b.lambda_a
    assert b.parameters() == {"rho": 0.5, "lambda_theta": 0.6, "lambda_z": 0.9}
    assert a.replace(lambda_a=0.4, mu=3.0) == Axon(0.5, 0.4, mu=3.0) and a.replace(gamma=2.0).affine_in("mu") is False
    with pytest.raises(ParameterError, match="rho"):
        a.replace(rho=2.0)
    with pytest.raises(ParameterError, match="gamma must be >= 0"):
        a.replace(gamma=-1.0)
    with pytest.raises(AttributeError):
        a.rho = 0.7  # frozen


def test_mode_and_k_and_m_validation():
    assert Mode(0.5).m == 0 and Mode(0.5, 2).wavelength == pytest.approx(4 * math.pi)
    assert Mode([0.3, 0.4], 1) == Mode(np.array([0.3, 0.4]), 1) and Mode(0.3) != Mode(0.3, 1)
    with pytest.raises(ParameterError, match="k"):
        Mode(-0.5)
    with pytest.raises(ParameterError, match="m"):
        Mode(0.5, 1.5)
    with pytest.raises(ParameterError, match="k"):
        check_k([0.5, -1.0])
    with pytest.raises(ParameterError, match="k"):
        check_k([np.inf])
    with pytest.raises(ParameterError, match="m"):
        check_m(-1)
    assert check_m(2.0) == 2
