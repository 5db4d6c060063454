"""The threshold by two independent methods: Riccati impedance (production) and Chebyshev collocation.

The collocation discretises the incremental equations in primitive variables (U, W, P) in both
layers and shares nothing with the Stroh matrix, the Riccati equation or the Bessel solutions;
here for an anisotropic active strain (hoop contraction stronger than axial), at parameters
that appear nowhere in the paper.
"""

from axonbeading import Axon, Mode, marginal_mu
from axonbeading.linear import collocation

axon, mode = Axon(rho=0.72, lambda_theta=0.38, lambda_z=0.55), Mode(k=0.55)
riccati = marginal_mu(axon, mode)
cheb = collocation.marginal_mu(axon, mode)
print(f"mu(k = {mode.k}) = {riccati:.12g} (Riccati), {cheb:.12g} (collocation), relative difference {abs(cheb / riccati - 1):.1e}")
assert abs(cheb / riccati - 1) < 1e-8
