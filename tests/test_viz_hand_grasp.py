"""``viz.hand_grasp``: the hand's link geoms, the object, cones per contact, hold forces."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from matplotlib import image

import graspkit as gk
from graspkit import hand, objects, scene, viz
from graspkit.errors import InputError
from graspkit.viz.scene import Mesh, Points, Segments

PALM = np.array([[1.0, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, -0.06], [0, 0, 0, 1]])
EDGES = 6


@pytest.fixture(scope="module")
def closed():
    h = hand.models.load("three_finger")
    s = scene.Scene(h, objects.Sphere(0.03))
    theta = s.close(h.neutral_theta(), PALM).theta
    evaluation = scene.evaluate(s, theta, PALM, gk.HardFinger(0.5))
    return s, evaluation


def items(figure, kind, label=None):
    found = [i for i in figure.panels[0].items if isinstance(i, kind)]
    return [i for i in found if label is None or i.label.startswith(label)]


def test_figure_holds_object_links_one_cone_per_contact_and_a_hold_force_each(closed):
    s, evaluation = closed
    hg = evaluation.grasp
    figure = viz.hand_grasp(hg, s, edges=EDGES)
    k = hg.grasp.num_contacts
    (obj,) = items(figure, Mesh, "object")
    sphere = obj.vertices
    assert np.allclose(np.linalg.norm(sphere, axis=1), 0.03)  # in the object frame
    (links,) = items(figure, Mesh, "hand links")
    assert len(links.faces) > 0
    (contacts,) = items(figure, Points, "contacts")
    assert np.allclose(contacts.xyz, hg.grasp.positions)
    (cones,) = items(figure, Segments, "friction cone")
    assert len(cones.start) == k * EDGES
    for i, position in enumerate(hg.grasp.positions):
        cone = slice(i * EDGES, (i + 1) * EDGES)
        assert np.allclose(cones.start[cone], position)
        # Each edge makes the friction angle with the outward normal (atan mu).
        out = cones.end[cone] - cones.start[cone]
        out /= np.linalg.norm(out, axis=1, keepdims=True)
        normal = hg.grasp.rotations[i][:, 2]
        assert np.allclose(np.arccos(-out @ normal), np.arctan(0.5))
    (hold,) = items(figure, Segments, "hold forces")
    assert len(hold.start) == k
    assert np.allclose(hold.end, hg.grasp.positions)  # the arrows end at the contacts
    flat = evaluation.hold.forces.forces.reshape(k, 3)
    world = np.einsum("kij,kj->ki", hg.grasp.rotations, flat)
    drawn = hold.end - hold.start
    scale = np.linalg.norm(drawn) / np.linalg.norm(world)
    assert np.allclose(drawn, scale * world, atol=1e-12)


def test_links_are_where_the_scene_puts_them(closed):
    s, evaluation = closed
    figure = viz.hand_grasp(evaluation.grasp, s)
    (links,) = items(figure, Mesh, "hand links")
    # Every contact lies on a link's surface (within the contact distance and tessellation).
    for contact in evaluation.grasp.scene_contacts:
        gap = np.min(np.linalg.norm(links.vertices - contact.position, axis=1))
        assert gap < 0.004
    # The palm (a cylinder of radius 5 cm, half-height 8 mm) is drawn 6 cm below the object.
    palm = links.vertices[np.abs(links.vertices[:, 2] + 0.06 + 0.008) < 1e-9]
    assert palm.size and np.isclose(np.max(np.linalg.norm(palm[:, :2], axis=1)), 0.05)


def test_explicit_hold_forces_match_the_default(closed):
    s, evaluation = closed
    default = viz.hand_grasp(evaluation.grasp, s)
    given = viz.hand_grasp(evaluation.grasp, s, evaluation.hold)
    a, b = items(default, Segments, "hold")[0], items(given, Segments, "hold")[0]
    assert np.allclose(a.start, b.start)


def test_renders_png_and_html(closed, tmp_path: Path):
    s, evaluation = closed
    figure = viz.hand_grasp(evaluation.grasp, s)
    png = viz.save(figure, tmp_path / "hand_grasp.png")
    pixels = image.imread(png)
    assert pixels.shape[:2] == (500, 600)
    assert pixels[..., :3].std() > 0.05
    html = viz.save(figure, tmp_path / "hand_grasp.html")
    text = Path(html).read_text(encoding="utf-8")
    assert "Plotly.newPlot" in text and "<script src=" not in text
    for label in ("object", "hand links", "friction cone edges", "hold forces"):
        assert label in text


def test_a_mesh_object_is_drawn_from_its_mesh():
    import trimesh

    ball = objects.from_trimesh(trimesh.creation.icosphere(2, 0.03))
    h = hand.models.load("three_finger")
    s = scene.Scene(h, ball)
    theta = s.close(h.neutral_theta(), PALM).theta
    hg = gk.HandGrasp.from_scene(s, theta, PALM, gk.HardFinger(0.5))
    (obj,) = items(viz.hand_grasp(hg, s), Mesh, "object")
    assert np.allclose(obj.vertices, ball.mesh.vertices)


def test_a_hand_grasp_not_from_a_scene_is_refused(closed):
    s, _ = closed
    h = s.hand
    plain = gk.HandGrasp.at_fingertips(h, h.neutral_theta(), gk.HardFinger(0.5))
    with pytest.raises(InputError, match="from_scene"):
        viz.hand_grasp(plain, s)
