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
"""Feasibility and duality-gap tolerance handed to the conic solver (Clarabel). Its
infeasibility-detection tolerances stay at Clarabel's defaults (1e-8): tighter ones make it stall
on infeasible closure programs instead of returning a certificate."""

MARGIN_TOL = 1e-7
"""Force closure needs a margin ``d* > MARGIN_TOL`` (normal forces summing to 1). Margins with
``|d*| ≤ MARGIN_TOL`` are too close to zero to trust the sign: such a grasp is reported as not
force closure only when the separating wrench the solver returns passes the independent check,
and as inconclusive otherwise."""

VERIFY_TOL = 1e-7
"""Slack allowed when re-checking a certificate: relative residual of ``G x = w``, the amount by
which a force may leave its cone, and by which a dual vector may leave the dual cone."""
