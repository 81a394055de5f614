"""Grasp statics: cones, the grasp map, closure, forces and quality.

Contact models and friction cones (:mod:`.contact`), the grasp and its map G
(:mod:`.grasp`), force closure (:mod:`.closure`), contact and internal forces (:mod:`.forces`),
grasp wrench spaces (:mod:`.wrench_space`), quality indices (:mod:`.quality`) and the least
friction that closes a grasp (:mod:`.friction`).

The private :mod:`._formulation` turns a grasp into solver variables, :mod:`._certificates`
re-checks every certificate from the grasp alone, :mod:`._torque_scale` is the one torque-scaling
helper, :mod:`._singular_indices` holds the σ indices, :mod:`._results` packs batched fields.
:mod:`.forces` and :mod:`.quality` are fronts over private backends (``_forces_*``,
``_quality_*``) that fill one batch-answer accumulator, :mod:`._batch`.
"""
