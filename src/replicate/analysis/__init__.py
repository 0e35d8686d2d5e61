"""What is computed on the model: classification, Lyapunov exponents, sweeps, orbits."""
