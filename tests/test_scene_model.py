"""The scene package's shared model code: one qpos layout, one object-kind dispatch, CoACD."""

from __future__ import annotations

import itertools
import os
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest
import trimesh

from graspkit import hand, objects, scene, sim
from graspkit.errors import InputError, MissingExtraError
from graspkit.scene import _model
from graspkit.sim import hand_world, worlds

try:
    import gymnasium_robotics

    GYM = Path(os.path.dirname(gymnasium_robotics.__file__)) / "envs" / "assets"
except ImportError:  # pragma: no cover - in the test extra
    GYM = None


needs_gym = pytest.mark.skipif(GYM is None, reason="gymnasium-robotics (test extra)")


def load(name: str) -> hand.Hand:
    """The shipped three-finger hand, or the Shadow hand (a wrist: base joints; couplings)."""
    if name == "three_finger":
        return hand.models.load("three_finger")
    return hand.load(GYM / "hand" / "reach.xml")


@pytest.mark.parametrize("name", ["three_finger", pytest.param("shadow", marks=needs_gym)])
def test_the_scene_and_the_simulator_write_the_same_qpos(name) -> None:
    h = load(name)
    ball = objects.Sphere(0.03)
    in_scene = scene.Scene(h, ball)
    world = hand_world.HandWorld(h, ball, sim.DexGraspBench())
    rng = np.random.default_rng(3)
    low, high = h.joint_limits[:, 0], h.joint_limits[:, 1]
    theta = low + rng.random(h.num_joints) * (high - low)
    palm_pose = np.eye(4)
    palm_pose[:3, 3] = [0.01, -0.02, -0.08]
    in_scene._place(theta, palm_pose)
    qpos = world.qpos(theta, in_scene.object_pose(palm_pose))
    model = in_scene.model
    for joint in range(model.njnt):  # joint by joint: the simulator adds the hand's free base
        name, size = model.joint(joint).name, {0: 7, 1: 4}.get(int(model.jnt_type[joint]), 1)
        ours, theirs = world.model.joint(name).qposadr[0], model.jnt_qposadr[joint]
        np.testing.assert_array_equal(
            qpos[ours : ours + size], in_scene.data.qpos[theirs : theirs + size]
        )
    base = world.model.joint(hand_world.HAND_BASE).qposadr[0]
    np.testing.assert_array_equal(qpos[base : base + 7], [0, 0, 0, 1, 0, 0, 0])
    assert world.model.nq == model.nq + 7
    # Where it matters: the object's free joint holds g_wo, each base joint its value.
    address = world.layout.object
    np.testing.assert_allclose(qpos[address : address + 3], in_scene.object_pose(palm_pose)[:3, 3])
    for name, value in h.base_joints.items():
        assert qpos[world.model.joint(name).qposadr[0]] == value


@needs_gym
def test_the_palms_ancestors_are_the_bodies_above_it() -> None:
    shadow = load("shadow")
    model = scene.Scene(shadow, objects.Sphere(0.03)).model
    palm = _model.palm_body(model, shadow)
    chain = _model.ancestors(model, palm)
    assert chain[0] == palm and 0 not in chain and len(chain) > 1  # the wrist is above it
    for below, above in itertools.pairwise(chain):
        assert model.body_parentid[below] == above
    assert model.body_parentid[chain[-1]] == 0
    moved = {int(model.jnt_bodyid[model.joint(n).id]) for n in shadow.base_joints}
    assert moved <= set(chain)  # the base joints move the palm's ancestors


def test_an_unknown_object_kind_is_refused_by_the_builder_and_the_simulator() -> None:
    class Blob:
        pass

    with pytest.raises(InputError, match="obj: a Sphere, Box, Cylinder or MeshObject, got Blob"):
        scene.add_object(mujoco.MjSpec(), Blob())
    with pytest.raises(InputError, match="obj: a Sphere, Box, Cylinder or MeshObject, got Blob"):
        worlds.object_inertia(Blob(), 0.1)


def test_a_broken_coacd_says_to_reinstall_graspkit_not_to_install_an_extra(
    tmp_path, monkeypatch
) -> None:
    # coacd is a dependency of graspkit, not an extra: "graspkit[]" is no install to ask for.
    monkeypatch.setenv("GRASPKIT_CACHE", str(tmp_path))
    monkeypatch.setitem(sys.modules, "coacd", None)  # `import coacd` now fails
    ring = objects.from_trimesh(trimesh.creation.annulus(r_min=0.015, r_max=0.03, height=0.02))
    with pytest.raises(ImportError, match="reinstall graspkit") as caught:
        scene.convex_pieces(ring)
    assert not isinstance(caught.value, MissingExtraError)
    assert "graspkit[" not in str(caught.value) and "coacd" in str(caught.value)
