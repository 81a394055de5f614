"""Shared fixtures and hypothesis strategies for random grasps."""

from __future__ import annotations

import dataclasses
import os

import numpy as np
import pytest
from benchmarks._common import random_sphere_grasps as random_sphere_grasps  # the one generator
from benchmarks._common import sphere_points as sphere_points
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

import graspkit as gk

settings.register_profile(
    "default",
    max_examples=40,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("thorough", parent=settings.get_profile("default"), max_examples=600)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """A uniformly random rotation matrix (QR of a Gaussian matrix, sign-fixed)."""
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] = -q[:, 0]
    return q


models_3d = st.sampled_from(
    [
        gk.HardFinger(0.5),
        gk.HardFinger(0.2),
        gk.HardFinger(1.0),
        gk.SoftFinger(0.5, 0.05),
        gk.EllipticSoftFinger(0.6, 0.08),
        gk.Frictionless(),
    ]
)


@st.composite
def sphere_grasps(draw: st.DrawFn, min_contacts: int = 2, max_contacts: int = 5) -> gk.Grasp:
    """A random grasp on the unit sphere with a random (mixed) model per contact."""
    seed = draw(st.integers(0, 2**32 - 1))
    count = draw(st.integers(min_contacts, max_contacts))
    models = [draw(models_3d) for _ in range(count)]
    rng = np.random.default_rng(seed)
    points = sphere_points(rng, (count,))
    normals = -points + 0.3 * rng.normal(size=points.shape)
    return gk.Grasp.from_normals(points, normals, models)


def equator(count: int, radius: float = 1.0) -> np.ndarray:
    """``count`` points evenly spaced on the equator of a sphere of ``radius``."""
    angles = 2 * np.pi * np.arange(count) / count
    return radius * np.stack([np.cos(angles), np.sin(angles), np.zeros(count)], -1)


def rigidly_moved(grasp: gk.Grasp, rng: np.random.Generator) -> tuple[gk.Grasp, np.ndarray]:
    """The grasp under a random rigid motion (positions, frames and centre together).

    Returns the moved grasp and the rotation, which also maps wrenches about the moved centre.
    """
    rotation, shift = random_rotation(rng), rng.normal(size=3)
    moved = gk.Grasp(
        grasp.positions @ rotation.T + shift,
        rotation @ grasp.rotations,
        grasp.models,
        center=shift,
    )
    return moved, rotation


def with_friction_scaled(grasp: gk.Grasp, factor: float) -> gk.Grasp:
    """The same grasp with every friction coefficient μ multiplied by ``factor``."""
    models = [
        dataclasses.replace(m, mu=m.mu * factor) if hasattr(m, "mu") else m for m in grasp.models
    ]
    return gk.Grasp(grasp.positions, grasp.rotations, models, grasp.center)


@pytest.fixture(scope="module")
def power_grasp() -> gk.HandGrasp:
    """The three-finger hand closed on a 3 cm ball from 6 cm below: hard fingers, μ = 0.5."""
    from graspkit import hand, objects, scene

    three = hand.models.load("three_finger")
    ball = scene.Scene(three, objects.Sphere(0.03))
    palm = np.eye(4)
    palm[2, 3] = -0.06
    closed = ball.close(three.neutral_theta(), palm)
    return gk.HandGrasp.from_scene(ball, closed.theta, palm, gk.HardFinger(0.5))
