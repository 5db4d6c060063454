"""Physical units: bead spacing and critical axoplasm modulus of a 0.4 um axon with an 80 nm cortex.

The model is scale free: rho = 1 - t/Ro, the critical point (k_cr, mu_cr) of the dimensionless
problem, then spacing 2 pi Ro/k_cr and critical axoplasm modulus mu_o/mu_cr (pint for the units).
"""

from axonbeading.units import predict

r = predict(radius="0.4 um", cortex_thickness="80 nm", lambda_a=0.5, mu_cortex="5 kPa", mu_axoplasm="10 Pa")
print(f"rho = {r.rho:g}: beads {r.bead_spacing_um:.4f} um apart once the axoplasm is softer than "
      f"{r.critical_axoplasm_modulus_Pa:.4f} Pa; with 10 Pa the axon is {'stable' if r.stable else 'beaded'}")
assert abs(r.bead_spacing_um - 3.6343) < 1e-4 and abs(r.critical_axoplasm_modulus_Pa - 13.8317) < 1e-4 and not r.stable
