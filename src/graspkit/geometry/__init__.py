"""Geometry: poses, surfaces and objects.

SE(3) helpers (:mod:`.spatial`), parametric surfaces and their (M, K, T) (:mod:`.surfaces`),
and graspable objects, analytic or meshes (:mod:`.objects`).

Nothing here knows about contacts or forces; every other layer builds on it.
"""
