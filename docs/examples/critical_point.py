"""Critical wave number and stiffness ratio of the paper's axon (rho = 0.8, lambda_a = 0.5).

The marginal curve mu(k) of the straight axon (smallest neutral mu at wave number k, from the
interface condition det(rho Sigma - Z Omega) = 0 with the Riccati impedance of the cortex) has
its minimum at (k_cr, mu_cr): beads of wavelength 2 pi/k_cr form once mu = mu_o/mu_i > mu_cr.
"""

from axonbeading import Axon, critical_point

cp = critical_point(Axon(rho=0.8, lambda_a=0.5))
print(f"k_cr = {cp.k_cr:.10f}, mu_cr = {cp.mu_cr:.10f}, wavelength = {cp.wavelength:.6f} Ro")
assert abs(cp.mu_cr - 361.4875317) < 1e-6 and abs(cp.k_cr - 0.6915436) < 1e-6
