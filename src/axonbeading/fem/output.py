"""Fields to files: the displacement and the pressure unknown of a state as XDMF (ParaView), written atomically."""

from __future__ import annotations

import os
from pathlib import Path

from dolfinx import fem

from ..io import atomic_write_text

__all__ = ["write_xdmf"]


def write_xdmf(w, path, time: float, comm) -> Path:
    """Displacement (interpolated to P1) and pressure ``q`` of the mixed function ``w`` at ``time`` (e.g. mu).

    The .h5 is moved into place first, then the .xdmf that refers to it by name.
    """
    from dolfinx.io import XDMFFile

    msh = w.function_space.mesh
    V1 = fem.functionspace(msh, ("Lagrange", 1, (2,)))
    u1 = fem.Function(V1, name="displacement (u_Z, u_R)")
    u1.interpolate(w.sub(0).collapse())
    q = w.sub(1).collapse()
    q.name = "pressure perturbation q"
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.tmp.xdmf")
    with XDMFFile(comm, str(tmp), "w") as f:
        f.write_mesh(msh)
        f.write_function(u1, time)
        f.write_function(q, time)
    if comm.rank == 0:
        text = tmp.read_text().replace(tmp.with_suffix(".h5").name, path.with_suffix(".h5").name)
        os.replace(tmp.with_suffix(".h5"), path.with_suffix(".h5"))
        atomic_write_text(path, text)
        tmp.unlink()
    return path
