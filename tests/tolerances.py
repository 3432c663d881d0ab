"""Tolerances shared by the tests, each with the floor it is set from.

``MASS_BALANCE``: |liquid in the sheet − absorbed volume| / absorbed volume. The balance
law is written for the liquid content and the absorbed volume is itself an unknown, so
the discrete scheme conserves liquid exactly: the fluxes telescope, and BDF (IDA) and
backward Euler both preserve a linear invariant, whatever Newton's remaining residual.
What is left is round-off accumulated over the steps, ≤ steps × nodes × ε_mach ≈ 1e-11
for ~1000 steps on 40 nodes (a random walk gives far less: measured ≤ 1e-14 with IDA
and ≤ 3.3e-13 with backward Euler on the tests' scenes). A leak of 1e-10 fails.
"""

MASS_BALANCE = 1e-11
