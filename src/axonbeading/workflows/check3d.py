"""The 3-D check of the azimuthal analysis (issue 24): one periodic cell's smallest Hessian eigenvalues at
``theta = 0`` in 3-D (``fem.solid3d``) against the union of the axisymmetric problems (``fem.bloch``).

The state at ``mu`` is continued on the axisymmetric cell (``bloch.cell_state``: the straight axon below the
onset, beaded above), revolved onto the 3-D mesh and re-equilibrated there.  The axisymmetric spectra are those
of ``m = 0`` (``u_R``, ``u_Z``), of the torsion (``u_Theta`` at ``m = 0``) and of ``m = 1, 2, 3``; each ``m >= 1``
eigenvalue is twice an eigenvalue of the 3-D cell (``cos m Theta`` and ``sin m Theta``).  The 3-D eigenvalues are
labelled by the azimuthal number their eigenvectors carry most (``Cell3D.azimuthal_content``) and paired by rank
within each family; ``agreement`` is the largest relative difference of a pair.

Run folder: ``check3d.json`` (the command's JSON), ``check3d.csv`` (one row per 3-D eigenvalue: its azimuthal
number and content, its partner, the relative difference), ``branch/`` (the axisymmetric continuation).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ..fem.bloch import BlochProblem
from ..fem.forms import Discretisation
from ..fem.solid3d import Cell3D
from ..io import write_csv, write_json
from ..model import Axon, Mode
from .bloch import cell_state, default_k

__all__ = ["FAMILIES", "run_check3d", "pair_spectra"]

#: The axisymmetric families that make up the 3-D spectrum: ``(name, BlochProblem keywords, copies in 3-D)``.
FAMILIES = (("0", {"m": 0}, 1), ("torsion", {"m": 0, "torsion": True}, 1), ("1", {"m": 1}, 2), ("2", {"m": 2}, 2),
            ("3", {"m": 3}, 2))

CSV_COLUMNS = ("eigenvalue_3d", "m", "content", "eigenvalue_axisymmetric", "relative_difference")


def pair_spectra(eigenvalues_3d, labels, by_m: dict) -> list:
    """Pair the 3-D eigenvalues with the axisymmetric ones by rank within each family: the ``j``-th smallest 3-D
    eigenvalue of label ``m`` with the ``j``-th smallest of the family ``by_m[m]``, each ``m >= 1`` eigenvalue counted
    twice (the smallest 3-D eigenvalues hold the smallest of every family); ``[(eigenvalue_3d, label, partner or
    None)]`` in the order of ``eigenvalues_3d``."""
    copies = {name: n for name, _, n in FAMILIES}
    pool = {key: np.sort(np.repeat(np.asarray(vals, dtype=float), copies.get(key, 1))) for key, vals in by_m.items()}
    rank, pairs = {}, []
    for value, label in sorted(zip(eigenvalues_3d, labels), key=lambda p: p[0]):
        j = rank[label] = rank.get(label, -1) + 1
        family = pool.get(label, ())
        pairs.append((float(value), label, float(family[j]) if j < len(family) else None))
    order = np.argsort(np.argsort(np.asarray(eigenvalues_3d, dtype=float), kind="stable"), kind="stable")
    return [pairs[i] for i in order]


def run_check3d(axon: Axon, out, mu: float, k: float | None = None, h: float = 0.3,
                disc: Discretisation = Discretisation(), n: int = 12, progress=None, log=None) -> dict:
    """The ``check3d`` command: the state at ``mu`` on the cell of wave number ``k`` (default ``k_cr``), its ``n``
    smallest 3-D eigenvalues on a mesh of size ``h`` against the axisymmetric ones (mesh ``disc``).  Writes the run
    folder; returns the summary.  ``log``: a callable taking the 3-D Newton's lines."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    k = default_k(axon, k)
    start = time.perf_counter()
    problem = cell_state(axon, mu, out, k, disc, progress=progress)
    problem.mu.value = float(mu)
    by_m, negative, phase_2d = {}, {}, None
    for name, kwargs, _ in FAMILIES:
        spectrum = BlochProblem(problem, **kwargs).spectrum(0.0, n=n)
        by_m[name] = [float(v) for v in spectrum.eigenvalues]
        negative[name] = spectrum.negative_directions
        phase_2d = spectrum.phase_eigenvalue if name == "0" else phase_2d
    seconds_2d = time.perf_counter() - start
    cell = Cell3D(problem.axon.replace(mu=float(mu)), Mode(k),
                  Discretisation(h=h, imperfection=disc.imperfection, quadrature_degree=disc.quadrature_degree,
                                 augmentation=disc.augmentation))
    cell.revolve(problem)
    newton = cell.equilibrate(log=log)
    spectrum = cell.spectrum(n)
    values, labels, content = list(spectrum.eigenvalues), spectrum.labels(), list(spectrum.content)
    # on a nearly straight state (the imperfection's Delta r) the translation of the pattern is one of a degenerate pair
    # (cos kZ, sin kZ): if one route set it apart as the phase mode and the other did not, it is put back
    if phase_2d is not None and spectrum.phase_eigenvalue is None:
        by_m["0"] = sorted(by_m["0"] + [float(phase_2d)])
    elif phase_2d is None and spectrum.phase_eigenvalue is not None:
        values, labels, content = values + [spectrum.phase_eigenvalue], labels + ["0"], content + [{"0": 1.0}]
    pairs = pair_spectra(values, labels, by_m)
    rel = [abs(a - b) / abs(b) if b is not None else None for a, _, b in pairs]
    agreement = max((r for r in rel if r is not None), default=None)
    summary = {**problem.axon.parameters(), "mu": float(mu), "k": float(k), "delta_r": problem.delta_r(),
               "h": float(h), "h_axisymmetric": problem.disc.h, "dofs_3d": int(cell.n), "dofs_axisymmetric": problem.dofs,
               "eigenvalues_3d": [float(v) for v in values], "m_3d": labels,
               "content_3d": [c[label] for c, label in zip(content, labels)],
               "negative_directions_3d": spectrum.negative_directions, "phase_eigenvalue_3d": spectrum.phase_eigenvalue,
               "phase_eigenvalue_axisymmetric": phase_2d,
               "eigenvalues_by_m": by_m, "negative_directions_by_m": negative,
               "negative_directions_axisymmetric": int(sum(negative[name] * c for name, _, c in FAMILIES)),
               "pairs": [{"eigenvalue_3d": a, "m": m, "eigenvalue_axisymmetric": b, "relative_difference": r}
                         for (a, m, b), r in zip(pairs, rel)],
               "agreement": agreement, "all_paired": all(b is not None for _, _, b in pairs),
               "energy_3d_per_radian": cell.energy() / (2 * np.pi), "energy_axisymmetric": problem.energy(),
               "newton_3d": newton, "seconds_axisymmetric": seconds_2d, "seconds_3d": time.perf_counter() - start - seconds_2d}
    rows = [{"eigenvalue_3d": a, "m": m, "content": " ".join(f"{key}:{v:.3f}" for key, v in c.items() if v > 0.01),
             "eigenvalue_axisymmetric": b, "relative_difference": r}
            for (a, m, b), c, r in zip(pairs, content, rel)]
    write_csv(out / "check3d.csv", rows, CSV_COLUMNS)
    write_json(out / "check3d.json", summary)
    return summary
