"""The command line with surface tension and anisotropic active strain: JSON keys, files, one-line errors."""

import csv
import json

import pytest

from axonbeading.cli import main
from axonbeading.linear.general import long_wave_gamma
from axonbeading.model import Axon


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_critical_with_tension_keeps_the_keys_and_adds_the_regime(capsys):
    code, out, _ = run(capsys, "critical", "--rho", "0.9", "--lambda-a", "0.5", "--gamma", "10", "--json")
    d = json.loads(out)
    assert code == 0 and {"k_cr", "mu_cr", "wavelength", "m", "rho", "lambda_a", "gamma"} <= set(d)
    assert d["regime"] == "finite-wavelength"
    assert d["mu_cr"] == pytest.approx(566.52377827774, rel=1e-10) and d["k_cr"] == pytest.approx(0.65955638355429, rel=1e-10)
    assert d["mu_long_wave"] == pytest.approx((10 - 6 * 0.81) / (2 * 0.19 * (1 / 16 + 8)), rel=1e-14)
    code, out, _ = run(capsys, "critical", "--rho", "0.9", "--lambda-a", "0.5", "--json")
    assert json.loads(out)["regime"] == "finite-wavelength" and "mu_long_wave" not in json.loads(out)


def test_critical_solve_for_gamma_long_wave_and_finite(capsys):
    code, out, _ = run(capsys, "critical", "--rho", "0.9", "--lambda-a", "0.5", "--mu", "5", "--solve-for", "gamma", "--json")
    d = json.loads(out)
    assert code == 0 and d["k_cr"] == 0 and d["wavelength"] is None and d["regime"] == "long-wave"
    assert d["gamma_cr"] == pytest.approx(long_wave_gamma(Axon(0.9, 0.5, mu=5.0)), rel=1e-14)
    code, out, _ = run(capsys, "critical", "--rho", "0.9", "--lambda-a", "0.5", "--mu", "5", "--solve-for", "gamma")
    assert "long-wave" in out and "infinite" in out
    code, out, _ = run(capsys, "critical", "--rho", "0.9", "--lambda-theta", "0.5", "--lambda-z", "0.5", "--mu", "300",
                       "--solve-for", "gamma", "--json")
    d = json.loads(out)
    assert d["regime"] == "finite-wavelength" and d["gamma_cr"] == pytest.approx(99.267705154654, rel=1e-9)


def test_marginal_solve_for_gamma_json(capsys):
    code, out, _ = run(capsys, "marginal", "--rho", "0.9", "--lambda-a", "0.5", "--mu", "300", "--solve-for", "gamma",
                       "--k", "0.01", "0.6", "1.5", "--json")
    d = json.loads(out)
    assert code == 0 and set(d) >= {"k", "gamma"} and d["k"] == [0.01, 0.6, 1.5]
    assert d["gamma"][1] == pytest.approx(105.04224487, rel=1e-8) and d["gamma"][2] is None
    code, out, _ = run(capsys, "marginal", "--rho", "0.9", "--lambda-a", "0.5", "--gamma", "5", "--k", "0.3", "0.6", "--json")
    assert json.loads(out)["mu"][1] == pytest.approx(597.50006133, rel=1e-8)


def test_maps_of_anisotropy_and_of_the_regime(capsys, tmp_path):
    code, out, _ = run(capsys, "map", "--rho", "0.9", "--lambda-theta", "0.4:0.6:2", "--lambda-z", "0.5:0.7:2", "--out",
                       str(tmp_path / "aniso"), "--no-progress")
    rows = list(csv.DictReader(open(tmp_path / "aniso" / "critical_map.csv")))
    assert code == 0 and list(rows[0])[:4] == ["lambda_theta", "lambda_z", "k_cr", "mu_cr"] and len(rows) == 4
    assert (tmp_path / "aniso" / "map_mu_lambda_theta_lambda_z.png").exists()
    code, out, _ = run(capsys, "map", "--rho", "0.9", "--mu", "20", "--lambda-a", "0.3:1:3", "--solve-for", "gamma", "--out",
                       str(tmp_path / "regime"), "--no-progress")
    rows = list(csv.DictReader(open(tmp_path / "regime" / "critical_map.csv")))
    assert code == 0 and list(rows[0]) == ["rho", "lambda_a", "k_cr", "gamma_cr", "wavelength", "status", "regime"]
    assert [r["regime"] for r in rows] == ["finite-wavelength", "long-wave", "long-wave"] and "regime:" in out


def test_units_with_tension(capsys):
    code, out, _ = run(capsys, "units", "--radius", "0.5um", "--cortex", "50nm", "--lambda-a", "0.5", "--mu-axoplasm", "10Pa",
                       "--mu-ratio", "300", "--tension", "50pN/um", "--json")
    d = json.loads(out)
    assert code == 0 and d["gamma"] == pytest.approx(10.0, rel=1e-12) and d["tension_pN_per_um"] == pytest.approx(50.0)
    assert d["mu_cr"] == pytest.approx(566.52377827774, rel=1e-9) and d["stable"] is True
    assert d["gamma_cr"] == pytest.approx(99.267705154654, rel=1e-9)
    assert d["critical_tension_pN_per_um"] == pytest.approx(99.267705154654 * 10 * 0.5, rel=1e-9)


@pytest.mark.parametrize("argv, word", [
    (["critical", "--rho", "0.9", "--lambda-a", "0.5", "--gamma", "-1"], "gamma"),
    (["critical", "--rho", "0.9", "--lambda-a", "0.5", "--gamma", "inf"], "gamma"),
    (["critical", "--rho", "0.9", "--lambda-theta", "1.2", "--lambda-z", "0.5"], "lambda_theta"),
    (["critical", "--rho", "0.9", "--lambda-theta", "0.5", "--lambda-z", "0"], "lambda_z"),
    (["critical", "--rho", "0.9", "--lambda-a", "0.5", "--lambda-theta", "0.5", "--lambda-z", "0.6"], "lambda-a"),
    (["critical", "--rho", "0.9", "--lambda-theta", "0.5"], "lambda-z"),
    (["marginal", "--rho", "0.9", "--lambda-a", "0.5", "--solve-for", "gamma", "--k", "0.5"], "--mu"),
    (["critical", "--rho", "0.9", "--lambda-a", "0.5", "--mu", "3", "--solve-for", "gamma", "--gamma", "2"], "gamma"),
    (["map", "--rho", "0.8:0.9:2", "--lambda-theta", "0.4:0.5:2", "--lambda-z", "0.5:0.6:2", "--out", "x"], "two axes"),
    (["units", "--radius", "0.5um", "--cortex", "50nm", "--lambda-a", "0.5", "--tension", "50pN/um"], "axoplasm"),
    (["units", "--radius", "0.5um", "--cortex", "50nm", "--lambda-a", "0.5", "--mu-axoplasm", "1Pa", "--tension", "5Pa"], "tension"),
    (["capillary", "--rho", "0.9", "--lambda-a", "0.9", "--mu", "2", "--gamma-max", "8", "--length", "-3", "--out", "x"], "length"),
])
def test_bad_input_one_line_error(capsys, argv, word):
    code, out, err = run(capsys, *argv)
    assert code == 2 and len(err.strip().splitlines()) == 1 and word in err, err
