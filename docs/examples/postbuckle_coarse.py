"""Post-buckling on a coarse mesh: the beads appear at the linear threshold and grow past it.

One periodic cell of wavelength 2 pi/k_cr, P2/P0 finite elements (h = 0.15), pseudo-arclength
continuation in log mu from 1 to 600; the onset is the located zero crossing of the smallest
eigenvalue of the perfect axon on the same mesh.
"""

import tempfile

from axonbeading import Axon
from axonbeading.fem.forms import Discretisation
from axonbeading.workflows.postbuckle import run_postbuckle

with tempfile.TemporaryDirectory() as out:
    s = run_postbuckle(Axon(rho=0.8, lambda_a=0.5), out, disc=Discretisation(h=0.15), mu_max=600.0)
print(f"onset mu = {s['onset_mu']:.4f} (FEM, h = 0.15) vs {s['linear_mu']:.4f} (linear), "
      f"relative difference {s['relative_difference']:+.1e}; Delta r/Ro(600) = {s['delta_r_final']:.4f}")
assert abs(s["relative_difference"]) < 5e-3 and 0.3 < s["delta_r_final"] < 0.4
