"""Critical wave number and stiffness ratio of the paper's axon (rho = 0.8, lambda_a = 0.5)."""

from axonbeading import critical_point

cp = critical_point(rho=0.8, lambda_a=0.5)
print(f"k_cr = {cp.k_cr:.10f}, mu_cr = {cp.mu_cr:.10f}, wavelength = {cp.wavelength:.6f} Ro")
assert abs(cp.mu_cr - 361.4875317) < 1e-6 and abs(cp.k_cr - 0.6915436) < 1e-6
