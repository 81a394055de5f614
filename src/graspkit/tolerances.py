"""Every numerical tolerance graspkit uses, named and documented in one place.

All tolerances are for float64 arithmetic. Quantities they compare are made dimensionless first:
contact forces are normalised (Σ normal forces = 1 in the closure programs), directions are unit
vectors, and residuals are divided by the scale of the matrix they come from.
"""

ORTHONORMAL_ATOL = 1e-6
"""Largest entry of ``|RᵀR − I|`` accepted for a contact frame (rotations typed by hand or read
from files carry about six digits)."""

RANK_RTOL = 1e-9
"""A singular value counts towards the rank when it exceeds ``RANK_RTOL · σ_max``."""

SOLVER_TOL = 1e-10
"""Feasibility and duality-gap tolerance handed to the conic solver (Clarabel)."""

MARGIN_TOL = 1e-7
"""Force-closure margins ``d*`` with ``|d*| ≤ MARGIN_TOL`` are too close to zero for a solver at
:data:`SOLVER_TOL` to decide: the result is inconclusive rather than a guess."""

VERIFY_TOL = 1e-7
"""Slack allowed when re-checking a certificate: relative residual of ``G x = w``, the amount by
which a force may leave its cone, and by which a dual vector may leave the dual cone."""
