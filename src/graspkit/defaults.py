"""User-facing defaults shared by the library and the ``graspkit`` command.

The command line shows these in ``--help`` and passes them on, so a command and the function it
calls never disagree. This module imports only :mod:`graspkit.tolerances` (itself import-free),
so the parser can read it cheaply.
"""

from graspkit import tolerances

MU = 0.5
"""Friction coefficient where a command or an object spec lets ``mu`` be left out."""

GAMMA = 0.005
"""Torsional friction coefficient (m) where a command or an object spec lets ``gamma`` be left
out (a contact disk of radius 1.5 cm at μ = 0.5: γ = 2μa/3)."""

CONTACT_MODEL = "hard"
"""Contact model name where a command or an object spec lets it be left out."""

EDGES = 8
"""Edges of a linearised friction cone."""

EPSILON_TOL = tolerances.EPSILON_TOL
"""Relative width ``(upper − lower) / max(1, ε)`` at which an exact-cone ε bracket stops (the
tolerance itself lives in :mod:`graspkit.tolerances`)."""

FINGERS = 3
"""Contacts per grasp in sampling and search."""

SEARCH_BUDGET = 2000
"""Metric evaluations of a grasp search (:func:`graspkit.synthesis.search`)."""

MAX_PENETRATION = 1e-3
"""Deepest penetration (m) of a hand into the object that closing may reach and a hand search
may keep (:meth:`graspkit.scene.Scene.close`, :func:`graspkit.synthesis.hand_search`,
``graspkit grasp --max-penetration``)."""

OBJECT_MASS = 0.1
"""Mass (kg) of the object a hand grasp's hold resists gravity for, where none is given
(:func:`graspkit.scene.evaluate`, :func:`graspkit.synthesis.hand_search`, ``graspkit grasp
--mass``)."""

PALM_STANDOFF = 0.03
"""Gap (m) between the default palm pose and the object's lowest point
(:func:`graspkit.synthesis.palm_search.default_palm_pose`, ``graspkit grasp``)."""

SEED = 0
"""Seed of every random choice (sampling, search); the same seed gives the same result."""

DATASET_PER_OBJECT = 10_000
"""Grasps per object of a dataset (:func:`graspkit.dataset.generate`, ``graspkit dataset``)."""

DATASET_CHUNK = 1000
"""Grasps per partition of a dataset: the unit of work, of storage and of resuming."""

LEARN_EPOCHS = 100
"""Passes over the training grasps of :func:`graspkit.learn.train` (``graspkit learn train``)."""

LEARN_WIDTH = 12
"""Hidden width of the learned model's contact and head layers (small: prediction must be fast)."""

LEARN_PAIR = 8
"""Width of the learned model's pair layer (:mod:`graspkit.learn.network`)."""

LEARN_HOLDOUT = 0.2
"""Share of a dataset's objects held out from training when none are named (at least one)."""
