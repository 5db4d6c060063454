"""``reproduce`` on a tiny plan: every step, the report, continuation of an interrupted run."""

import copy
import json
import math
from dataclasses import replace

import pytest

pytest.importorskip("dolfinx_solver")

from axonbeading.cli import main  # noqa: E402
from axonbeading.workflows.report import checks, write_report  # noqa: E402
from axonbeading.workflows.reproduce import QUICK, reproduce  # noqa: E402

pytestmark = pytest.mark.xdist_group("reproduce")  # one worker: the module shares its expensive fixtures


TINY = replace(QUICK, name="tiny", h=0.2, pitchfork_h=0.25, map_rho=(0.8, 0.9, 3), map_lambda_a=(0.4, 0.6, 3), curve_points=40,
               tension_lambda_a=(0.3, 1.0, 3), tension_mus=(2.0, 300.0), strain_grid=(0.3, 1.0, 4), capillary_h=0.4,
               azimuthal_points=8, mu_max=1200.0, save_at=(1000.0,), error_hs=(0.2, 0.3), error_mus=(1000.0,), frames=6,
               criticality_h=0.3, criticality_gammas=(120.0, 140.0, 2), states_steps=0,  # states: test_deflation
               bending_hs=(0.2, 0.3), bending_mus=(700.0,), drained_poissons=(0.3, 0.49),
               poro_h=0.4, poro_t_end=2.0, poro_rates=())  # the depolymerising cells: test_poro (both limits), below


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    return out, reproduce(out, TINY, log=lambda *_: None)


def test_every_step_and_the_report(tiny):
    out, res = tiny
    for f in ("report.md", "report.html", "tables/critical_points.csv", "tables/critical_map.csv", "figures/fig3_marginal_curves.png",
              "figures/fig4_critical_map.png", "figures/fig5_amplitude.png", "figures/fig6_energy.png", "figures/fig7_deformed.png",
              "figures/fig8_revolved.png", "figures/animation_rho0.9.gif", "runs/rho0.8/state_mu1000.xdmf"):
        assert (out / f).stat().st_size > 0, f
    cp = {(c["rho"], c["lambda_a"]): c for c in res["linear"]["critical_points"]}
    assert cp[(0.8, 0.5)]["mu_cr"] == pytest.approx(361.4875317, rel=1e-9)
    assert res["linear"]["printed_a12"]["mu"] == pytest.approx(117, rel=0.02)
    fem = res["postbuckle_rho0.9"]["summary"]
    assert abs(fem["relative_difference"]) < 5e-3  # coarse mesh: FEM onset near the linear threshold
    assert 0.45 < res["postbuckle_rho0.9"]["final"]["delta_r"] < 0.55
    assert 0.45 < res["pitchfork"]["beta"] < 0.55
    verdicts = {c.statement: c.holds for c in checks(res)}
    assert len(verdicts) == 22 and all(v is True for v in verdicts.values()), verdicts
    poro = res["poro"]  # issue 23: the FEM growth rate's zero against the drained linear threshold; beads in time
    assert poro["rates"][0] < 0 < poro["rates"][1]
    assert poro["fem_threshold"] == pytest.approx(poro["summary"]["drained_threshold"], rel=1e-4)
    assert 1.0 < poro["summary"]["onset_time"] < 1.2 and poro["summary"]["delta_r_final"] > 0.1
    bath = poro["osmotic"]  # issue 23: the osmotic step that beads the cell at 0.8 mu_d, by collocation and by the FEM (h = 0.4)
    assert bath["collocation"] == pytest.approx(0.15987587, rel=1e-7) and bath["fem"] == pytest.approx(bath["collocation"], rel=2e-3)
    assert bath["march"]["onset_time"] is not None and bath["march"]["swollen_growth_rate"] > 0
    assert "### An osmotic bath" in (out / "report.md").read_text()
    drained = {r["poisson"]: r for r in res["drained"]["rows"]}  # issue 23: the long-wave and the finite-wavelength regimes
    assert drained[0.3]["regime"] == "long-wave" and drained[0.3]["mu_cr"] == pytest.approx(27.84751879, rel=1e-8)
    assert drained[0.49]["k_cr"] == pytest.approx(0.57525614, rel=1e-7) and res["drained"]["routes_worst"] < 1e-8
    bend = {r["h"]: r for r in res["bending"]["rows"]}  # issue 24: m = 1, 2 and the torsion of the state at mu = 700
    for h in (0.2, 0.3):
        assert bend[h]["negative_1"] == bend[h]["negative_2"] == 0 and bend[h]["theta_min_1"] == pytest.approx(math.pi / 2)
    assert bend[0.2]["min_1"] == pytest.approx(bend[0.3]["min_1"], rel=3e-3) and 7.1 < bend[0.2]["min_1"] < 7.3
    assert bend[0.2]["min_2"] == pytest.approx(bend[0.3]["min_2"], rel=1e-2)
    assert bend[0.2]["negative_torsion"] == 0 and bend[0.3]["negative_torsion"] > 0  # the coarse mesh's axis (a resolution limit)
    md = (out / "report.md").read_text()
    assert "## Do beaded axons bend, ovalise or twist?" in md and "## A drained axoplasm" in md
    assert "## A poroelastic axoplasm: beads in time" in md and "(runs/poro/kymograph.png)" in md
    assert "det(rho Sigma - Z Omega)" in md and "| 0.8 | 0.5 | 0.6915435833 |" in md
    html = (out / "report.html").read_text()
    assert html.count("data:image/png;base64") >= 8 and "<table>" in html


def test_the_discretisation_table(tiny, tmp_path):
    """h = 0.2 and 0.3 with the augmented term: the run of the post-buckling step is reused (same numbers), the report's
    table puts each against the finest.  The plain P2/P0 formulation (augmentation 0, no stability, steps <= 0.02) on
    h = 0.3: its beaded branch ends where Newton fails on it (mu = 621 here), which the table and the report say."""
    from axonbeading.workflows.report import _discretisation_section
    from axonbeading.workflows.reproduce import step_discretisation

    out, res = tiny
    rows = {(r["h"], r["augmentation"]): r for r in res["discretisation"]["rows"]}
    assert sorted(rows) == [(0.2, 1.0), (0.3, 1.0)]
    assert rows[(0.2, 1.0)]["run_dir"] == "runs/rho0.9" and rows[(0.3, 1.0)]["run_dir"] == "runs/discretisation/h0.3_c1"
    assert rows[(0.2, 1.0)]["onset_mu"] == res["postbuckle_rho0.9"]["summary"]["onset_mu"]
    for r in rows.values():
        assert abs(r["onset_mu"] / r["linear_mu"] - 1) < 5e-3 and 0.43 < r["delta_r_1000"] < 0.45
    md = (out / "report.md").read_text()
    assert "## Discretisation error of the FEM numbers" in md and "| 0.2 | augmented (this package) | 6430 |" in md
    assert "the paper's is h = 0.0354" in md and (out / "tables" / "discretisation.csv").exists()
    plain = step_discretisation(replace(TINY, error_hs=(0.3,), error_augmentations=(0.0,), error_mus=(700.0,)), tmp_path,
                                lambda *_: None)["rows"][0]
    assert abs(plain["onset_mu"] / plain["linear_mu"] - 1) < 3e-2  # the plain onset converges more slowly: -2.3 % at h = 0.3
    assert 0.3 < plain["delta_r_reached"] < 0.5 and 600 < plain["mu_reached"] < 700 and math.isnan(plain["delta_r_700"])
    section = "\n".join(_discretisation_section({"rho": 0.9, "lambda_a": 0.5, "mus": [700.0], "rows": [rows[(0.2, 1.0)], plain]},
                                                TINY))
    line = next(x for x in section.splitlines() if x.startswith("| 0.3 | plain P2/P0 (the paper's) | 3434 |"))
    assert line.split(" | ")[4] == "not reached"  # its Delta r(700) cell
    assert f"h = 0.3: at mu = {plain['mu_reached']:.6g}" in section


def test_a_second_call_continues(tiny):
    out, res = tiny
    (out / "data" / "map.json").unlink()
    lines = []
    again = reproduce(out, TINY, log=lines.append)
    assert any(line.startswith("map: ") and "kept" not in line for line in lines)
    assert sum("kept" in line for line in lines) == 12
    assert again["postbuckle_rho0.8"] == json.loads(json.dumps(res["postbuckle_rho0.8"]))


def test_other_plan_in_the_same_folder_is_an_error(tiny, capsys):
    out, _ = tiny
    with pytest.raises(ValueError, match="tiny"):
        reproduce(out, replace(TINY, h=0.12), log=lambda *_: None)
    assert main(["reproduce", "--quick", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "other settings" in err[-1]


def _depolymerised(slow_onset=57.565, fast_onset=586.38):
    """The poro step's depolymerising cells as the quick plan's step records them (measured at rho 0.9, h = 0.4: the
    slow one beads at 1.18 mu_d = 48.61, the fast one at 0.986 mu_u = 594.54)."""
    common = {"mu": 38.887, "delta_r_final": 0.1, "steps": 170, "error": None}
    return [{**common, "depolymerisation_rate": 0.01, "onset_time": 39.226, "drained_time": 22.314, "undrained_time": 272.71,
             "mu_onset": slow_onset, "run_dir": "runs/poro_rate0.01"},
            {**common, "depolymerisation_rate": 100.0, "onset_time": 0.027133, "drained_time": 0.0022314, "undrained_time": 0.027271,
             "mu_onset": fast_onset, "run_dir": "runs/poro_rate100"}]


def test_the_depolymerisation_statement(tiny):
    """It holds where the slow cell beads below 1.5 mu_d and the fast one within 5 % of mu_u (the tiny plan's poro
    summary: rho 0.9, h = 0.4), and not otherwise."""
    from axonbeading.workflows.report import _depolymerisation_check, _depolymerisation_lines

    _, res = tiny
    poro = {**res["poro"], "depolymerised": _depolymerised()}
    assert poro["summary"]["drained_threshold"] == pytest.approx(48.609, rel=1e-4)
    assert _depolymerisation_check(poro).holds is True
    assert _depolymerisation_check({**poro, "depolymerised": _depolymerised(slow_onset=80.0)}).holds is False
    assert _depolymerisation_check({**poro, "depolymerised": _depolymerised(fast_onset=640.0)}).holds is False
    assert "| 100 | 0.027133 |" in "\n".join(_depolymerisation_lines(poro))


def test_statements_that_fail_or_are_not_checked_are_reported(tiny, tmp_path):
    _, res = tiny
    bad = copy.deepcopy(res)
    bad["linear"]["critical_points"][0]["k_cr"] = 0.9  # outside the printed [0.5, 0.76]
    bad["map"]["k_cr_line_deviation"] = None  # too few points for the line fit
    del bad["pitchfork"]  # a plan without the pitchfork step
    bad["bending"]["rows"][0]["negative_1"] = 3  # a bending instability on the finest mesh
    bad["drained"]["routes_worst"] = 1e-3  # the two routes of the drained thresholds apart
    bad["poro"]["depolymerised"] = _depolymerised(fast_onset=300.0)  # the fast one beading half way to the undrained threshold
    bad["poro"]["osmotic"]["fem"] *= 1.01  # the FEM's beading step 1 % from the collocation's
    cs = checks(bad)

    def find(prefix):
        return next(c for c in cs if c.statement.startswith(prefix))

    assert len(cs) == 22
    assert find("a hypo-osmotic step beads").holds is False and "(+1.0e-02, h = 0.4)" in find("a hypo-osmotic step").computed
    fast = find("a network that softens slower")
    assert fast.holds is False and "r tau = 100: Delta r = 0.01 at t = " in fast.computed and "mu/m = 300" in fast.computed
    drained = find("a drained axoplasm")
    assert drained.holds is False and "Bessel at k = 0.6587: 1.0e-03" in drained.computed
    k = find("k_cr of the figures' parameters")
    assert k.holds is False and k.verdict == "does not hold" and "0.9000]" in k.computed
    assert find("k_cr depends (about) linearly on rho").verdict == "not checked"
    bending = find("beaded axons neither bend")
    assert bending.holds is False and "on h = 0.2 m = 1: 3 negative" in bending.computed and "on h = 0.3: m = 1: 0 negative" in bending.computed
    assert sum(c.holds is True for c in cs) == 16
    write_report(tmp_path, TINY, bad, {name: 60.0 for name in bad}, {"axonbeading": "test"})
    md = (tmp_path / "report.md").read_text()
    assert "16 of 22 statements hold, the others are discussed below." in md
    assert "| **does not hold** |" in md and "| **not checked** |" in md
