"""The command-line contract: JSON fields, files, one-line errors with non-zero exit."""

import csv
import json
import subprocess
import sys

import pytest

from axonbeading.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_critical_json(capsys):
    code, out, _ = run(capsys, "critical", "--rho", "0.8", "--lambda-a", "0.5", "--json")
    d = json.loads(out)
    assert code == 0 and d["m"] == 0
    assert d["k_cr"] == pytest.approx(0.69154358332, rel=1e-9)
    assert d["mu_cr"] == pytest.approx(361.487531664, rel=1e-9)
    assert d["wavelength"] == pytest.approx(9.0857401597, rel=1e-9)


def test_critical_stable_gives_nulls(capsys):
    code, out, _ = run(capsys, "critical", "--rho", "0.8", "--lambda-a", "1", "--json")
    d = json.loads(out)
    assert code == 0 and d["k_cr"] is None and d["mu_cr"] is None and d["wavelength"] is None
    code, out, _ = run(capsys, "critical", "--rho", "0.8", "--lambda-a", "0.5", "--m", "2", "--json")
    assert json.loads(out)["mu_cr"] is None


def test_marginal_json_with_null_beyond_k_max(capsys):
    code, out, _ = run(capsys, "marginal", "--rho", "0.8", "--lambda-a", "0.5", "--k", "0.25", "0.5", "0.75", "1.0", "--json")
    d = json.loads(out)
    assert d["k"] == [0.25, 0.5, 0.75, 1.0]
    assert d["mu"][0] == pytest.approx(1452.88604687, rel=1e-8)
    assert d["mu"][3] is None  # k_max = 0.99745 for these parameters


def test_marginal_default_writes_plot(capsys, tmp_path):
    code, out, _ = run(capsys, "marginal", "--rho", "0.8", "--lambda-a", "0.5", "--out", str(tmp_path))
    assert code == 0 and "k_cr = 0.6915435833" in out
    for name in ("marginal_rho0.8_la0.5_m0.png", "marginal_rho0.8_la0.5_m0.pdf", "mode_rho0.8_la0.5_m0.png"):
        assert (tmp_path / name).stat().st_size > 1000
    assert len(json.loads((tmp_path / "marginal_rho0.8_la0.5_m0.json").read_text())["k"]) == 200


def test_map_csv(capsys, tmp_path):
    code, out, err = run(capsys, "map", "--rho", "0.8:0.9:2", "--lambda-a", "0.4:0.5:2", "--out", str(tmp_path))
    assert code == 0
    rows = list(csv.DictReader(open(tmp_path / "critical_map.csv")))
    assert [list(r) for r in rows][0] == ["rho", "lambda_a", "k_cr", "mu_cr", "wavelength", "status"]
    assert {r["status"] for r in rows} == {"ok"}
    assert len(rows) == 4
    r = [r for r in rows if float(r["rho"]) == 0.8 and float(r["lambda_a"]) == 0.5][0]
    assert float(r["mu_cr"]) == pytest.approx(361.487531664, rel=1e-9)
    assert (tmp_path / "fig4_critical_map.png").exists() and (tmp_path / "fig4_critical_map.pdf").exists()


def test_map_keeps_going_past_a_point_neutral_below_mu_min(capsys, tmp_path):
    code, out, err = run(capsys, "map", "--rho", "0.5:0.8:2", "--lambda-a", "0.12:0.5:2", "--out", str(tmp_path), "--no-progress")
    assert code == 0 and "2 below_mu_min" in out and "--mu-min" in out
    rows = {(float(r["rho"]), float(r["lambda_a"])): r for r in csv.DictReader(open(tmp_path / "critical_map.csv"))}
    assert rows[(0.5, 0.12)]["status"] == "below_mu_min" and rows[(0.5, 0.12)]["mu_cr"] == ""
    assert float(rows[(0.8, 0.5)]["mu_cr"]) == pytest.approx(361.487531664, rel=1e-9)
    code, out, err = run(capsys, "map", "--rho", "0.8", "--lambda-a", "0.12", "--mu-min", "0", "--out", str(tmp_path), "--no-progress")
    assert code == 0 and "below_mu_min" not in out
    assert float(next(csv.DictReader(open(tmp_path / "critical_map.csv")))["mu_cr"]) == pytest.approx(0.99000396198, rel=1e-9)


@pytest.mark.parametrize(
    "argv, word",
    [
        (["critical", "--rho", "1.5", "--lambda-a", "0.5"], "rho"),
        (["critical", "--rho", "0", "--lambda-a", "0.5"], "rho"),
        (["critical", "--rho", "abc", "--lambda-a", "0.5"], "rho"),
        (["critical", "--rho", "nan", "--lambda-a", "0.5"], "rho"),
        (["critical", "--rho", "0.8", "--lambda-a", "inf"], "lambda_a"),
        (["critical", "--rho", "0.8", "--lambda-a", "1.5"], "lambda_a"),
        (["critical", "--rho", "0.8", "--lambda-a", "0.5", "--m", "-1"], "m"),
        (["marginal", "--rho", "0.8", "--lambda-a", "0.5", "--k", "0.5", "-2"], "k"),
        (["map", "--rho", "0.7:0.9", "--lambda-a", "0.5", "--out", "x"], "rho"),
        (["map", "--rho", "0.7:0.9:0", "--lambda-a", "0.5", "--out", "x"], "rho"),
        (["map", "--rho", "0.7:1.2:3", "--lambda-a", "0.5", "--out", "x"], "rho"),
        (["map", "--rho", "0.8", "--lambda-a", "a:b:c", "--out", "x"], "lambda_a"),
        (["critical", "--lambda-a", "0.5"], "rho"),
        (["critical", "--rho", "0.5", "--lambda-a", "0.12"], "--mu-min"),
        (["postbuckle", "--rho", "0.8", "--lambda-a", "0.5", "--mu-min", "-1", "--out", "x"], "mu-min"),
    ],
)
def test_bad_input_one_line_error(capsys, argv, word):
    code, out, err = run(capsys, *argv)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("axonbeading: error:") and word in lines[0]
    assert "Traceback" not in err


def test_console_script_unwritable_output(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    p = subprocess.run(
        [sys.executable, "-m", "axonbeading.cli", "map", "--rho", "0.8", "--lambda-a", "0.5", "--out", str(blocker / "sub"), "--no-progress"],
        capture_output=True, text=True,
    )
    assert p.returncode == 2 and "Traceback" not in p.stderr and len(p.stderr.strip().splitlines()) == 1


def test_every_option_of_every_command_has_a_help_text():
    import argparse

    from axonbeading.cli import build_parser

    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    missing = [f"{name} {a.option_strings[0] if a.option_strings else a.dest}" for name, p in sub.choices.items()
               for a in p._actions if not a.help and not isinstance(a, argparse._HelpAction)]
    assert missing == []


def test_run_folder_options_are_checked_before_any_work(tmp_path, capsys):
    """`--h` coarser than half the radius, `--mu-max` below the start, `--out` naming a file: one line each, exit 2."""
    from axonbeading.cli import main

    (tmp_path / "file").write_text("x")
    for argv, word in [(["postbuckle", "--rho", "0.8", "--lambda-a", "0.5", "--h", "5", "--out", str(tmp_path / "a")], "h must be in (0, 0.5]"),
                       (["postbuckle", "--rho", "0.8", "--lambda-a", "0.5", "--mu-max", "0.5", "--out", str(tmp_path / "b")], "--mu-max: mu_max must be > 1"),
                       (["postbuckle", "--rho", "0.8", "--lambda-a", "0.5", "--out", str(tmp_path / "file")], "is not a folder"),
                       (["damage", "--rho", "0.8", "--lambda-a", "0.5", "--mu-healthy", "100", "--mu-damaged", "300", "--profile", "uniform",
                         "--out", str(tmp_path / "file")], "is not a folder")]:
        assert main(argv) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and word in err[0], err
