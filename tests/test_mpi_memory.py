"""Under MPI the PETSc vectors a run drops are freed (issue 20's note: petsc4py defers destroying objects shared by
several processes until ``garbage_cleanup`` on their communicator; without it a long run kept one reduced vector per
residual evaluation, 2 GB a process at 282k dofs)."""

import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("dolfinx_solver")

SCRIPT = r'''
import ctypes, gc, json
import dolfinx_solver  # noqa: F401
from axonbeading import Axon
from axonbeading.continuation import NewtonSettings
from axonbeading.continuation.newton import Correctors
from axonbeading.fem.forms import Discretisation
from axonbeading.fem.geometry import Domain
from axonbeading.fem.problem import AxonProblem
from axonbeading.linear import critical_point


class MallInfo(ctypes.Structure):
    _fields_ = [(n, ctypes.c_size_t) for n in ("arena", "ordblks", "smblks", "hblks", "hblkhd", "usmblks", "fsmblks",
                                               "uordblks", "fordblks", "keepcost")]


libc = ctypes.CDLL("libc.so.6")
libc.mallinfo2.restype = MallInfo


def in_use():  # bytes the allocator has handed out and not got back
    gc.collect()
    m = libc.mallinfo2()
    return m.uordblks + m.hblkhd


axon = Axon(0.8, 0.5)
p = AxonProblem(axon, Domain.cell(critical_point(axon).mode), Discretisation(h=0.3, imperfection=0.0))
Correctors(p, p.parameter, NewtonSettings()).natural(300.0)
p.factorize(300.0)
before = in_use()
for i in range(300):  # as a continuation does: residuals, derivatives, solves, a factorisation now and then
    p.solve(p.residual(300.0))
    p.parameter_derivative(300.0)
    if i % 10 == 9:
        p.factorize(300.0)
vector = p.red.vector().getLocalSize() * 8
rows = p.comm.gather({"growth": in_use() - before, "vector": vector}, root=0)  # one writer: lines would interleave
if p.comm.rank == 0:
    print(json.dumps(rows), flush=True)
'''


def test_dropped_vectors_are_freed_under_mpi(tmp_path):
    script = tmp_path / "leak.py"
    script.write_text(SCRIPT)
    mpirun = str(Path(sys.executable).with_name("mpirun"))
    p = subprocess.run([mpirun, "-n", "2", sys.executable, str(script)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    import json

    rows = json.loads(p.stdout.strip().splitlines()[-1])
    assert len(rows) == 2
    for d in rows:  # one a process
        # 600 dropped reduced vectors would be 600 x vector bytes; freed, the growth is a few of them at most
        assert d["growth"] < 20 * d["vector"], d
