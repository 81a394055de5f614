"""Numerical solvers, private to graspkit.

``conic`` is the adapter to Clarabel (one LP, SOCP or QP at a time); ``simplex`` and
``interior_point`` solve batches of small standard-form LPs; ``dispatch`` chooses between them.
Nothing here knows about grasps; backend failures are re-raised as
:class:`graspkit.errors.SolverError`.
"""
