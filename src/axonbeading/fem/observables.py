"""What is measured on a finite-element state: the deformed outer surface and interface, the beading
amplitude ``Delta r``, the cortex thickness at bulge and neck, the elastic energy."""

from __future__ import annotations

import numpy as np
from dolfinx import fem
from mpi4py import MPI


__all__ = ["SurfaceCurves", "delta_r", "cortex_thickness", "assemble_energy"]


class SurfaceCurves:
    """The mesh vertices on reference curves ``R = R0`` (e.g. the outer surface and the interface).

    Located on construction, on the unperturbed mesh; their reference coordinates are read
    again after the imperfection has been applied (``record``); ``curve`` gathers the current ``(z, r)`` of a
    curve from every process, sorted by Z.
    """

    def __init__(self, disp, radii: dict, comm):
        W = disp.W
        self.comm = comm
        n_owned = W.dofmap.index_map.size_local * W.dofmap.index_map_bs
        verts = {(round(a, 9), round(b, 9)) for a, b in W.mesh.geometry.x[:, :2]}
        self._spaces = list(zip(disp.V, disp.dofs))
        self._select = {}
        for name, R0 in radii.items():
            picked = []
            for V, m in self._spaces:
                xv = V.tabulate_dof_coordinates()
                on = np.flatnonzero(np.isclose(xv[:, 1], R0, atol=1e-10))
                idx = [i for i in on if (round(xv[i, 0], 9), round(xv[i, 1], 9)) in verts and m[i] < n_owned]
                picked.append(np.array(sorted(idx, key=lambda i: xv[i, 0]), dtype=np.int64))
            self._select[name] = picked
        self.record()

    def record(self) -> None:
        """Read the reference coordinates of the curves (call after moving the mesh)."""
        self._curves = {}
        for name, (iz, ir) in self._select.items():
            (Vz, mz), (Vr, mr) = self._spaces
            xz, xr = Vz.tabulate_dof_coordinates()[iz, :2], Vr.tabulate_dof_coordinates()[ir, :2]
            assert np.allclose(xz, xr)
            self._curves[name] = (mz[iz], mr[ir], xz)

    def curve(self, values: np.ndarray, name: str = "outer") -> np.ndarray:
        """Current ``(z, r)`` of the vertices of a curve for the state ``values`` (gathered, sorted by Z)."""
        dz, dr, X = self._curves[name]
        local = np.column_stack([X[:, 0], X[:, 0] + values[dz], X[:, 1] + values[dr]])
        allp = np.concatenate(self.comm.allgather(local))
        allp = allp[np.argsort(allp[:, 0], kind="stable")]
        return allp[:, 1:]


def delta_r(outer: np.ndarray) -> float:
    """``max_Z r(1, Z) - min_Z r(1, Z)``: the beading amplitude, at the outer-surface vertices."""
    r = outer[:, 1]
    return float(r.max() - r.min())


def cortex_thickness(outer: np.ndarray, interface: np.ndarray) -> tuple:
    """Cortex thickness ``r_outer - r_interface`` at the bulge (max r) and at the neck (min r)."""
    t = outer[:, 1] - interface[:, 1]
    return float(t[np.argmax(outer[:, 1])]), float(t[np.argmin(outer[:, 1])])


def assemble_energy(form, comm) -> float:
    return comm.allreduce(fem.assemble_scalar(form), op=MPI.SUM)
