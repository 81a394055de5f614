"""Write examples/sphere_grasps.json: 300 random 4-finger grasps on a 4 cm ball, for `rank`.

    python examples/make_sphere_grasps.py

Contacts at uniform random points, inward normals −p/‖p‖ + 0.3·N(0, I) (renormalised by the
spec reader), hard fingers with μ = 0.5. Seeded, so the file is reproducible.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

RADIUS = 0.04
COUNT = 300


def main() -> None:
    """Generate the grasps and write the file next to this script."""
    rng = np.random.default_rng(7)
    grasps = []
    for index in range(COUNT):
        points = rng.normal(size=(4, 3))
        points /= np.linalg.norm(points, axis=1, keepdims=True)
        normals = -points + 0.3 * rng.normal(size=points.shape)
        grasps.append(
            {
                "name": f"random grasp {index:03d}",
                "model": "hard",
                "mu": 0.5,
                "contacts": [
                    {
                        "position": np.round(RADIUS * p, 6).tolist(),
                        "normal": np.round(n, 6).tolist(),
                    }
                    for p, n in zip(points, normals, strict=True)
                ],
            }
        )
    target = Path(__file__).with_name("sphere_grasps.json")
    lines = ",\n".join(json.dumps(grasp, separators=(",", ":")) for grasp in grasps)
    target.write_text('{"grasps": [\n' + lines + "\n]}\n", encoding="utf-8")
    print(f"wrote {COUNT} grasps to {target}")


if __name__ == "__main__":
    main()
