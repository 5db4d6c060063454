"""The threshold by two independent methods: Riccati impedance (production) and Chebyshev collocation."""

from axonbeading import collocation, marginal_mu

k, rho, lambda_a = 0.55, 0.72, 0.41  # parameters that appear nowhere in the paper
riccati = float(marginal_mu([k], rho, lambda_a)[0])
cheb = collocation.marginal_mu(k, 0, rho, lambda_a, 1.0)
print(f"mu(k = {k}) = {riccati:.12g} (Riccati), {cheb:.12g} (collocation), relative difference {abs(cheb / riccati - 1):.1e}")
assert abs(cheb / riccati - 1) < 1e-8
