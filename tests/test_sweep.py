"""Parameter sweeps on Dask (issue 12): a local cluster, a scheduler and workers started as separate processes, a
worker killed during a task, the whole command killed and resumed, failures recorded, bad input."""

import csv
import json
import math
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from axonbeading import Axon
from axonbeading.cli import main
from axonbeading.linear import critical_point
from axonbeading.model import ParameterError
from axonbeading.workflows.postbuckle import delta_r_at
from axonbeading.workflows.sweep import SweepSpec, expand, run_sweep

EXE = str(Path(sys.executable).with_name("axonbeading"))
DASK = str(Path(sys.executable).with_name("dask"))


def _table(out):
    with open(out / "sweep.csv") as f:
        return list(csv.DictReader(f))


def _wait(predicate, timeout, what):
    t0 = time.time()
    while not predicate():
        if time.time() - t0 > timeout:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.2)


def _status(folder):
    path = folder / "task.json"
    try:
        return json.loads(path.read_text())["status"] if path.exists() else None
    except json.JSONDecodeError:
        return None


def test_grid_expansion_and_the_spec_checks():
    spec = SweepSpec("postbuckle", {"rho": [0.8, 0.9], "lambda_a": [0.3, 0.4, 0.5], "h": 0.2}, (700.0,))
    tasks = expand(spec)
    assert [t[0] for t in tasks[:2]] == ["rho0.8_lambda_a0.3", "rho0.8_lambda_a0.4"] and len(tasks) == 6
    assert all(p["h"] == 0.2 and p["mu_max"] == 2000.0 and p["k"] is None for _, p in tasks)
    assert spec.axes == ["rho", "lambda_a"] and spec.columns[-1] == "delta_r_at_700"
    for grid, word in [({"rho": [0.8], "h": [0.1]}, "h: not a parameter of task critical"), ({"rho": []}, "no points"),
                       ({"rho": [1.5]}, r"rho must be in \(0, 1\), got 1.5"), ({"lambda_a": [0.5]}, "needs rho")]:
        with pytest.raises(ParameterError, match=word):
            SweepSpec("critical", grid)
    with pytest.raises(ParameterError, match="h must be in"):
        SweepSpec("postbuckle", {"rho": [0.8], "h": [0.7]})
    with pytest.raises(ParameterError, match="task must be one of"):
        SweepSpec("bogus", {"rho": [0.8]})


def test_delta_r_at_interpolates_in_log_mu():
    """Exact at a branch point; elsewhere the PCHIP in log(mu) of a smooth curve to its O(step^3) error; NaN off the branch."""
    mu = np.exp(np.linspace(np.log(400.0), np.log(2000.0), 40))
    f = lambda m: 0.6 * np.tanh(np.log(m / 380.0))  # noqa: E731
    assert delta_r_at(mu, f(mu), mu[7]) == f(mu[7])
    assert delta_r_at(mu, f(mu), 700.0) == pytest.approx(f(700.0), abs=2e-5)
    assert math.isnan(delta_r_at(mu, f(mu), 3000.0))


def test_critical_sweep_on_a_local_cluster_equals_the_linear_engine(tmp_path):
    out = tmp_path / "crit"
    assert main(["sweep", "--task", "critical", "--rho", "0.8:0.9:2", "--lambda-a", "0.45", "0.55", "--out", str(out),
                 "--workers", "1", "--no-progress"]) == 0
    rows = _table(out)
    assert len(rows) == 4 and {r["status"] for r in rows} == {"ok"}
    for r in rows:
        cp = critical_point(Axon(float(r["rho"]), float(r["lambda_a"])))
        assert float(r["mu_cr"]) == pytest.approx(cp.mu_cr, rel=1e-12) and float(r["k_cr"]) == pytest.approx(cp.k_cr, rel=1e-12)
    assert (out / "mu_cr.png").exists() and (out / "wavelength.pdf").exists()
    assert main(["sweep", "--task", "critical", "--rho", "0.8:0.9:2", "--lambda-a", "0.45", "0.55", "--out", str(out)]) == 2
    before = (out / "tasks" / "rho0.8_lambda_a0.45" / "task.json").read_text()
    s = run_sweep(SweepSpec("critical", {"rho": [0.8, 0.9], "lambda_a": [0.45, 0.55]}), out, resume=True, figures=False)
    assert (s["skipped"], s["ok"]) == (4, 4)  # nothing reran, no cluster started
    assert (out / "tasks" / "rho0.8_lambda_a0.45" / "task.json").read_text() == before


def test_postbuckle_sweep_2x2_on_two_workers_records_failures_and_matches_a_single_run(tmp_path):
    """2 x 2 coarse post-buckling sweep (h = 0.3) on a local cluster of 2 workers, one grid point failing by design
    (lambda_a = 1: no contraction, the straight axon is stable at every mu, so there is no k_cr to run at): it is recorded
    with its error and the others finish; the task's numbers are those of the same run done alone."""
    from axonbeading.fem.forms import Discretisation
    from axonbeading.workflows.postbuckle import run_postbuckle

    out = tmp_path / "pb"
    code = main(["sweep", "--task", "postbuckle", "--rho", "0.8", "0.9", "--lambda-a", "0.5", "1", "--h", "0.3", "--mu-max", "400",
                 "--delta-r-at", "390", "--out", str(out), "--workers", "2", "--no-progress"])
    assert code == 0
    rows = {r["task"]: r for r in _table(out)}
    assert sorted(rows) == ["rho0.8_lambda_a0.5", "rho0.8_lambda_a1", "rho0.9_lambda_a0.5", "rho0.9_lambda_a1"]
    assert [rows[t]["status"] for t in sorted(rows)] == ["ok", "failed", "ok", "failed"]
    assert "stable for every mu" in rows["rho0.8_lambda_a1"]["error"]
    assert (out / "tasks" / "rho0.8_lambda_a1" / "error.txt").exists()
    ok = rows["rho0.8_lambda_a0.5"]
    alone = run_postbuckle(Axon(0.8, 0.5), tmp_path / "alone", disc=Discretisation(h=0.3), mu_max=400.0)
    assert float(ok["delta_r_final"]) == pytest.approx(alone["delta_r_final"], rel=1e-8)
    assert float(ok["onset_mu"]) == pytest.approx(alone["onset_mu"], rel=1e-9)
    assert float(ok["delta_r_at_390"]) > 0.1 and ok["stable_all"] == "True" and ok["attempts"] == "1"
    assert rows["rho0.9_lambda_a0.5"]["onset_mu"] == ""  # mu_max is below its onset (594.5)
    assert float(ok["bead_spacing"]) == pytest.approx(2 * math.pi / critical_point(Axon(0.8, 0.5)).k_cr, rel=1e-12)
    assert (out / "onset.png").exists() and (out / "delta_r_at_390.png").exists()


@pytest.mark.xdist_group("damage")  # beside the damage tests: the README example is run once
def test_damage_sweep_over_the_front_width_equals_the_single_runs(readme_damage, tmp_path):
    """The damage task is run_damage in a worker: the onset and the beads of a width-2 front are those of the run done
    alone (the README example, by the command line); a second width runs beside it."""
    _, alone = readme_damage
    out = tmp_path / "dmg"
    assert main(["sweep", "--task", "damage", "--rho", "0.8", "--lambda-a", "0.5", "--profile", "front", "--mu-healthy", "100",
                 "--mu-damaged", "600", "--front", "18", "--width", "2", "4", "--length", "36", "--h", "0.3", "--out", str(out),
                 "--no-progress"]) == 0
    rows = {r["task"]: r for r in _table(out)}
    assert sorted(rows) == ["width2", "width4"] and {r["status"] for r in rows.values()} == {"ok"}
    w2 = rows["width2"]
    assert float(w2["onset"]) == pytest.approx(alone["onset"], rel=1e-10)
    assert int(w2["n_beads"]) == alone["n_beads"] and float(w2["envelope_onset"]) == pytest.approx(alone["envelope_onset"], rel=1e-12)
    assert float(w2["mean_spacing"]) == pytest.approx(float(np.mean(alone["bead_spacings"])), rel=1e-10)
    assert (out / "onset.png").exists() and (out / "spacing_ratio.png").exists()


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _kill_group(proc):
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    proc.wait()


def test_scheduler_address_and_a_worker_killed_during_a_task(tmp_path):
    """`dask scheduler` and two `dask worker`s started here as processes; one worker is killed (SIGKILL, with its
    nanny) while it runs a task: the scheduler reruns that task on the other worker, which resumes it from its
    checkpoint; every task is in sweep.csv exactly once, ok."""
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    procs = [subprocess.Popen([DASK, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True, env=env)]
    try:
        for i in range(2):
            procs.append(subprocess.Popen([DASK, "worker", address, "--nthreads", "1", "--nworkers", "1", "--no-dashboard",
                                           "--name", f"w{i}"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                          start_new_session=True, env=env))
        out = tmp_path / "sweep"
        sweep = subprocess.Popen([EXE, "sweep", "--task", "postbuckle", "--rho", "0.8", "0.9", "--lambda-a", "0.5", "--h", "0.2",
                                  "--mu-max", "1200", "--scheduler", address, "--timeout", "30", "--out", str(out), "--json",
                                  "--no-progress"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        folders = [out / "tasks" / t for t in ("rho0.8", "rho0.9")]

        def running_with_points():
            return all(_status(f) == "running" and len((f / "branch.csv").read_text().splitlines()) > 15
                       if (f / "branch.csv").exists() else False for f in folders)

        _wait(running_with_points, 240, "both tasks to run past a checkpoint")
        workers = {json.loads((f / "task.json").read_text())["worker"].split(":")[1] for f in folders}
        assert len(workers) == 2  # one task per worker
        _kill_group(procs[1])  # worker w0 and its nanny
        stdout, stderr = sweep.communicate(timeout=400)
        assert sweep.returncode == 0, stderr
        summary = json.loads(stdout)
        assert (summary["tasks"], summary["ok"], summary["failed"]) == (2, 2, 0)
        rows = _table(out)
        assert sorted(r["task"] for r in rows) == ["rho0.8", "rho0.9"] and {r["status"] for r in rows} == {"ok"}
        assert sorted(r["attempts"] for r in rows) == ["1", "2"]
        rerun = next(r for r in rows if r["attempts"] == "2")
        with open(out / "tasks" / rerun["task"] / "branch.csv") as f:
            mus = [float(r["mu"]) for r in csv.DictReader(f)]
        assert len(mus) == int(rerun["points"]) and np.all(np.diff(mus) > 0)  # resumed: no point twice
        assert float(rerun["mu_reached"]) == pytest.approx(1200.0)
    finally:
        for p in procs[::-1]:
            _kill_group(p)


def test_dask_mpi_workers_run_fem_tasks_on_their_own_rank(tmp_path):
    """Under `mpirun -n 3 dask-mpi` (the user guide's launch) the workers are ranks of one MPI job: each task's PETSc
    lives on COMM_SELF (without that, PETSc's collective initialisation waits for the scheduler's rank forever)."""
    sched = tmp_path / "sched.json"
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    launch = subprocess.Popen([str(Path(sys.executable).with_name("mpirun")), "-n", "3", str(Path(sys.executable).with_name("dask-mpi")),
                               "--scheduler-file", str(sched), "--nthreads", "1", "--worker-class", "distributed.Worker",
                               "--dashboard-address", ":0"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                              start_new_session=True, env=env)
    try:
        _wait(sched.exists, 60, "the scheduler file")
        out = tmp_path / "sweep"
        p = subprocess.run([EXE, "sweep", "--task", "postbuckle", "--rho", "0.8", "0.9", "--lambda-a", "0.5", "--h", "0.3", "--mu-max",
                            "50", "--scheduler", str(sched), "--out", str(out), "--json", "--no-progress"],
                           capture_output=True, text=True, timeout=240)
        assert p.returncode == 0, p.stderr
        assert (json.loads(p.stdout)["ok"], len(_table(out))) == (2, 2)
        workers = {json.loads((out / "tasks" / t / "task.json").read_text())["worker"] for t in ("rho0.8", "rho0.9")}
        assert len(workers) == 2
    finally:
        _kill_group(launch)


def test_resume_after_the_whole_sweep_is_killed_skips_finished_tasks(tmp_path):
    out = tmp_path / "sweep"
    args = [EXE, "sweep", "--task", "postbuckle", "--rho", "0.8", "0.85", "--lambda-a", "0.5", "--h", "0.3", "--mu-max", "700",
            "--workers", "1", "--out", str(out), "--no-progress"]
    proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    first, second = out / "tasks" / "rho0.8", out / "tasks" / "rho0.85"

    def second_under_way():
        return _status(first) == "ok" and (second / "branch.csv").exists() and len((second / "branch.csv").read_text().splitlines()) > 5

    _wait(second_under_way, 240, "the first task done and the second under way")
    _kill_group(proc)
    record = (first / "task.json").read_text()
    p = subprocess.run([*args, "--resume", "--json"], capture_output=True, text=True, timeout=400)
    assert p.returncode == 0, p.stderr
    summary = json.loads(p.stdout)
    assert (summary["skipped"], summary["ok"]) == (1, 2)
    assert (first / "task.json").read_text() == record  # not run again
    rows = _table(out)
    assert [r["task"] for r in rows] == ["rho0.8", "rho0.85"] and rows[1]["attempts"] == "2" and rows[1]["status"] == "ok"
    with open(second / "branch.csv") as f:
        mus = [float(r["mu"]) for r in csv.DictReader(f)]
    assert len(mus) == int(rows[1]["points"]) and np.all(np.diff(mus) > 0)  # resumed from its checkpoint, no point twice
    assert not (second / "task.lock").exists()


def test_bad_sweep_input_is_one_line(capsys, tmp_path):
    cases = [(["--task", "bogus", "--rho", "0.8"], "invalid choice"),
             (["--task", "critical", "--rho", "0.8", "--lambda-a", "0.5", "--h", "0.1"], "h: not a parameter of task critical"),
             (["--task", "critical", "--rho", "0.8:0.9:0", "--lambda-a", "0.5"], "rho must be a number or start:stop:count (1 <= count <= 10000), got '0.8:0.9:0'"),
             (["--task", "critical", "--rho", "2", "--lambda-a", "0.5"], "rho must be in (0, 1), got 2"),
             (["--task", "postbuckle", "--rho", "0.8", "--lambda-a", "0.5", "--workers", "0"], "workers must be an integer >= 1"),
             (["--task", "critical", "--rho", "0.8", "0.9"], "task rho0.8: the active strain needs lambda_a"),
             (["--task", "critical", "--rho", "0.8", "0.8:0.9:2", "--lambda-a", "0.5"], "rho: 0.8 given twice"),
             (["--task", "postbuckle", "--rho", "0.8", "--lambda-a", "0.5", "--threads-per-worker", "2"], "threads-per-worker must be 1"),
             (["--task", "damage", "--rho", "0.8", "--lambda-a", "0.5", "--mu-healthy", "100", "--mu-damaged", "300", "--front", "50",
               "--width", "2", "--length", "30"], "position")]
    for args, word in cases:
        assert main(["sweep", *args, "--out", str(tmp_path / "never")]) == 2
        err = capsys.readouterr().err.strip()
        assert word in err and len(err.splitlines()) == 1, err
    t0 = time.time()
    code = main(["sweep", "--task", "critical", "--rho", "0.8", "--lambda-a", "0.5", "--scheduler", f"tcp://127.0.0.1:{_free_port()}",
                 "--timeout", "2", "--out", str(tmp_path / "never")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and "is not reachable within 2 s" in err and len(err.splitlines()) == 1, err
    assert time.time() - t0 < 15
    assert main(["sweep", "--task", "critical", "--rho", "0.8", "--lambda-a", "0.5", "--scheduler", str(tmp_path / "sched.json"),
                 "--out", str(tmp_path / "never"), "--no-progress"]) == 2
    assert "sched.json does not exist" in capsys.readouterr().err
    (tmp_path / "bad.json").write_text("{}")
    assert main(["sweep", "--task", "critical", "--rho", "0.8", "--lambda-a", "0.5", "--scheduler", str(tmp_path / "bad.json"),
                 "--timeout", "2", "--out", str(tmp_path / "never")]) == 2
    err = capsys.readouterr().err.strip()
    assert "is not reachable" in err and len(err.splitlines()) == 1, err
    assert not (tmp_path / "never").exists()


def test_a_killed_process_not_yet_reaped_holds_no_task_lock():
    """``_alive``: a process runs; once killed it is a zombie until its parent reaps it (a worker killed with its sweep
    waits for the init process), and a zombie's lock is taken over by a resume."""
    from axonbeading.workflows.sweep import _alive

    p = subprocess.Popen(["sleep", "30"])
    try:
        assert _alive(p.pid) and _alive(os.getpid())
        p.kill()
        _wait(lambda: not _alive(p.pid), 10, "the killed process's zombie")
        assert Path(f"/proc/{p.pid}").exists()  # a zombie: not reaped until p.wait() below, yet not alive
    finally:
        p.kill()
        p.wait()
    assert not _alive(p.pid)
