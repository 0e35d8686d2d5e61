# Largest Lyapunov exponents of the reference systems used to validate the project's generic
# Lyapunov code (tests/reference/test_lyapunov_reference.py). Not from the helical-gear paper; kept here so
# that no published number is retyped in code or tests. Parameters are exact fractions as strings.
source: >-
  J. C. Sprott, Chaos and Time-Series Analysis, Oxford University Press, 2003, Appendix A
  (Lorenz, Rossler, Ueda); the Ueda range as quoted in the project's issue 3
systems:
  lorenz:
    equations: "x' = sigma (y - x), y' = x (rho - z) - y, z' = x y - beta z"
    parameters: {sigma: "10", rho: "28", beta: "8/3"}
    largest: 0.9056
  rossler:
    equations: "x' = -y - z, y' = x + a y, z' = b + z (x - c)"
    parameters: {a: "1/5", b: "1/5", c: "57/10"}
    largest: 0.0714
  ueda:
    equations: "x'' + k x' + x^3 = B cos t"
    parameters: {damping: "1/20", forcing: "15/2"}
    # published figures for the largest exponent range over this interval
    largest_range: [0.0999, 0.1034]
    # a long run reported in issue 3 gives this range (not used by the tests, which compare with the
    # published range above)
    long_run_range: [0.103, 0.105]
