"""The figures: a grasp with its cones and forces, its wrench space, a hand, a rolling motion.

Each function returns a :class:`graspkit.viz.Figure` (a scene description); render it with
:func:`graspkit.viz.save`. The module constants are drawing parameters, not tolerances.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from graspkit import defaults
from graspkit.errors import InputError
from graspkit.statics.grasp import Grasp
from graspkit.tolerances import ZERO_AXIS_ATOL
from graspkit.validation import check_choice
from graspkit.viz.scene import OKABE_ITO as C
from graspkit.viz.scene import Figure, Mesh, Panel, Points, Polyline, Segments

CONE_LENGTH = 0.3
"""Length of drawn friction-cone edges and of the largest force arrow, as a fraction of the
contacts' largest extent along an axis."""

LONE_CONTACT_SPREAD = 0.05
"""The extent (m) :data:`CONE_LENGTH` applies to when the contacts do not spread (one contact,
or all at one point)."""

SPHERE_SUBDIVISIONS = 3
"""Subdivisions of the icosphere that draws a :class:`graspkit.objects.Sphere`."""

CYLINDER_SECTIONS = 48
"""Facets around a drawn :class:`graspkit.objects.Cylinder`."""

BALL_SUBDIVISIONS = 2
"""Subdivisions of the icosphere that draws the ε ball of a wrench space."""

SLICE_DIRECTIONS = 200
"""Directions whose support points outline an L∞ wrench-space slice."""

OBJECT_OPACITY = 0.25
"""Opacity of drawn objects (contacts and cones behind them stay visible)."""

PATCH_MARGIN = 0.3
"""Chart coordinates (rad or m) a drawn surface patch extends beyond the contact path."""

PATCH_GRID = 30
"""Grid points along each chart coordinate of a drawn surface patch."""

PATCH_OPACITY = 0.3
"""Opacity of a drawn surface patch."""

CHART_EDGE_INSET = 1e-3
"""Chart distance kept from a non-periodic chart bound (a sphere's pole) by a drawn patch,
where the chart degenerates (``docs/conventions.md §9``)."""


def _single(grasp: Grasp) -> Grasp:
    if grasp.batch_shape:
        raise InputError("g: pictures show one grasp; index the batch")
    return grasp


def _object_mesh(obj) -> Mesh | None:
    """A triangle mesh of a graspkit object (primitives tessellated by trimesh)."""
    if obj is None:
        return None
    import trimesh

    from graspkit.geometry import objects

    if isinstance(obj, objects.Sphere):
        mesh = trimesh.creation.icosphere(SPHERE_SUBDIVISIONS, obj.r)
    elif isinstance(obj, objects.Box):
        mesh = trimesh.creation.box(2 * obj.half)
    elif isinstance(obj, objects.Cylinder):
        mesh = trimesh.creation.cylinder(obj.r, obj.h, sections=CYLINDER_SECTIONS)
    elif isinstance(obj, objects.MeshObject):
        mesh = obj.mesh
    else:
        raise InputError(f"obj: cannot draw {type(obj).__name__}")
    vertices, faces = np.asarray(mesh.vertices), np.asarray(mesh.faces)
    return Mesh(vertices, faces, C["grey"], "object", OBJECT_OPACITY)


def _spatial(grasp: Grasp) -> tuple[NDArray, NDArray]:
    """Positions ``(k, 3)`` and frames ``(k, 3, 3)``; a planar grasp is placed in z = 0."""
    if not grasp.planar:
        return grasp.positions, grasp.rotations
    positions = np.column_stack([grasp.positions, np.zeros(grasp.num_contacts)])
    frames = np.zeros((grasp.num_contacts, 3, 3))
    frames[:, :2, :2] = grasp.rotations
    frames[:, 2, 2] = 1.0
    return positions, frames


def _length(grasp: Grasp) -> float:
    spread = np.ptp(grasp.positions, axis=0).max() if grasp.num_contacts > 1 else 0.0
    return CONE_LENGTH * float(spread or LONE_CONTACT_SPREAD)


def grasp(
    g: Grasp, obj=None, forces: NDArray | None = None, edges: int = defaults.EDGES
) -> Figure:
    """Draw a grasp: contacts, friction-cone edges and contact-force arrows.

    Cone edges open outwards from each contact, on the finger's side; the inward normal is
    the contact frame's z axis (``docs/conventions.md §3–4``).

    Parameters
    ----------
    g : Grasp
        One grasp (not a batch), 3-D or planar (drawn in z = 0).
    obj : GraspObject, optional
        The object, drawn translucent (a sphere, box, cylinder or mesh).
    forces : array_like, optional
        Contact forces in the contact frames, stacked (as
        :func:`graspkit.contact_forces` returns them); arrows point along the forces (into
        the object), lengths ∝ magnitude.
    edges : int
        Edges drawn per friction cone.

    Returns
    -------
    graspkit.viz.Figure

    Raises
    ------
    InputError
        For a batched grasp, or an object that cannot be drawn.

    """
    g = _single(g)
    positions, frames = _spatial(g)
    items = [item for item in [_object_mesh(obj)] if item is not None]
    length = _length(g)
    items.append(Points(positions, C["vermillion"], "contacts", 50))
    starts, ends, tails, heads = [], [], [], []
    flat = None if forces is None else np.asarray(forces, dtype=float)
    peak = 0.0 if flat is None else float(np.max(np.abs(flat), initial=0.0))
    scale = length / peak if peak > 0.0 else 1.0  # all-zero forces draw as points
    force_columns = (0, 1) if g.planar else (0, 1, 2)
    for model, start, stop, position, frame in zip(
        g.models, g.offsets[:-1], g.offsets[1:], positions, frames, strict=True
    ):
        columns = model.columns(g.planar)
        generators = model.generators(edges, g.planar)
        local = np.zeros((3, generators.shape[1]))
        for row, column in enumerate(columns):
            if column in force_columns:
                local[column] = generators[row]
        for edge in (frame @ local).T:
            starts.append(position)
            ends.append(position - length * edge / np.linalg.norm(edge))
        if flat is not None:
            force = np.zeros(3)
            for value, column in zip(flat[start:stop], columns, strict=True):
                if column in force_columns:
                    force[column] = value
            tails.append(position - scale * (frame @ force))
            heads.append(position)
    items.append(Segments(np.array(starts), np.array(ends), C["blue"], "friction cone edges"))
    if flat is not None:
        items.append(
            Segments(
                np.array(tails),
                np.array(heads),
                C["green"],
                "contact forces",
                arrows=True,
                width=2.5,
            )
        )
    return Figure("Grasp", [Panel(f"{g.num_contacts} contacts", items)])


def wrench_space(
    g: Grasp, fix: str = "torque", norm: str = "L1", edges: int = defaults.EDGES
) -> Figure:
    """Draw a 3-D slice of the grasp wrench space and its ε ball.

    The slice of the L1 wrench space (torques over the torque scale λ, ``docs/conventions.md
    §8``) at zero torque (the force space) or zero force (the torque space), computed from the
    6-D hull's facets; the ε ball (radius ε) is drawn inside it. A grasp that is not force
    closure shows its primitive wrenches instead.

    Parameters
    ----------
    g : Grasp
        One 3-D grasp (not a batch).
    fix : {"torque", "force"}
        Which half of the wrench is held at zero.
    norm : {"L1", "Linf"}
        The wrench space drawn. The L∞ slice is outlined by its support points in
        :data:`SLICE_DIRECTIONS` directions (no Minkowski points are built).
    edges : int
        Edges of the linearised friction cones.

    Returns
    -------
    graspkit.viz.Figure

    Raises
    ------
    InputError
        For a batched grasp, or an unknown ``fix`` or ``norm``.

    """
    from scipy.spatial import HalfspaceIntersection

    from graspkit.statics import quality
    from graspkit.statics.wrench_space import hull_facets

    g = _single(g)
    if fix not in ("torque", "force"):
        raise InputError(f"fix must be 'torque' or 'force', got {fix!r}")
    check_choice(norm, "norm", quality.NORMS)
    details = quality.epsilon(g, norm, edges=edges, return_details=True)
    wrenches = g.primitive_wrenches(edges, float(details.torque_scale))
    keep = slice(0, 3) if fix == "torque" else slice(3, 6)
    if norm == "Linf":
        return _linf_slice(g, edges, details, keep, fix, wrenches)
    facets = hull_facets(wrenches.T, volume=False)
    corners = None
    if facets is not None and details.value > 0:
        halfspaces = np.column_stack([facets.normals[:, keep], facets.offsets])
        corners = HalfspaceIntersection(halfspaces, np.zeros(3)).intersections
    return _slice_figure("Grasp wrench space", corners, details.value, wrenches[keep], fix)


def _slice_labels(fix: str) -> tuple[str, str, str]:
    """Axis labels of a wrench-space slice."""
    if fix == "torque":
        return ("f_x (N)", "f_y (N)", "f_z (N)")
    return ("τ_x / λ (N)", "τ_y / λ (N)", "τ_z / λ (N)")


def _linf_slice(g, edges: int, details, keep: slice, fix: str, wrenches) -> Figure:
    """The L∞ slice as the hull of its support points in :data:`SLICE_DIRECTIONS` directions.

    The L∞ wrench space has ``Π (n_i + 1)`` spanning points, so its 6-D hull is not built: the
    slice's support function (:func:`graspkit.statics.support.slice_support`) gives points on
    its boundary, and ε comes from the expanding polytope.
    """
    from graspkit.statics.support import slice_support

    corners = None
    if details.value > 0:
        _, corners = slice_support(
            g,
            "Linf",
            edges=edges,
            torque_scale=float(details.torque_scale),
            keep=keep,
            directions=_sphere_directions(),
        )
    return _slice_figure("Grasp wrench space (Linf)", corners, details.value, wrenches[keep], fix)


def _slice_figure(title: str, corners, epsilon: float, wrenches, fix: str) -> Figure:
    """A wrench-space slice (the hull of ``corners``) around its ε ball.

    Where the grasp is not force closure (``corners`` is None) the primitive wrenches
    ``(3, n)`` are drawn instead.
    """
    from scipy.spatial import ConvexHull

    items = []
    if corners is not None:
        hull = ConvexHull(corners)
        items.append(Mesh(corners, hull.simplices, C["sky"], "wrench space slice", 0.35))
        ball = _sphere_mesh(epsilon)
        items.append(Mesh(ball[0], ball[1], C["orange"], f"epsilon ball (ε = {epsilon:.3g})", 0.6))
    else:
        items.append(Points(wrenches.T, C["sky"], "primitive wrenches (not force closure)", 10))
    items.append(Points(np.zeros((1, 3)), C["vermillion"], "origin", 30))
    where = "zero torque" if fix == "torque" else "zero force"
    return Figure(title, [Panel(f"slice at {where}", items, _slice_labels(fix))])


def _sphere_directions() -> NDArray[np.float64]:
    """:data:`SLICE_DIRECTIONS` unit vectors spread over the sphere (a Fibonacci lattice)."""
    index = np.arange(SLICE_DIRECTIONS) + 0.5
    polar = np.arccos(1.0 - 2.0 * index / SLICE_DIRECTIONS)
    azimuth = np.pi * (1.0 + 5.0**0.5) * index
    return np.stack(
        [np.sin(polar) * np.cos(azimuth), np.sin(polar) * np.sin(azimuth), np.cos(polar)], -1
    )


def _sphere_mesh(radius: float) -> tuple[NDArray, NDArray]:
    import trimesh

    mesh = trimesh.creation.icosphere(BALL_SUBDIVISIONS, radius)
    return np.asarray(mesh.vertices), np.asarray(mesh.faces)


def hand(hg) -> Figure:
    """Draw a hand at its posture: links, contacts and the object frame.

    Each finger is a polyline from the hand base through a point of each joint axis (the
    point nearest the origin of the finger's reference configuration, carried by the joints
    before it) to the fingertip (``docs/conventions.md §11``).

    Parameters
    ----------
    hg : HandGrasp
        The hand, its joint angles θ and its contacts.

    Returns
    -------
    graspkit.viz.Figure

    """
    from graspkit.geometry.spatial import twist_exp

    items = []
    base = hg.hand.base
    for index, (finger, theta) in enumerate(
        zip(hg.hand.fingers, hg.hand.finger_angles(hg.theta), strict=True)
    ):
        points = [base[:3, 3]]
        prefix = np.eye(4)
        for twist, angle in zip(finger.twists, theta, strict=True):
            v, w = twist[:3], twist[3:]
            revolute = np.linalg.norm(w) > ZERO_AXIS_ATOL
            on_axis = np.cross(w, v) if revolute else np.zeros(3)
            points.append((base @ prefix @ np.r_[on_axis, 1.0])[:3])
            prefix = prefix @ twist_exp(twist, angle)
        points.append((base @ finger.forward(theta))[:3, 3])
        colour = list(C.values())[index % 6]
        items.append(Polyline(np.array(points), colour, finger.name or f"finger {index}"))
    items.append(Points(hg.contact_poses[:, :3, 3], C["vermillion"], "contacts", 50))
    items.append(Points(hg.object_pose[None, :3, 3], C["grey"], "object frame", 30))
    return Figure("Hand", [Panel(f"{hg.hand.num_joints} joints", items)])


def _surface_patch(surface, uv: NDArray, margin: float = PATCH_MARGIN) -> Mesh:
    """A gridded patch of a surface around the chart points ``uv``."""
    low, high = uv.min(axis=0) - margin, uv.max(axis=0) + margin
    for axis, ((a, b), wraps) in enumerate(zip(surface.domain, surface.periodic, strict=True)):
        if not wraps:
            low[axis] = max(low[axis], a + CHART_EDGE_INSET)
            high[axis] = min(high[axis], b - CHART_EDGE_INSET)
    n = PATCH_GRID
    u, v = np.meshgrid(np.linspace(low[0], high[0], n), np.linspace(low[1], high[1], n))
    grid = surface.point(np.stack([u, v], -1), check=False).reshape(-1, 3)
    corner = (np.arange(n - 1)[:, None] * n + np.arange(n - 1)[None, :]).reshape(-1)
    faces = np.concatenate(
        [
            np.stack([corner, corner + 1, corner + n + 1], -1),
            np.stack([corner, corner + n + 1, corner + n], -1),
        ]
    )
    return Mesh(grid, faces, C["grey"], type(surface).__name__.lower(), PATCH_OPACITY)


def rolling(traj) -> Figure:
    """Draw a rolling motion: the contact paths on the finger's and the object's surfaces.

    Two panels, each surface in its own frame, with a patch of the surface around the path
    and the path's start marked (``docs/conventions.md §10``).

    Parameters
    ----------
    traj : graspkit.rolling.Trajectory
        A trajectory from :func:`graspkit.rolling.integrate`.

    Returns
    -------
    graspkit.viz.Figure

    """
    finger_uv, object_uv = traj.states[:, :2], traj.states[:, 2:4]
    finger_path = traj.finger.point(finger_uv, check=False)
    object_path = traj.obj.point(object_uv, check=False)
    panels = [
        Panel(
            "on the finger",
            [
                _surface_patch(traj.finger, finger_uv),
                Polyline(finger_path, C["blue"], "contact path"),
                Points(finger_path[:1], C["green"], "start", 40),
            ],
        ),
        Panel(
            "on the object",
            [
                _surface_patch(traj.obj, object_uv),
                Polyline(object_path, C["vermillion"], "contact path"),
                Points(object_path[:1], C["green"], "start", 40),
            ],
        ),
    ]
    return Figure("Rolling contact", panels)


LINK_SUBDIVISIONS = 2
"""Subdivisions of the icospheres that draw a hand's sphere geoms (and capsule ends)."""

LINK_SECTIONS = 16
"""Facets around a drawn capsule or cylinder geom of a hand."""

LINK_OPACITY = 0.45
"""Opacity of a hand's drawn link geoms."""


def _geom_mesh(model, geom: int):
    """The trimesh of MuJoCo geom ``geom`` in its own frame (None for a type not drawn)."""
    import mujoco
    import trimesh

    kind, size = int(model.geom_type[geom]), np.asarray(model.geom_size[geom], dtype=float)
    types = mujoco.mjtGeom
    if kind == types.mjGEOM_SPHERE:
        return trimesh.creation.icosphere(LINK_SUBDIVISIONS, size[0])
    if kind == types.mjGEOM_CAPSULE:
        return trimesh.creation.capsule(2 * size[1], size[0], count=[LINK_SECTIONS] * 2)
    if kind == types.mjGEOM_CYLINDER:
        return trimesh.creation.cylinder(size[0], 2 * size[1], sections=LINK_SECTIONS)
    if kind == types.mjGEOM_BOX:
        return trimesh.creation.box(2 * size)
    if kind == types.mjGEOM_ELLIPSOID:
        ball = trimesh.creation.icosphere(LINK_SUBDIVISIONS, 1.0)
        return trimesh.Trimesh(ball.vertices * size, ball.faces, process=False)
    if kind == types.mjGEOM_MESH:
        mesh = int(model.geom_dataid[geom])
        start, count = int(model.mesh_vertadr[mesh]), int(model.mesh_vertnum[mesh])
        first, faces = int(model.mesh_faceadr[mesh]), int(model.mesh_facenum[mesh])
        return trimesh.Trimesh(
            model.mesh_vert[start : start + count],
            model.mesh_face[first : first + faces],
            process=False,
        )
    return None  # planes, height fields, SDFs: not part of a hand's links


def _hand_links(scene, palm_pose: NDArray) -> Mesh | None:
    """The hand's collision geoms where ``scene.contacts`` placed them, in the object frame."""
    from graspkit.geometry.spatial import inverse_transform
    from graspkit.scene import OBJECT_BODY

    model, data = scene.model, scene.data
    to_object = inverse_transform(scene.object_pose(palm_pose))
    holder = int(model.body(OBJECT_BODY).id)
    vertices, faces, count = [], [], 0
    for geom in range(model.ngeom):
        if model.geom_bodyid[geom] == holder or model.geom_contype[geom] == 0:
            continue  # the object, or a geom that takes no part (visual, a floor)
        mesh = _geom_mesh(model, geom)
        if mesh is None:
            continue
        placed = np.eye(4)
        placed[:3, :3] = np.asarray(data.geom_xmat[geom]).reshape(3, 3)
        placed[:3, 3] = data.geom_xpos[geom]
        placed = to_object @ placed
        points = np.asarray(mesh.vertices) @ placed[:3, :3].T + placed[:3, 3]
        vertices.append(points)
        faces.append(np.asarray(mesh.faces) + count)
        count += len(points)
    if not vertices:
        return None
    return Mesh(np.vstack(vertices), np.vstack(faces), C["orange"], "hand links", LINK_OPACITY)


def hand_grasp(hg, scene, hold=None, edges: int = defaults.EDGES) -> Figure:
    """Draw a hand grasping an object in a scene: links, object, cones and hold forces.

    Everything is drawn in the object frame: the hand's collision geoms (spheres, capsules,
    cylinders, boxes, ellipsoids and meshes of the scene's MuJoCo model) at the grasp's
    posture and palm pose, the object (translucent), the contacts with their friction-cone
    edges opening outwards (as in :func:`grasp`), and one arrow per contact for the contact
    force of the hold against gravity, pointing into the object, lengths ∝ magnitude.

    Parameters
    ----------
    hg : HandGrasp
        A grasp from :meth:`graspkit.HandGrasp.from_scene` on ``scene``.
    scene : graspkit.scene.Scene
        The hand and the object (placed by this call at the grasp's posture).
    hold : HoldResult or ForceResult or array_like, optional
        The hold forces to draw (contact frames, stacked). By default those of
        :func:`graspkit.scene.evaluate` (object mass 0.1 kg, gravity along −z of the object
        frame); where they do not exist (no hold is feasible), none are drawn.
    edges : int
        Edges drawn per friction cone.

    Returns
    -------
    graspkit.viz.Figure

    Raises
    ------
    InputError
        If ``hg`` does not come from a scene (no ``scene_contacts``) or has no contacts.

    """
    from graspkit.geometry.spatial import inverse_transform
    from graspkit.scene import evaluate

    if getattr(hg, "scene_contacts", None) is None:
        raise InputError("hg: a HandGrasp from HandGrasp.from_scene (it has scene_contacts)")
    palm_pose = inverse_transform(hg.object_pose) @ scene.hand.base
    if hold is None:
        hold = evaluate(scene, hg.theta, palm_pose, list(hg.grasp.models)).hold
    forces = getattr(hold, "forces", hold)  # HoldResult -> ForceResult -> the stacked array
    forces = getattr(forces, "forces", forces)
    scene.contacts(hg.theta, palm_pose)  # places the model at the grasp
    picture = grasp(hg.grasp, scene.object, forces, edges)
    items = picture.panels[0].items
    for item in items:
        if isinstance(item, Segments) and item.label == "contact forces":
            item.label = "hold forces (against gravity)"
    links = _hand_links(scene, palm_pose)
    if links is not None:
        items.insert(1, links)
    title = f"{hg.grasp.num_contacts} contacts on {len({c.body for c in hg.scene_contacts})} links"
    return Figure("Hand grasp", [Panel(title, items)])
