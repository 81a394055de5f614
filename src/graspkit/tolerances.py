"""Every numerical tolerance graspkit uses, named and documented once.

All tolerances are for float64 arithmetic. Quantities they compare are made dimensionless first:
contact forces are normalised (Σ normal forces = 1 in the closure programs), directions are unit
vectors, and residuals are divided by the scale of the matrix they come from. A name ending in
``_RTOL`` is relative (multiplied by a scale stated in its description), ``_ATOL`` absolute.

Iteration limits and step rules of the solvers are algorithm parameters, not tolerances, and live
beside their algorithm.
"""

# --- input validation -----------------------------------------------------------------------

ORTHONORMAL_ATOL = 1e-6
"""Largest entry of ``|RᵀR − I|`` accepted for a rotation (rotations typed by hand or read from
files carry about six digits)."""

TRANSFORM_ROW_ATOL = 1e-9
"""Largest deviation of a 4×4 pose's last row from ``(0, 0, 0, 1)``."""

ZERO_VECTOR_RTOL = 1e-12
"""A vector shorter than this fraction of the largest entry of its array (at least 1) is zero
and has no direction."""

UNIT_TWIST_ATOL = 1e-9
"""Largest ``|‖ω‖ − 1|`` (revolute) or ``|‖v‖ − 1|`` (prismatic) of a finger joint's twist."""

ZERO_AXIS_ATOL = 1e-12
"""A twist whose ``‖ω‖`` is at most this is a prismatic joint (a pure translation)."""

ZERO_QUATERNION_ATOL = 1e-9
"""A quaternion shorter than this has no direction and cannot be normalised to a rotation
(:func:`graspkit.geometry.spatial.unit_quaternion`)."""

SURFACE_CONTACT_ATOL = 1e-3
"""Farthest (m) a point contact given to the simulator may lie from its object's surface: the
replay starts a fingertip there, so a contact 30 mm off once simulated another grasp."""

UNIT_QUATERNION_ATOL = 1e-3
"""Largest ``|‖q‖ − 1|`` of a quaternion typed as a unit one (``--palm-pose``): rounded entries
such as 0.7071 pass and are normalised; a length of 2 is a mistake, not a rotation to guess."""

# --- linear algebra ---------------------------------------------------------------------------

RANK_RTOL = 1e-9
"""A singular value counts towards the rank when it exceeds ``RANK_RTOL · σ_max``; below, it is
reported as exactly 0 (:func:`graspkit._linalg.singular_values`)."""

CLEAR_RANK_PIVOT_RTOL = 1e-12
"""Squared Cholesky pivots of ``A Aᵀ`` above this fraction of their diagonal entry show full row
rank by a wide margin (roughly σ_min/σ_max > 1e-6); below, an SVD has to decide."""

CLEAR_RANK_RTOL = 1e-6
"""A matrix has full row rank *clearly* when a guaranteed lower bound on its ``σ_min / σ_max``
exceeds this (:func:`graspkit._linalg.clearly_full_row_rank`): a thousand times
``RANK_RTOL``, so that the SVD's rank is full too; below, an SVD has to decide."""

LEAST_SQUARES_RTOL = 1e-9
"""A least-squares solution solves its system when the residual is at most this fraction of the
right-hand side's norm (at least 1 where stated)."""

# --- solvers ----------------------------------------------------------------------------------

SOLVER_TOL = 1e-10
"""Feasibility and duality-gap tolerance handed to the conic solver (Clarabel). Its
infeasibility-detection tolerances stay at Clarabel's defaults (1e-8): tighter ones make it stall
on infeasible closure programs instead of returning a certificate."""

IPM_CONVERGENCE_TOL = 1e-9
"""Relative primal and dual residuals and duality gap at which the batched interior-point method
counts a problem as solved."""

IPM_START_SHIFT = 1e-8
"""Least amount by which Mehrotra's starting point is pushed into the positive orthant."""

CHOLESKY_PIVOT_ATOL = 1e-30
"""Pivots of the interior-point normal equations at or below this are a breakdown of the
factorisation (the problem leaves the batch, unsolved)."""

SIMPLEX_PIVOT_RTOL = 1e-10
"""Ray rates and pivot entries of the batched simplex below this (relative to the data) count as
zero."""

SIMPLEX_FEASIBILITY_RTOL = 1e-9
"""Relative slack allowed in the final optimality check of a simplex basis."""

# --- statics: decisions and certificates ------------------------------------------------------

MARGIN_TOL = 1e-7
"""Force closure needs a margin ``d* > MARGIN_TOL`` (normal forces summing to 1). Margins with
``|d*| ≤ MARGIN_TOL`` are too close to zero to trust the sign: such a grasp is reported as not
force closure only when the separating wrench the solver returns passes the independent check,
and as inconclusive otherwise."""

VERIFY_TOL = 1e-7
"""Slack allowed when re-checking a certificate: relative residual of ``G x = w``, the amount by
which a force may leave its cone, and by which a dual vector may leave the dual cone."""

UNIT_DIRECTION_ATOL = 1e-6
"""Largest ``|‖v‖ − 1|`` of a separating wrench accepted as a unit vector by the re-check."""

OBJECTIVE_RTOL = 1e-6
"""Relative slack between a force result's reported objective value and the value recomputed
from its forces."""

MEMORY_SHARE = 0.5
"""Largest share of the machine's physical memory one request's arrays may take
(:func:`graspkit.validation.check_memory`): beyond it the request is refused up front, with the
estimate, instead of failing (or swapping) after minutes."""

COORDINATE_LIMIT = 1e150
"""Largest ``|coordinate|`` of a grasp's positions and torque centre (any unit): squared
distances (torque scales, the Gram matrices of G) then stay finite in float64; positions scaled
by 1e200 once gave "not force closure, rank 3" with overflow warnings."""

LOAD_LIMIT = 1e150
"""Largest entry of a load (a wrench with torques divided by the grasp's size, or a normal-force
bound) the force programs accept. The programs themselves scale with the load, but checking
their answers squares forces, and squares beyond about 1e308 overflow float64."""

INRADIUS_RTOL = 1e-12
"""Relative amount by which the inradius of a polytope computed by qhull is shrunk before it
scales a pyramid to circumscribe a cone (the exact-cone closure filter), so that rounding in
the facet offsets cannot overstate it."""

FRICTION_TOL = 1e-9
"""Default relative width of the final bracket of :func:`~graspkit.statics.friction.min_friction`:
the least friction coefficient is bracketed by a proven non-closure ``lower`` and a proven closure
``upper`` with ``upper − lower ≤ FRICTION_TOL · max(1, upper)``."""

CERTIFICATE_COST = 1e8
"""Cost ``K`` of the homogenising variable in the batched certificate LP of the contact forces:
its dual leaves the dual cones by at most ``1/‖y‖ ≈ vᵀw / K`` (see
:func:`graspkit.statics._forces_batched.linear_batched`)."""

# --- quality ----------------------------------------------------------------------------------

EPSILON_TOL = 1e-6
"""Relative width ``(upper − lower) / max(1, ε)`` at which an exact-cone ε bracket stops (the
default of ``quality.epsilon(..., tol=)``; :mod:`graspkit.defaults` re-exports it)."""

EPA_VISIBILITY_RTOL = 1e-12
"""A point sees a facet of the expanding polytope when it lies more than this times the
polytope's size beyond the facet's plane (docs/conventions.md §8); closer, it counts as on it."""

EPA_POLYTOPE_RTOL = 1e-12
"""A linearised (polytope) wrench space's ε iteration stops when the support along the closest
facet's normal exceeds its distance by at most this, relative: the facet is a facet of the
wrench space to round-off."""

FACET_REACH_ATOL = 1e-12
"""A task direction whose component along a facet normal of the wrench space is at most this
never reaches that facet (task ε)."""

TORQUE_SCALE_RATIO_LIMIT = 1e6
"""A torque scale λ more than this factor larger or smaller than the grasp's own size (largest
centre-to-contact distance) is refused: dividing torques by it would make the torque and force
parts of the scaled wrenches differ by more than this factor. Together with ``RANK_RTOL = 1e-9``
that leaves three decimal digits for the grasp's own conditioning before real singular values
are mistaken for rounding noise."""

# --- kinematics -------------------------------------------------------------------------------

IK_TOL = 1e-10
"""Residual (m, or sin of the normal error) at which inverse kinematics stops."""

REACH_TOL = 1e-8
"""Residual above which an inverse-kinematics target is reported unreachable."""

IK_DAMPING = 1e-6
"""Initial Levenberg–Marquardt damping of inverse kinematics (per unit of ``JᵀJ``)."""

IK_DAMPING_MIN = 1e-12
"""Least damping inverse kinematics lowers to after successful steps."""

CHART_SINGULAR_RTOL = 1e-6
"""Charts count as singular where the area element ``‖c_u × c_v‖`` falls below this fraction
of ``L²``, L the surface's ``length_scale`` (for a sphere: within about 1e-6 rad of a pole)."""

RIGID_TOL = 1e-12
"""Largest ``|v_z|`` accepted in rolling: rigid bodies in contact neither separate nor
interpenetrate."""

SINGULAR_CURVATURE_RTOL = 1e-12
"""Relative curvatures ``K_f + K̃_o`` with ``|det| ≤`` this times ``L⁻²`` are singular."""

INTEGRATION_RTOL = 1e-10
"""Default relative tolerance of the rolling integrator (SciPy's ``solve_ivp``)."""

INTEGRATION_ATOL = 1e-12
"""Default absolute tolerance of the rolling integrator."""

# --- reports ----------------------------------------------------------------------------------

DISPLAY_NOISE_RTOL = 1e-8
"""Entries of a reported vector below this fraction of its largest entry (at least 1) are
solver noise and shown as 0."""

# --- geometry ---------------------------------------------------------------------------------

MIN_MESH_EXTENT = 1e-6
"""Least bounding-box diagonal (m) of a mesh graspkit accepts: below a micrometre the file is
not an object in metres (and trimesh merges vertices closer than 1e-8 m, so a 5 nm box once
became one vertex)."""

FLAT_MESH_RTOL = 1e-9
"""A mesh whose vertices have ``σ₃ / σ₁ ≤`` this (singular values of the centred vertices) lies in
a plane (or on a line): it bounds no solid, and has no hull to sample or grasp."""

BASE_JOINT_ATOL = 1e-6
"""Largest difference (rad or m) between a benchmark file's base-joint value and the value the
hand holds that joint at: the palm pose of a file is read with the hand's held base."""

FILE_QPOS_ATOL = 1e-9
"""Largest difference between a benchmark file's qpos and the one its poses and postures give
for which the file's own array is kept (rounding of pose → quaternion conversions)."""

BENCH_ARM_FLOOR = 1e-6
"""DexGraspBench's ``+ 1e-6`` on the mean contact radius its dfc and tdg divide the arms by
(``fc_metric/base.py``), kept so the values are the benchmark's."""

BENCH_NORM_FLOOR = 1e-12
"""DexGraspBench's floor on a norm it divides by (``rot_util.np_normalize_vector``)."""

BENCH_FRAME_SWITCH = 0.99
"""``|n·ŷ|`` above which DexGraspBench builds a contact frame from ``ẑ`` instead of ``ŷ``
(``rot_util.np_normal_to_rot``): its tangents, and so its qp pyramids, follow this choice."""

SIGNED_VOLUME_RTOL = 1e-9
"""A closed body of a mesh whose signed volume ``|V|`` is at most this fraction of ``L³``, L the
diagonal of its bounding box, encloses no measurable volume (a flat, double-sided sheet): the
sign of V is rounding noise, so its orientation is not judged (float64 rounding makes
``|V| / L³`` of order 1e-13 per thousand faces; a solid ball has ``V / L³ ≈ 0.1``)."""

# --- hand search ------------------------------------------------------------------------------

PARALLEL_SINE_ATOL = 1e-12
"""The hand search's approach axis and an inward surface normal (unit vectors) are parallel or
opposite when the sine of their angle is below this: the turn between them has no axis of its
own, and a half turn about a perpendicular (or none) is taken instead."""

FINGER_DIRECTION_ATOL = 1e-9
"""The fingers of a hand have no direction across its palm when the fingertips' centroid lies
within this distance (m) of the approach axis; the hand search then rolls the palm at random
instead of laying the fingers across the object."""


# --- learn --------------------------------------------------------------------------------------

LEARN_DISTANCE_FLOOR = 1e-6
"""The learned network clamps contact distances (in its scaled units) at this before dividing by
them: nearly coincident contacts get a bounded, meaningless direction."""

# --- scenes and simulation --------------------------------------------------------------------

CLOSING_PROGRESS_ATOL = 1e-6
"""A closing finger makes no progress when a step moves none of its joints by this much (rad,
or m for a slide joint), or brings its fingertip no closer than this (m) to the object's centre
(:meth:`graspkit.scene.Scene.close`)."""

TORQUE_LIMIT_ATOL = 1e-12
"""A hold's joint torque within this (N·m, or N for a slide joint) beyond a torque limit the
hand's file sets still counts as within it (:func:`graspkit.scene.evaluate`): rounding of the
contact-force solution, not a real excess."""

CONTROL_PROBE_STEP = 1e-6
"""Change of one servo's command by which the simulator's squeeze measures the generalised force
that servo makes (:meth:`graspkit.sim.worlds.HandWorld.squeeze`): a servo's force is linear in
its command, so the difference quotient is exact up to rounding."""

OPENING_SPEED_ATOL = 1e-9
"""A link moves away from the object in the pre-grasp's linear opening step when its normal
speed is below −this (m per unit step; :mod:`graspkit.sim.replay`): slower is rounding."""

SLERP_ANGLE_ATOL = 1e-12
"""Below this angle (rad) between two quaternions, an interpolation between them is the end one
(the slerp's ``sin θ`` division would lose every digit)."""

SQUEEZE_FORCE_ATOL = 1e-9
"""An internal force (normal sum 1) whose largest normal push is at most this pushes nowhere: the
simulator's squeeze then presses every contact equally (:mod:`graspkit.sim.replay`)."""

LOOP_CLOSURE_ATOL = 1e-12
"""A closed linkage's loop is closed when its two connected points are this close (m)
(:class:`graspkit.kinematics.hand.joints.LoopClosure`)."""

LOOP_QPOS0_ATOL = 1e-6
"""A connect equality must be closed at the file's ``qpos0`` to this distance (m): the loop is
solved from there."""

LOOP_RANK_ATOL = 1e-9
"""Singular values of a loop's constraint Jacobian below this count as zero (its rank, and the
rank of the dependent joints' columns)."""

ACTUATOR_LENGTH_STEP = 1e-5
"""Joint step (rad, or m) of the central differences of actuator lengths in
:func:`graspkit.sim.pressing_posture`."""

REFINE_CONVERGED_ATOL = 2e-4
"""A grasp refinement stops when every pad gap and penetration residual is below this (m)."""

LM_DAMPING_MIN = 1e-7
"""The least Levenberg–Marquardt damping of the grasp refinement."""
