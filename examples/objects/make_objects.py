"""Write the example meshes of this folder (STL): a mug-like cup, an L-bracket, a cone, a torus.

    python examples/objects/make_objects.py

All are watertight and in metres; the script is deterministic.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh


def cup() -> trimesh.Trimesh:
    """A mug-like cup: a revolved profile with a 4 mm wall and a 6 mm base (8 cm tall)."""
    profile = np.array(
        [[0.0, 0.0], [0.035, 0.0], [0.04, 0.08], [0.036, 0.08], [0.031, 0.006], [0.0, 0.006]]
    )
    return trimesh.creation.revolve(profile, sections=64)


def l_bracket() -> trimesh.Trimesh:
    """An L-shaped prism (6 × 6 cm legs, 1.5 cm thick, 3 cm deep), triangulated by hand."""
    outline = np.array(
        [[0, 0], [0.06, 0], [0.06, 0.015], [0.015, 0.015], [0.015, 0.06], [0, 0.06]], float
    )
    depth = 0.03
    vertices = np.vstack([np.c_[outline, np.zeros(6)], np.c_[outline, np.full(6, depth)]])
    caps = [[0, 2, 1], [0, 3, 2], [0, 5, 3], [3, 5, 4]]
    faces = [tri for tri in caps] + [[a + 6, c + 6, b + 6] for a, b, c in caps]
    for i in range(6):
        j = (i + 1) % 6
        faces += [[i, j, j + 6], [i, j + 6, i + 6]]
    mesh = trimesh.Trimesh(vertices, np.array(faces), process=True)
    mesh.fix_normals()
    return mesh


def cone() -> trimesh.Trimesh:
    """A cone of radius 3 cm and height 7 cm."""
    return trimesh.creation.cone(radius=0.03, height=0.07, sections=48)


def torus() -> trimesh.Trimesh:
    """A torus of radii 4 cm and 1.2 cm."""
    return trimesh.creation.torus(
        major_radius=0.04, minor_radius=0.012, major_sections=48, minor_sections=24
    )


def main() -> None:
    """Write every shape next to this script."""
    here = Path(__file__).resolve().parent
    for name, build in {"cup": cup, "l_bracket": l_bracket, "cone": cone, "torus": torus}.items():
        mesh = build()
        assert mesh.is_watertight, name
        mesh.export(here / f"{name}.stl")
        print(f"{name}.stl: {len(mesh.faces)} faces, volume {mesh.volume * 1e6:.1f} cm^3")


if __name__ == "__main__":
    main()
