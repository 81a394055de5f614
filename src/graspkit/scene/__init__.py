r"""A hand and an object in one MuJoCo model: contacts from geometry, and closing the hand.

``Scene(h, obj)`` compiles, through :class:`mujoco.MjSpec` (no XML strings), the hand's own
file (``h.source``) with the object added on a free body (docs/conventions.md §12). The object
frame is the reference frame of every result: for a palm pose ``g_op`` (the palm in the object
frame) the object sits at ``g_wo = g_wp · g_op⁻¹`` in the file's world, where ``g_wp = h.base``
is the palm at the hand's base-joint values, and the hand's joints take ``θ``.

* Only the hand's collision geoms take part (a geom with ``contype = conaffinity = 0`` is
  visual); they collide with the object and not with each other.
* Primitives become MuJoCo primitives; a mesh that is not convex is split into convex pieces
  by CoACD, cached on disk (:mod:`graspkit.scene.decomposition`).
* Contacts are the object's points and inward normals, merged per link
  (:mod:`graspkit.scene.collision`).
* ``close`` is GraspIt!'s auto-grasp (:mod:`graspkit.scene.closing`); :func:`evaluate` gives
  the statics of the grasp it makes (:mod:`graspkit.scene.evaluation`).

The model itself (its spec, its ``qpos`` layout) is built by one private module that the
simulator (:mod:`graspkit.sim`) builds on too.
"""

from graspkit.scene._model import CONTACT_MARGIN, OBJECT_BODY, add_object, build_spec, compile_spec
from graspkit.scene._scene import Scene
from graspkit.scene.closing import CLOSE_STEP, CLOSE_STEPS, HALVINGS, CloseResult
from graspkit.scene.collision import MERGE_DISTANCE, TOUCH_DISTANCE, Contact
from graspkit.scene.decomposition import COACD_THRESHOLD, cache_directory, convex_pieces
from graspkit.scene.evaluation import Evaluation, evaluate, torque_limits

__all__ = [
    "CLOSE_STEP",
    "CLOSE_STEPS",
    "COACD_THRESHOLD",
    "CONTACT_MARGIN",
    "HALVINGS",
    "MERGE_DISTANCE",
    "OBJECT_BODY",
    "TOUCH_DISTANCE",
    "CloseResult",
    "Contact",
    "Evaluation",
    "Scene",
    "add_object",
    "build_spec",
    "cache_directory",
    "compile_spec",
    "convex_pieces",
    "evaluate",
    "torque_limits",
]
